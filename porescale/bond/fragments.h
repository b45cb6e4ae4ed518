// Fragments of crushed bonded grains (seed 6.3.1), from the intact bonds.
//
// fragments: connected components of the particles over the intact bonds (union-find).  A
//   fragment of k elementary spheres of diameter d has size D_k = d k^(1/3) (seed 6.3.1).
// fragment_distribution: the fragment size distribution of seed Fig. 6.6, by volume: size classes
//   D_c (m, increasing: the distinct volume-equivalent fragment diameters, merged within a relative
//   1e-9; above `max_classes` distinct sizes, max_classes geometric class bounds from the smallest
//   to the largest) and P(D_c) = 100 sum_{D_i <= D_c} D_i^3 / sum_i D_i^3, % (cumulative volume
//   passing; 100 at the largest), with the fragment count and D_a (Eq. 6.4, m).  For mono-sized
//   elements of diameter d, D_i = d k_i^(1/3) and the volume weights are the sphere counts k_i.
// harmonic_mean_size: D_a = 1 / sum_i (f_i / D_i), f_i the number fraction of fragments of size
//   D_i (seed Eq. 6.4), m.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "bond/bond_model.h"
#include "core/particles.h"

namespace porescale {

struct FragmentAnalysis {
  std::vector<uint32_t> label;   // fragment of each particle, 0 .. count-1 (by lowest particle index)
  std::vector<long> size;        // particles per fragment
  size_t count() const { return size.size(); }
};
FragmentAnalysis fragments(size_t particles, const BondModel& bonds);
// D_a of Eq. 6.4 for fragments of `element_diameter` spheres, m.
double harmonic_mean_size(const std::vector<long>& fragment_sizes, double element_diameter);
// D_a = N / sum 1/D_i over fragment diameters D_i, m (NaN for none).
double harmonic_mean(const std::vector<double>& diameters);
// Volume-equivalent fragment diameters (sum of the member spheres' d^3)^(1/3), m: d k^(1/3) for
// k mono-sized spheres, so polydisperse samples are measured the same way.
std::vector<double> fragment_diameters(const FragmentAnalysis& f, const ParticleStore& p);

struct FragmentDistribution {
  std::vector<double> size_m;                 // class upper sizes D_c, m, increasing
  std::vector<double> volume_percent_passing;  // P(D_c), %, non-decreasing, last 100
  size_t count = 0;                            // fragments
  double harmonic_mean_m = NAN;                // D_a (Eq. 6.4), m; NaN for none
};
FragmentDistribution fragment_distribution(const std::vector<double>& fragment_diameters, size_t max_classes = 100);

}  // namespace porescale

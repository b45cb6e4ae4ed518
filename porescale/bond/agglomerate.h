// Crushable grains as bonded agglomerates (seed chapter 6 and Appendix A) and fragment analysis.
//
// hcp_agglomerate: mono-sized elementary spheres of diameter d = D/4 (seed 6.2) on a hexagonal
//   close packing (nearest-neighbour distance d, ABAB layers along z) whose centres lie within D/2
//   of the agglomerate centre.  The seed does not give the lattice offset; with the centre at
//   (0, 5/12 sqrt(3)/2, 2/3 sqrt(2/3)) d from a site (5/12 of a row and 2/3 of a layer spacing)
//   there are 46 spheres and 173 touching pairs, the seed's counts (offsets giving 46 spheres give
//   166-177 pairs; the nearest sites inside and outside clear D/2 by 0.013 d).
// core_shell_agglomerate: one core subgrain of radius R_c = r* r and shell subgrains of radius r
//   (Appendix A: "a large subgrain surrounded by small subgrains of the same size", bonds on the
//   contacts), scaled so that the outermost surface lies at D/2.  The seed gives only the counts
//   (Table A.2: subgrains / bonds 18 / 30, 26 / 35, 60 / 81 for r* = 1, 2, 4), so the layouts are
//   ours, chosen to reproduce them with every unbonded pair >= 0.05 r apart (the counts then do not
//   depend on the cementation gap tolerance below that):
//   r* = 2: 25 shell subgrains on the orbit R_c + r (all touching the core), 5 rings of 5; the two
//     polar rings closed (touching neighbours) -> 26 subgrains, 25 + 10 = 35 bonds, D = 2 (R_c + 2 r).
//   r* = 4: 59 on the orbit: 2 poles, 2 closed rings of 11, 2 open rings of 11, an equator of 13
//     -> 60 subgrains, 59 + 22 = 81 bonds, D = 2 (R_c + 2 r).
//   r* = 1: 17 equal subgrains cannot all touch an equal core (kissing number 12), so Table A.2's
//     grain has a second layer; ours: 11 icosahedron vertices on the orbit (the twelfth left out,
//     two of its neighbours turned towards the hole until they touch) and 6 outer subgrains each
//     seated on a face of that layer -> 18 subgrains, 11 + 1 + 18 = 30 bonds, D/2 = 4.18 r.
//   Other r*: as many shell subgrains on the orbit as a Fibonacci spiral keeps apart.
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
#include <cstdint>
#include <vector>

#include "bond/bond_model.h"
#include "build/packing.h"

namespace porescale {

PackingSpec hcp_agglomerate(const Vec3& centre, double diameter, int material);
PackingSpec core_shell_agglomerate(const Vec3& centre, double diameter, double size_ratio, int material);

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

// Crushable grains as bonded agglomerates (seed chapter 6 and Appendix A) and fragment analysis.
//
// hcp_agglomerate: mono-sized elementary spheres of diameter d = D/4 (seed 6.2) on a hexagonal
//   close packing (nearest-neighbour distance d, ABAB layers along z) whose centres lie within D/2
//   of the agglomerate centre, the lattice shifted so that the centre sits at the midpoint of a
//   nearest-neighbour pair.  Gives 46 spheres (the seed's count) with 175 touching pairs (the seed
//   quotes 173 bonds; its lattice offset is not given, and offsets giving 46 spheres give 166-177).
// core_shell_agglomerate: one core subgrain of radius R_c and shell subgrains of radius
//   r = R_c / r* (Appendix A) on the sphere of radius R_c + r about it (touching the core), as many
//   as a Fibonacci spiral places without overlap, D = 2 (R_c + 2 r).  The counts are this
//   construction's, not Table A.2's (18/30, 26/35, 60/81 for r* = 1, 2, 4), whose arrangement the
//   seed does not give.
// fragments: connected components of the particles over the intact bonds (union-find).  A
//   fragment of k elementary spheres of diameter d has size D_k = d k^(1/3) (seed 6.3.1).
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

}  // namespace porescale

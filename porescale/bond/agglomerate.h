// Crushable grains as bonded agglomerates (seed chapter 6 and Appendix A) and fragment analysis.
//
// hcp_agglomerate: mono-sized elementary spheres of diameter d = D/4 (seed 6.2) on a hexagonal
//   close packing (nearest-neighbour distance d, ABAB layers along z) whose centres lie within D/2
//   of the agglomerate centre, the lattice shifted so that the centre sits at the midpoint of a
//   nearest-neighbour pair.  Gives 46 spheres (the seed's count) with 175 touching pairs (the seed
//   quotes 173 bonds; its lattice offset is not given, and offsets giving 46 spheres give 166-177).
// core_shell_agglomerate: one core subgrain of radius R_c = r* r and shell subgrains of radius r
//   (Appendix A: "a large subgrain surrounded by small subgrains of the same size", bonds on the
//   contacts), scaled so that the outermost surface lies at D/2.  The seed gives only the counts
//   (Table A.2: subgrains / bonds 18 / 30, 26 / 35, 60 / 81 for r* = 1, 2, 4), so the layouts are
//   ours, chosen to reproduce them with every unbonded pair >= 0.1 r apart (the counts then do not
//   depend on the cementation gap tolerance below that):
//   r* = 2: 25 shell subgrains on the orbit R_c + r (all touching the core), 5 rings of 5; the two
//     polar rings closed (touching neighbours) -> 26 subgrains, 25 + 10 = 35 bonds, D = 2 (R_c + 2 r).
//   r* = 4: 59 on the orbit: 2 poles, 2 closed rings of 11, 2 open rings of 11, an equator of 13
//     -> 60 subgrains, 59 + 22 = 81 bonds, D = 2 (R_c + 2 r).
//   r* = 1: 17 equal subgrains cannot all touch an equal core (kissing number 12), so Table A.2's
//     grain has a second layer; ours: 11 icosahedron vertices on the orbit (none touching) and 6
//     outer subgrains each seated on an icosahedron face -> 18 subgrains, 11 + 18 = 29 bonds (one
//     short of 30; no exact layout of this kind found), D = 2 (3.18 r + r).
//   Other r*: as many shell subgrains on the orbit as a Fibonacci spiral keeps apart.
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

// Crushable grains as bonded agglomerates (seed chapter 6 and Appendix A): the sphere layouts.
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
#pragma once
#include <cstdint>
#include <vector>

#include "pack/packing.h"

namespace porescale {

PackingSpec hcp_agglomerate(const Vec3& centre, double diameter, int material);
PackingSpec core_shell_agglomerate(const Vec3& centre, double diameter, double size_ratio, int material);

}  // namespace porescale

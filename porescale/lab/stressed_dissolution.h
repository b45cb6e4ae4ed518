// Box-cell lab test with the lateral walls fixed (lab/box_test.h: the cell, its keys and limits):
//
// kind = "stressed_dissolution"  (seed section 5.4.1, Fig. 5.9)
//   consolidate  all six walls servo at `stress` (sigma_xx = sigma_yy = sigma_zz) to equilibrium
//   hold         lateral walls fixed, platens servo at sigma_zz = stress, to equilibrium; then
//                sigma_xx0, sigma_yy0 and the reference height H_0 are recorded (point 0)
//   dissolve     either cement dissolution: every bond's lambda falls linearly from its value at
//                the start to lambda_to over dissolution_steps (applied every lambda_every steps,
//                BondModel::set_lambda); at each of lambda_points (the schedule's lambda)
//                the dissolution pauses and the sample is held to equilibrium and recorded;
//                or grain dissolution: at each cumulative V_diss of remove_fractions,
//                round(V_diss N_0) - (removed so far) particles are removed (a seeded random order
//                of the particles at the start of dissolution, [run] seed) and the sample is held
//                to equilibrium and recorded.  V_diss is a number fraction of the N_0 particles
//                (as [bonds] remove_fraction); the removed solid volume fraction is reported.
//   Measured: eps_zz = (H_0 - H) / H_0 from the start of dissolution, sigma_xx / sigma_xx0, and the
//   servo's hold: the largest deviation of the platen stress, averaged over each window of
//   check_every steps, from the target during dissolution (relative).
//
// [test] keys besides the box cell's (lab/box_test.h): stress, and lambda_to + dissolution_steps (+ lambda_points, default
//     [lambda_to]; lambda_every, default 50) or remove_fractions = [..] (increasing, in (0, 1)).
#pragma once

namespace porescale::lab {
// The test registers itself (LabTestRegistry) from stressed_dissolution.cpp.
inline constexpr const char* kStressedDissolution = "stressed_dissolution";
}  // namespace porescale::lab

// Box-cell lab tests with the lateral walls fixed (lab::BoxCell, six plane walls):
//
// kind = "uniaxial_strain"  (oedometer; seed section 6.3, Figs. 6.5-6.7)
//   consolidate  all six walls servo at seating_stress until lab::Equilibrium
//   load         lateral walls fixed; both platens servo on the target
//                  sigma_target(t) = seating_stress + stress_rate (t - t_load)  (capped at max_stress)
//                or on each of `stresses` in turn, each held to equilibrium; ends at max_stress
//                and equilibrium
//   unload       (optional, unload_to) the same ramp (or one step) down, held to equilibrium
//   Measured, compression positive:
//     sigma_v = (N_top + N_bottom) / (2 L_x L_y),  sigma_h = (sigma_xx + sigma_yy) / 2,  Pa
//     eps_zz = (H_0 - H) / H_0, H the platen distance, H_0 at the start of loading
//     porosity, seed Eq. 6.2:  phi = (phi_0 - eps_zz) / (1 - eps_zz),  phi_0 at the start of
//       loading: [test] initial_porosity (the seed's "initial packing porosity") or measured there,
//       phi_0 = 1 - V_g / (L_x L_y H_0) with V_g the grain volume: the spheres' volume, or with
//       grain_size = "fragments" (agglomerates) the spheres' HCP cells, sum (4/3) pi r^3 / f_hcp,
//       f_hcp = pi / (3 sqrt 2) = 0.7405 (the seed takes the intra-agglomerate voids as filled
//       with cement, so its porosity is the inter-agglomerate one; a 46-sphere grain of lattice
//       size D then has the volume of a sphere of 0.99 D).  Eq. 6.2 assumes zero lateral strain
//       (true here: fixed walls) and incompressible grains.
//     porosity_measured = 1 - sum_i (4/3) pi r_i^3 / (L_x L_y H) over the spheres (overlaps not
//       subtracted).  Without agglomerates it equals Eq. 6.2 (an identity with fixed lateral walls
//       and constant solid volume); with agglomerates it counts the intra-agglomerate voids as
//       pore space, so compare the seed's curves with porosity_eq62.
//     K0 = sigma_h / sigma_v (-), and K0_incremental = d sigma_h / d sigma_v over the loading
//     D_a, seed Eq. 6.4: harmonic mean size, m: of the sphere diameters (grain_size =
//       "particles", number fractions), or of the volume-equivalent fragment diameters over intact
//       bonds (grain_size = "fragments", for agglomerates: single spheres are fines)
//     k, seed Eq. 6.3 (Kozeny-Carman):  k = D_a^2 / 150 phi^3 / (1 - phi)^2, m^2, with phi from
//       Eq. 6.2 (NaN once Eq. 6.2 leaves (0, 1)); k0 at the start of loading
//
// kind = "stressed_dissolution"  (seed section 5.4.1, Fig. 5.9)
//   consolidate  all six walls servo at `stress` (sigma_xx = sigma_yy = sigma_zz) to equilibrium
//   hold         lateral walls fixed, platens servo at sigma_zz = stress, to equilibrium; then
//                sigma_xx0, sigma_yy0 and the reference height H_0 are recorded (point 0)
//   dissolve     either cement dissolution: every bond's lambda falls linearly from its value at
//                the start to lambda_to over dissolution_steps (applied every lambda_every steps,
//                BondModel::update_constants); at each of lambda_points (the schedule's lambda)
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
// [test] keys (units as strings):  box = {lo = [..], hi = [..]} (default: the particles' bounding
// box), wall_material (a [[material]] name; default: a frictionless copy of the first material,
// added as "lab_wall"), platen_material and lateral_material (default wall_material),
// max_velocity (servo speed limit, default "0.1 m/s"),
// equilibrium_stress_tolerance, equilibrium_kinetic_ratio, equilibrium_max_steps (lab_test.h).
//   uniaxial_strain:  seating_stress (default "0.1 MPa"), max_stress, and stress_rate (Pa/s) or
//     stresses = [..] (increasing, up to max_stress, the last = max_stress), report_stresses
//     (ramp: targets at which points are recorded; default 10 even steps), unload_to (optional,
//     > 0 and below max_stress), grain_size = "particles" | "fragments", initial_porosity.
//   stressed_dissolution:  stress, and lambda_to + dissolution_steps (+ lambda_points, default
//     [lambda_to]; lambda_every, default 50) or remove_fractions = [..] (increasing, in (0, 1)).
// Series columns and summary keys: see series_columns() / summary() in oedometer.cpp; every
// column names its unit.  Each stage reports its largest kinetic ratio (lab_test.h) over the
// equilibrium checks, and on a stress ramp also over the recorded points.  Bond breaks are counted since the start of loading (dissolution):
// *_tensile counts breaks with the tensile criterion exceeded, *_shear those with the shear
// criterion exceeded (a break exceeding both counts in both).
// Limits: the platens and lateral walls are frictionless unless their materials say otherwise; the
// lateral walls are infinite planes (the sample cannot pass them, the platens' corners are not
// modelled); sigma_h is the mean over each wall pair.
#pragma once

namespace porescale::lab {
// The tests register themselves (LabTestRegistry) from oedometer.cpp; nothing else is exported.
// Kind names, for code that wants to refer to them:
inline constexpr const char* kUniaxialStrain = "uniaxial_strain";
inline constexpr const char* kStressedDissolution = "stressed_dissolution";
}  // namespace porescale::lab

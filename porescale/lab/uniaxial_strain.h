// Box-cell lab test with the lateral walls fixed (lab/box_test.h: the cell, its keys and limits):
//
// kind = "uniaxial_strain"  (oedometer; seed section 6.3, Figs. 6.5-6.7)
//   consolidate  all six walls servo at seating_stress until lab::Equilibrium
//   load         lateral walls fixed; both platens servo on the target
//                  sigma_target(t) = seating_stress + stress_rate (t - t_load)  (capped at max_stress)
//                or on each of `stresses` in turn, each held to equilibrium; ends at max_stress
//                and equilibrium
//   unload       (optional, unload_to) the same ramp (or one step) down, held to equilibrium;
//                a ramp records a point at each report stress below max_stress on the way down
//   Each recorded point: sigma_nominal_Pa (the stress it is recorded for: a report stress, a load
//   step, seating_stress, unload_to), sigma_target_Pa (the servo target at that step; on a ramp
//   it passes the nominal stress by less than one step's increment), and, compression positive:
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
//     porosity_with_cement (rock porosity, seed Eq. 4.3): 1 - (1 - phi) / (1 - V_c) with phi from
//       Eq. 6.2 and V_c the cement share of the solid at cementation (bond/cement.h; 0 without
//       bonds); with grain_size = "fragments" it is phi itself (the HCP cells hold the cement)
//     K0 = sigma_h / sigma_v (-), and K0_incremental = d sigma_h / d sigma_v over the loading
//     D_a, seed Eq. 6.4: harmonic mean size, m: of the sphere diameters (grain_size =
//       "particles", number fractions), or of the volume-equivalent fragment diameters over intact
//       bonds (grain_size = "fragments", for agglomerates: single spheres are fines)
//     k, seed Eq. 6.3 (Kozeny-Carman):  k = D_a^2 / 150 phi^3 / (1 - phi)^2, m^2, with phi from
//       Eq. 6.2 (NaN once Eq. 6.2 leaves (0, 1)); k0 at the start of loading
//
// [test] keys besides the box cell's (lab/box_test.h): seating_stress (default "0.1 MPa"),
//     max_stress, and stress_rate (Pa/s) or
//     stresses = [..] (increasing, up to max_stress, the last = max_stress), report_stresses
//     (ramp: targets at which points are recorded; default 10 even steps), unload_to (optional,
//     > 0 and below max_stress), grain_size = "particles" | "fragments", initial_porosity.
#pragma once

namespace porescale::lab {
// The test registers itself (LabTestRegistry) from uniaxial_strain.cpp.
inline constexpr const char* kUniaxialStrain = "uniaxial_strain";
}  // namespace porescale::lab

// The [bonds] section of a scene: cementation, bond properties, scatter, soft grains, lambda
// schedules (cement dissolution) and random grain removal.  Units as strings ("4 GPa", "2 um").
//
//   [bonds]
//   when = "start"              # or time = "1 ms", or step = 1000: when the cementation happens
//   gap = "2 um"                # bond every pair whose surface gap is below gap + gap_fraction x
//   gap_fraction = 0.0          #   the smaller radius (overlapping pairs included); default 0
//   youngs = "4 GPa"            # E_b (required)
//   stiffness_ratio = 1.0       # bond k_T/k_N; G_b = ratio x E_b
//   lambda = 0.8                # R_b = lambda (R_i + R_j)/2, in (0, 1]
//   tensile_strength = "20 MPa" # sigma_c (required)
//   shear_strength = "80 MPa"   # tau_c (required)
//   damping = 0.0               # D, fraction of critical (Eqs. 2.56, 2.60), in [0, 1]
//   moment_contribution = 1.0   # beta in [0, 1] (PFC's pb_mcf): sets both of the next two
//   bending_contribution = 1.0  # beta_b: the bending term of sigma (Eq. 2.61) x beta_b
//   twist_contribution = 1.0    # beta_t: the twisting term of tau (Eq. 2.62) x beta_t; 1 and 1 are
//                               #   the seed's printed equations; the forces are never affected
//   strength_scatter = "none"   # "normal": tensile_strength_std, shear_strength_std (Pa; draws
//                               #   below 1% of the mean are redrawn); "weibull": weibull_modulus m,
//                               #   scale = mean / Gamma(1 + 1/m).  Drawn per bond, seeded by [run] seed.
//   soft_fraction = 0.0         # fraction of grains that are soft (seeded); bonds touching a soft
//   soft_factor = 0.5           #   grain get factor x E_b, sigma_c, tau_c (seed 6.3.2: 50%)
//   bulk_volume = "3.217 mm^3"  # sample volume for the summary's porosities (default: particle
//                               #   bounding box, which overestimates it for a cylinder)
//   agglomerate = "none"        # "hcp" or "core_shell" (size_ratio = r*): each particle of
//                               #   [particles] becomes an agglomerate of its diameter (bond/
//                               #   agglomerate.h), bonded within itself only; soft grains are then
//                               #   agglomerates; needs when = "start"
//   shear_strength_diameters = ["100 um", "400 um"]  # with agglomerate: tau_c linear in the grain
//   shear_strengths = ["190 MPa", "120 MPa"]         #   diameter (seed Table 6.1: 120-190 MPa)
//   remove_fraction = 0.0       # V_diss: right after cementation, remove round(V_diss x N) grains
//   remove_region = {...}       #   (optionally only those whose centre is in a region) and their bonds
//   [[bonds.set]]               # property overrides, first match wins: name, material = "shale"
//                               # (both grains), region = {lo = [x, y, z], hi = [x, y, z]} (box) or
//                               # {axis = "z", from = "0 m", to = "1 mm"} (layer; bond midpoint), any
//                               # of youngs, stiffness_ratio, lambda, tensile_strength,
//                               # shear_strength, damping, moment_contribution,
//                               # bending_contribution, twist_contribution
//   [[bonds.lambda_schedule]]   # cement dissolution: lambda(t) piecewise linear through
//                               # points = [["0 s", 0.8], ["1 ms", 0.4]] (held after the last),
//                               # for set = "name" or region = {...} (bond midpoint), else all bonds
// The time step accounts for bonds made later or stiffened by a schedule through an a-priori bound
// (12 bonds on the smallest grain, stiffest set, largest lambda; BondModel::omega2_bound else).
#pragma once
#include <cstdint>
#include <string>

#include "engine/simulation.h"
#include "porelab/toml_reader.h"

namespace porescale {

// Reads [bonds] and either cements now (when = "start") or registers the step hook that will.
void read_bonds_section(const porelab::TomlTable& t, Simulation& sim, uint64_t seed);

}  // namespace porescale

// Rolling and twisting sub-models of a granular contact law (contact/granular_law.h; LAMMPS
// GRANULAR's gran_sub_mod_rolling and gran_sub_mod_twisting): a resisting torque from the
// relative rolling or twisting rotation of the two bodies at the contact.
//   None: no resistance (the laws of the seed: spheres roll and twist freely; rotation is resisted
//     only through tangential friction).
// A model is a struct with `name`, `Params`, `mix(material, material)`, `active` true, `history`
// (whether it keeps a rolling history per contact) and
//   static void torque(const Params&, const ContactCoefficients&, double fn, const double w_rel[3],
//                      const double n[3], double r_eff, double dt, double hr[3], double m[3])
// adding to m the torque on body i (the reaction -m acts on j) from the relative angular velocity
// w_rel = w_i - w_j (a wall: w_i) and the unit normal n; the composition adds it to both bodies'
// torques in the pair and wall passes.  hr is the contact's rolling history (in/out; the pair
// list's and each wall's `rolling` slots, kept, carried over rebuilds and checkpointed only when
// the law's model has `history`, and zeroed when the contact opens); a model with history also has
//   static double energy(const Params&, double k_t, double r_eff, const double hr[3])
// (its stored elastic energy, J, at the contact's tangential stiffness k_t) and
// rotational_stiffness(Params, k_t, r_eff) (N m/rad, for the time step).  Models: None (below),
// ConstantTorque (rolling_constant_torque.cpp), Epsd (rolling_epsd.h).
#pragma once

#include <algorithm>

#include "contact/contact.h"
#include "core/material.h"

namespace porescale {

namespace rolling {
struct None {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr bool history = false;
  struct Params {};
  static Params mix(const Material&, const Material&) { return {}; }
};
// The one parameter of the rolling models with a friction limit (ConstantTorque, Epsd): mu_r,
// dimensionless, the material key `rolling_friction` (0..1, default 0), mixed as the smaller of
// the two materials' values.
struct FrictionLimited {
  struct Params {
    double mu_r;  // rolling friction coefficient
  };
  static MaterialKey key(const char* meaning) { return {"rolling_friction", 0.0, 0.0, 1.0, meaning}; }
  static Params mix(const Material& a, const Material& b) { return {std::min(a.coefficient("rolling_friction"), b.coefficient("rolling_friction"))}; }
};
}  // namespace rolling

namespace twisting {
struct None {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr bool history = false;
  struct Params {};
  static Params mix(const Material&, const Material&) { return {}; }
};
}  // namespace twisting

}  // namespace porescale

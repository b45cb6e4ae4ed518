// Rolling and twisting sub-models of a granular contact law (contact/granular_law.h; LAMMPS
// GRANULAR's gran_sub_mod_rolling and gran_sub_mod_twisting): a resisting torque from the
// relative rolling or twisting rotation of the two bodies at the contact.
//   None: no resistance (the laws of the seed: spheres roll and twist freely; rotation is resisted
//     only through tangential friction).
// A model is a struct with `name`, `Params`, `mix(material, material)`, `active` true and
//   static void torque(const Params&, const ContactCoefficients&, double fn, const double w_rel[3],
//                      const double n[3], double r_eff, double dt, double m[3])
// giving the torque m on body i (the reaction -m acts on j) from the relative angular velocity
// w_rel = w_i - w_j (a wall: w_i) and the unit normal n; the composition adds it to both bodies'
// torques in the pair and wall passes.  Models that need their own spring history (e.g. the SDS
// rolling spring of Luding 2008) need a history slot per contact as well, which the pair list does
// not provide yet.
#pragma once

#include "contact/contact.h"
#include "core/material.h"

namespace porescale {

namespace rolling {
struct None {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  struct Params {};
  static Params mix(const Material&, const Material&) { return {}; }
};
}  // namespace rolling

namespace twisting {
struct None {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  struct Params {};
  static Params mix(const Material&, const Material&) { return {}; }
};
}  // namespace twisting

}  // namespace porescale

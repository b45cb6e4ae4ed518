// Rolling resistance by a constant directional torque (model A of Ai, Chen, Rotter & Ooi 2011,
// "Assessment of rolling resistance models in discrete element simulations", Powder Technol.
// 206; LIGGGHTS `rolling_friction cdt`):
//   M_r = -mu_r R* |F_N| w_r / |w_r|,   w_r = w_rel - (w_rel . n) n,   w_rel = w_i - w_j
// on body i (the reaction +M_r on j; a wall does not rotate, w_rel = w_i).  A sphere rolling on a
// plane under gravity then decelerates at a = 5/7 mu_r g (I = 2/5 m R^2), which
// tests/porescale/test_rolling_resistance.cpp checks.
// Units: mu_r dimensionless (the material key `rolling_friction`, mixed as the minimum of the two
// materials'), R* m, F_N N, M_r N m.
// Limits: the torque has no stiffness, so it does not change the time step, but it does not
// vanish as w_r -> 0: a sphere brought to rest rocks with |w_r| ~ M_r dt / I instead of stopping
// exactly (model A's known shortcoming; the spring-dashpot of rolling_epsd.h brings it to rest).  No twisting resistance.
//
// The law `hertz_mindlin_rolling` = Hertz + Viscoelastic + MindlinHistory + this model, registered
// here: this file is all that adding the rolling resistance took.
#include <algorithm>
#include <cmath>

#include "contact/contact_law_impl.h"
#include "contact/hertz_mindlin.h"

namespace porescale {

namespace rolling {

struct ConstantTorque : FrictionLimited {
  static constexpr const char* name = "constant_torque";
  static constexpr bool active = true;
  static constexpr bool history = false;
  static std::vector<MaterialKey> material_keys() { return {key("mu_r: rolling resistance torque mu_r R* |F_N|")}; }
  [[gnu::always_inline]] static inline void torque(const Params& p, const ContactCoefficients&, double fn, const double w[3], const double n[3],
                                                   double r_eff, double, double*, double m[3]) {
    const double wn = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
    const double rx = w[0] - wn * n[0], ry = w[1] - wn * n[1], rz = w[2] - wn * n[2];
    const double len2 = rx * rx + ry * ry + rz * rz;
    const double scale = len2 > 0.0 ? -p.mu_r * r_eff * std::abs(fn) / std::sqrt(len2 > 0.0 ? len2 : 1.0) : 0.0;
    m[0] += scale * rx;
    m[1] += scale * ry;
    m[2] += scale * rz;
  }
};

}  // namespace rolling

struct HertzMindlinRolling : GranularLaw<normal::Hertz, damping::Viscoelastic, tangential::MindlinHistory, rolling::ConstantTorque> {
  static constexpr const char* name = "hertz_mindlin_rolling";
};

static const bool hertz_mindlin_rolling_registered = register_granular_law<HertzMindlinRolling>();

}  // namespace porescale

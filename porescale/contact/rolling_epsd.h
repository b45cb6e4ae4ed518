// Elastic-plastic spring-dashpot rolling resistance (model C of Ai, Chen, Rotter & Ooi 2011,
// "Assessment of rolling resistance models in discrete element simulations", Powder Technol. 206;
// the spring of LIGGGHTS `rolling_friction epsd2`):
//   M_s <- M_s rotated into the current tangent plane (its length kept) - k_r w_r dt
//   |M_s| <= mu_r R* |F_N|   (beyond it the spring is scaled back to it: full mobilisation)
//   M_r = M_s - d_r w_r while |M_s| < mu_r R* |F_N|,   M_r = M_s at the limit
//   k_r = k_T R*^2,   d_r = d_T R*^2,   w_r = w_rel - (w_rel . n) n,   w_rel = w_i - w_j
// i.e. the contact's tangential spring and dashpot acting on the relative rolling rotation with the
// lever R*.  M_r acts on body i (the reaction -M_r on j; a wall does not rotate, w_rel = w_i).
// The spring M_s is the contact's rolling history (reset when the contact opens).  Below the limit
// a relative rolling rotation theta_r gives M_s = -k_r theta_r and stores M_s^2 / (2 k_r); at the
// limit the torque is the constant torque of model A (rolling_constant_torque.cpp), so a sphere
// rolling on a plane under gravity decelerates at 5/7 mu_r g, and, unlike model A, the dashpot
// then brings it to rest.
// Units: mu_r dimensionless (the material key `rolling_friction`, mixed as the minimum of the two
// materials'), k_T N/m and d_T N s/m (the tangential model's, at the overlap), R* m, k_r N m/rad,
// d_r N m s/rad, M N m.
// Limits: the rolling mode k_r (1/I_i + 1/I_j) is always slower than the contact's tangential-
// rotational one k_T (1/m* + R_i^2/I_i + R_j^2/I_j), so the automatic step needs no change (it
// includes it anyway: ContactLawImpl::generic_time_scale).  No twisting resistance.  LIGGGHTS' epsd2
// has the same spring without the dashpot; its epsd takes k_r = 2.25 k_N mu_r^2 R*^2 and a
// dashpot from a separate coefficient.
//
// Laws (registered in rolling_epsd.cpp): `linear_epsd` (the linear law of linear.h + this model)
// and `hertz_mindlin_epsd` (hertz_mindlin.h + this model).
#pragma once
#include <algorithm>
#include <cmath>

#include "contact/granular_law.h"
#include "contact/hertz_mindlin.h"
#include "contact/linear.h"

namespace porescale {

namespace rolling {

struct Epsd : FrictionLimited {
  static constexpr const char* name = "epsd";
  static constexpr bool active = true;
  static constexpr bool history = true;
  static std::vector<MaterialKey> material_keys() { return {key("mu_r: rolling spring-dashpot k_T R*^2, d_T R*^2 up to mu_r R* |F_N|")}; }
  // k_r, N m/rad, from the contact's tangential stiffness k_T
  static double rotational_stiffness(const Params&, double k_t, double r_eff) { return k_t * r_eff * r_eff; }
  [[gnu::always_inline]] static inline void torque(const Params& p, const ContactCoefficients& c, double fn, const double w[3],
                                                   const double n[3], double r_eff, double dt, double hr[3], double m[3]) {
    const double r2 = r_eff * r_eff;
    const double k_r = c.k_t * r2, d_r = c.d_t * r2;
    // the stored spring rotated into the tangent plane, its length kept (as the tangential spring)
    const double len2 = hr[0] * hr[0] + hr[1] * hr[1] + hr[2] * hr[2];
    const double hn = hr[0] * n[0] + hr[1] * n[1] + hr[2] * n[2];
    double mx = hr[0] - hn * n[0], my = hr[1] - hn * n[1], mz = hr[2] - hn * n[2];
    const double new2 = mx * mx + my * my + mz * mz;
    const double keep = new2 > 0.0 ? std::sqrt(len2 / (new2 > 0.0 ? new2 : 1.0)) : 1.0;
    const double wn = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
    const double rx = w[0] - wn * n[0], ry = w[1] - wn * n[1], rz = w[2] - wn * n[2];
    mx = mx * keep - k_r * rx * dt;
    my = my * keep - k_r * ry * dt;
    mz = mz * keep - k_r * rz * dt;
    const double cap = p.mu_r * r_eff * std::abs(fn);
    const double m2 = mx * mx + my * my + mz * mz;
    const bool limit = m2 > cap * cap;
    const double scale = limit ? cap / std::sqrt(m2 > 0.0 ? m2 : 1.0) : 1.0;
    const double damp = limit ? 0.0 : d_r;
    hr[0] = mx * scale;
    hr[1] = my * scale;
    hr[2] = mz * scale;
    m[0] += hr[0] - damp * rx;
    m[1] += hr[1] - damp * ry;
    m[2] += hr[2] - damp * rz;
  }
  // stored energy of the spring, J, at the contact's tangential stiffness k_t
  static double energy(const Params& p, double k_t, double r_eff, const double hr[3]) {
    const double k_r = rotational_stiffness(p, k_t, r_eff);
    return k_r > 0.0 ? (hr[0] * hr[0] + hr[1] * hr[1] + hr[2] * hr[2]) / (2.0 * k_r) : 0.0;
  }
};

}  // namespace rolling

struct LinearEpsd : GranularLaw<normal::Hooke, damping::Restitution, tangential::LinearHistory, rolling::Epsd> {
  static constexpr const char* name = "linear_epsd";
};

struct HertzMindlinEpsd : GranularLaw<normal::Hertz, damping::Viscoelastic, tangential::MindlinHistory, rolling::Epsd> {
  static constexpr const char* name = "hertz_mindlin_epsd";
};

}  // namespace porescale

// Linear spring-dashpot contact, seed Eqs. 2.48-2.52:
//   F_N = k_N delta + d_N d(delta)/dt                    (2.49)
//   k_N = 2 E_c (R_1 + R_2)                              (2.50)
//   F_T = -k_T xi_T - d_T v_T, |F_T| <= mu F_N           (2.51, 2.52)
//   (the dashpot acts while the contact sticks; the Coulomb test is on the spring: contact.h)
// Units: E_c Pa, k N/m, d N s/m.  Parameters per material pair: E_c = 2 E_i E_j / (E_i + E_j)
// (the material's `youngs` is read as the contact modulus E_c), k_T = (k_T/k_N) k_N with the
// ratio averaged, mu = min(mu_i, mu_j), e = min(e_i, e_j).  Damping: d_N = 2 zeta sqrt(m* k_N),
// d_T = 2 zeta sqrt(m* k_T), zeta from the restitution e (contact.h), so the normal restitution is
// exactly e for a binary collision.  The normal force is not clipped at zero (as LIGGGHTS), which
// is what makes e exact, unless the scene sets `limit_damping` (F_N >= 0; e is then higher).  Particle-wall: the wall acts as a mirror sphere, r_sum = 2 R_i.
// Limits: valid for small overlaps (delta/R << 1); no rolling resistance; no cohesion.
#pragma once
#include <cmath>

#include "contact/contact.h"
#include "core/material.h"

namespace porescale {

struct LinearSpringDashpot {
  static constexpr const char* name = "linear";

  struct Params {
    double contact_modulus;  // E_c, Pa
    double stiffness_ratio;  // k_T / k_N
    double damping_ratio;    // zeta, from restitution
    double friction;         // mu
    double sqrt_stiffness_ratio;  // sqrt(k_T / k_N): d_T = d_N sqrt(k_T / k_N)
    double min_normal = -INFINITY;  // floor of F_N, N (0 with limit_damping)
  };

  static Params mix(const Material& a, const Material& b) {
    Params p;
    p.contact_modulus = 2.0 * a.youngs * b.youngs / (a.youngs + b.youngs);
    p.stiffness_ratio = 0.5 * (a.stiffness_ratio + b.stiffness_ratio);
    p.damping_ratio = damping_ratio_from_restitution(std::min(a.restitution, b.restitution));
    p.friction = std::min(a.friction, b.friction);
    p.sqrt_stiffness_ratio = std::sqrt(p.stiffness_ratio);
    return p;
  }

  static double normal_stiffness(const Params& p, double r_sum) { return 2.0 * p.contact_modulus * r_sum; }

  [[gnu::always_inline]] static inline ContactCoefficients coefficients(const Params& p, double, double, double r_sum,
                                                                         double m_eff) {
    const double k_n = normal_stiffness(p, r_sum);
    const double d_n = 2.0 * p.damping_ratio * std::sqrt(m_eff * k_n);
    return {k_n, k_n, d_n, p.stiffness_ratio * k_n, d_n * p.sqrt_stiffness_ratio, p.friction, p.min_normal};
  }

  static void force(const Params& p, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) {
    contact_force(coefficients(p, c.overlap, c.r_eff, c.r_sum, c.m_eff), c, history, dt, out);
  }

  // Stored elastic energy, J: normal 1/2 k_N delta^2 (so F_N = -dE/d(-delta)) plus 1/2 k_T |xi|^2.
  static double energy(const Params& p, double overlap, double r_eff, double r_sum, const Vec3& history) {
    const double k_n = normal_stiffness(p, r_sum);
    return 0.5 * k_n * overlap * overlap + 0.5 * p.stiffness_ratio * k_n * history.squaredNorm();
  }

  // Largest stiffness/mass ratio of this pair, 1/s^2, for the critical time step: the normal mode
  // k_N/m* and the coupled tangential-rotational mode k_T (1/m* + R_i^2/I_i + R_j^2/I_j).
  static double omega2(const Params& p, double r_sum, double m_eff, double rot_factor) {
    const double k_n = normal_stiffness(p, r_sum);
    return std::max(k_n / m_eff, p.stiffness_ratio * k_n * rot_factor);
  }
};

}  // namespace porescale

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
// Composition (contact/granular_law.h): normal::Hooke, damping::Restitution, tangential::LinearHistory.
#pragma once
#include <algorithm>

#include "contact/granular_law.h"

namespace porescale {

struct LinearSpringDashpot : GranularLaw<normal::Hooke, damping::Restitution, tangential::LinearHistory> {
  static constexpr const char* name = "linear";

  // Largest stiffness/mass ratio of this pair, 1/s^2, for the critical time step: the normal mode
  // k_N/m* and the coupled tangential-rotational mode k_T (1/m* + R_i^2/I_i + R_j^2/I_j).
  static double omega2(const Params& p, double r_sum, double m_eff, double rot_factor) {
    const double k_n = normal::Hooke::stiffness(p.normal, r_sum);
    return std::max(k_n / m_eff, p.tangential.stiffness_ratio * k_n * rot_factor);
  }
};
// the constant stiffness needs no overlap (linear.cpp)
template <>
inline constexpr bool has_own_time_scale<LinearSpringDashpot> = true;

}  // namespace porescale

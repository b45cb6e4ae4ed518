// Damping sub-models of a granular contact law (contact/granular_law.h; LAMMPS GRANULAR's
// gran_sub_mod_damping): the normal dashpot d_N of F_N = k_N delta - d_N v_n, from the restitution
// coefficient e = min(e_i, e_j).
//   Restitution (linear oscillator, seed Eq. 2.49): d_N = 2 zeta sqrt(m* k_N) with
//     zeta = -ln e / sqrt(pi^2 + ln^2 e), which gives exactly e in a binary collision of a Hooke
//     contact.
//   Viscoelastic (Tsuji et al. 1992, Di Renzo & Di Maio 2004; LIGGGHTS "model hertz"):
//     d_N = -2 sqrt(5/6) beta sqrt(S_N m*), beta = ln e / sqrt(ln^2 e + pi^2), with the tangent
//     stiffness S_N of the normal model.
// Units: N s/m.  Limits: e in (0, 1]; the dashpot may pull near separation unless the scene sets
// `limit_damping` (F_N >= 0, contact.h).
#pragma once
#include <algorithm>
#include <cmath>

#include "contact/contact.h"
#include "contact/normal.h"
#include "core/material.h"

namespace porescale::damping {

struct Restitution {
  static constexpr const char* name = "restitution";
  struct Params {
    double damping_ratio;  // zeta
  };
  static Params mix(const Material& a, const Material& b) { return {damping_ratio_from_restitution(std::min(a.restitution, b.restitution))}; }
  [[gnu::always_inline]] static inline double coefficient(const Params& p, const NormalState& n, double m_eff) {
    return 2.0 * p.damping_ratio * std::sqrt(m_eff * n.k_n);
  }
  static double ratio(const Params& p) { return p.damping_ratio; }  // of critical, for the time step
};

struct Viscoelastic {
  static constexpr const char* name = "viscoelastic";
  struct Params {
    double beta;  // ln e / sqrt(ln^2 e + pi^2), <= 0
  };
  static Params mix(const Material& a, const Material& b) {
    const double l = std::log(std::min(a.restitution, b.restitution));
    return {l / std::sqrt(l * l + M_PI * M_PI)};
  }
  [[gnu::always_inline]] static inline double coefficient(const Params& p, const NormalState& n, double m_eff) {
    constexpr double k56 = 1.8257418583505538;  // 2 sqrt(5/6)
    return -k56 * p.beta * std::sqrt(n.s_n * m_eff);
  }
  static double ratio(const Params& p) { return std::sqrt(5.0 / 6.0) * std::abs(p.beta); }
};

}  // namespace porescale::damping

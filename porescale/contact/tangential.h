// Tangential sub-models of a granular contact law (contact/granular_law.h; LAMMPS GRANULAR's
// gran_sub_mod_tangential): the tangential spring k_T and dashpot d_T of the history rule of
// contact.h (a spring in series with a Coulomb slider, mu = min(mu_i, mu_j), the dashpot beside
// the spring while it sticks; seed Eqs. 2.51-2.52).
//   LinearHistory: k_T = (k_T/k_N) k_N with the materials' `stiffness_ratio` averaged,
//     d_T = d_N sqrt(k_T/k_N) (the same damping ratio as the normal dashpot).
//   MindlinHistory (Mindlin 1949, as LIGGGHTS "tangential history" with Hertz): k_T = S_T =
//     8 G* sqrt(R* delta), 1/G* = 2(2 - nu_i)(1 + nu_i)/E_i + 2(2 - nu_j)(1 + nu_j)/E_j,
//     d_T = d_N sqrt(S_T/S_N) (needs the Hertz normal state: root = sqrt(R* delta)).
// Units: N/m, N s/m.  Energy of the spring 1/2 k_T |xi|^2.
#pragma once
#include <algorithm>
#include <cmath>

#include "contact/normal.h"
#include "core/material.h"

namespace porescale::tangential {

struct LinearHistory {
  static constexpr const char* name = "linear_history";
  struct Params {
    double stiffness_ratio;       // k_T / k_N
    double friction;              // mu
    double sqrt_stiffness_ratio;  // sqrt(k_T / k_N)
  };
  static Params mix(const Material& a, const Material& b) {
    Params p;
    p.stiffness_ratio = 0.5 * (a.stiffness_ratio + b.stiffness_ratio);
    p.friction = std::min(a.friction, b.friction);
    p.sqrt_stiffness_ratio = std::sqrt(p.stiffness_ratio);
    return p;
  }
  [[gnu::always_inline]] static inline void coefficients(const Params& p, const NormalState& n, double d_n, double& k_t, double& d_t) {
    k_t = p.stiffness_ratio * n.k_n;
    d_t = d_n * p.sqrt_stiffness_ratio;
  }
  static double energy(const Params& p, const NormalState& n, double history2) { return 0.5 * p.stiffness_ratio * n.k_n * history2; }
};

struct MindlinHistory {
  static constexpr const char* name = "mindlin_history";
  struct Params {
    double shear_eff;    // G*, Pa
    double friction;     // mu
    double shear_ratio;  // sqrt(S_T / S_N) = sqrt(4 G* / E*), so d_T costs no extra root
  };
  static Params mix(const Material& a, const Material& b) {
    Params p;
    p.shear_eff = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / a.youngs + 2 * (2 - b.poisson) * (1 + b.poisson) / b.youngs);
    p.friction = std::min(a.friction, b.friction);
    p.shear_ratio = std::sqrt(4.0 * p.shear_eff / normal::Hertz::mix(a, b).youngs_eff);
    return p;
  }
  [[gnu::always_inline]] static inline void coefficients(const Params& p, const NormalState& n, double d_n, double& k_t, double& d_t) {
    k_t = 8.0 * p.shear_eff * n.root;
    d_t = d_n * p.shear_ratio;
  }
  static double energy(const Params& p, const NormalState& n, double history2) { return 0.5 * 8.0 * p.shear_eff * n.root * history2; }
};

}  // namespace porescale::tangential

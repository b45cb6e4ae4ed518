// Normal sub-models of a granular contact law (contact/granular_law.h; LAMMPS GRANULAR's
// gran_sub_mod_normal): the elastic normal force and its stiffness at an overlap.
//   Hooke (seed Eqs. 2.49-2.50): F_N = k_N delta, k_N = 2 E_c (R_i + R_j), with the contact modulus
//     E_c = 2 E_i E_j / (E_i + E_j) (a material's `youngs` read as E_c).  Energy 1/2 k_N delta^2.
//   Hertz (Johnson 1985, Sec. 4.2): F_N = 4/3 E* sqrt(R*) delta^(3/2), tangent stiffness
//     S_N = 2 E* sqrt(R* delta), with 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j.  Energy
//     8/15 E* sqrt(R*) delta^(5/2).
// Units: E Pa, R and delta m, k N/m, F N.  Particle-wall: R* = R_i, R_i + R_j = 2 R_i (the wall as a
// mirror sphere).  Limits: small overlaps, delta/R << 1; no adhesion.
// A normal model gives a NormalState: the secant stiffness k_n (elastic F_N = k_n delta), the
// tangent stiffness s_n = dF_N/d delta, and root = sqrt(R* delta) (Hertz; 0 for Hooke), which the
// damping and tangential models may use.
#pragma once
#include <cmath>

#include "core/material.h"

namespace porescale {

struct NormalState {
  double k_n;   // secant stiffness, N/m
  double s_n;   // tangent stiffness, N/m
  double root;  // sqrt(R* delta), m (Hertz); 0 otherwise
};

namespace normal {

struct Hooke {
  static constexpr const char* name = "hooke";
  struct Params {
    double contact_modulus;  // E_c, Pa
  };
  static Params mix(const Material& a, const Material& b) { return {2.0 * a.youngs * b.youngs / (a.youngs + b.youngs)}; }
  static double stiffness(const Params& p, double r_sum) { return 2.0 * p.contact_modulus * r_sum; }
  [[gnu::always_inline]] static inline NormalState state(const Params& p, double, double, double r_sum) {
    const double k_n = stiffness(p, r_sum);
    return {k_n, k_n, 0.0};
  }
  static double energy(const Params& p, double overlap, double, double r_sum) {
    const double k_n = stiffness(p, r_sum);
    return 0.5 * k_n * overlap * overlap;
  }
};

struct Hertz {
  static constexpr const char* name = "hertz";
  struct Params {
    double youngs_eff;  // E*, Pa
  };
  static Params mix(const Material& a, const Material& b) {
    return {1.0 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs)};
  }
  [[gnu::always_inline]] static inline NormalState state(const Params& p, double overlap, double r_eff, double) {
    const double root = std::sqrt(r_eff * overlap);
    const double s_n = 2.0 * p.youngs_eff * root;
    return {(2.0 / 3.0) * s_n, s_n, root};
  }
  // Elastic normal force 4/3 E* sqrt(R*) delta^1.5, N.
  static double force(const Params& p, double overlap, double r_eff) { return 4.0 / 3.0 * p.youngs_eff * std::sqrt(r_eff * overlap) * overlap; }
  static double energy(const Params& p, double overlap, double r_eff, double) {
    const double root = std::sqrt(r_eff * overlap);
    return 8.0 / 15.0 * p.youngs_eff * root * overlap * overlap;
  }
};

}  // namespace normal
}  // namespace porescale

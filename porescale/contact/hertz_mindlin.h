// Hertz-Mindlin contact with viscous damping from the restitution coefficient (seed chapter 7;
// Di Renzo & Di Maio 2004 as in LIGGGHTS "model hertz tangential history"):
//   F_N = 4/3 E* sqrt(R*) delta^(3/2) + gamma_N d(delta)/dt
//   S_N = 2 E* sqrt(R* delta),  S_T = 8 G* sqrt(R* delta),  k_T = S_T
//   beta = ln e / sqrt(ln^2 e + pi^2),  gamma_{N,T} = -2 sqrt(5/6) beta sqrt(S_{N,T} m*)
//   F_T = -k_T xi - gamma_T v_T while sticking, -k_T xi while sliding,  |F_T| <= mu |F_N|
//   (the tangential rule, its Coulomb test on the spring and the dashpot's cap: contact.h)
// with 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j and 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j.
// Units: E, G Pa; R m; delta m; F N.  Mixing: mu = min, e = min.  Particle-wall: R* = R_i.
// Limits: elastic Hertz for small overlaps, delta/R << 1; no rolling resistance, no cohesion.
// Composition (contact/granular_law.h): normal::Hertz, damping::Viscoelastic, tangential::MindlinHistory.
#pragma once
#include <cmath>

#include "contact/granular_law.h"

namespace porescale {

struct HertzMindlin : GranularLaw<normal::Hertz, damping::Viscoelastic, tangential::MindlinHistory> {
  static constexpr const char* name = "hertz_mindlin";

  // Elastic normal force 4/3 E* sqrt(R*) delta^1.5, N.
  static double elastic_normal_force(const Params& p, double overlap, double r_eff) { return normal::Hertz::force(p.normal, overlap, r_eff); }

  // Undamped Hertz collision of two bodies at approach speed v: duration and peak overlap
  // (Johnson 1985, Contact Mechanics, Sec. 11.4).
  static double contact_duration(const Params& p, double r_eff, double m_eff, double v) {
    // t = 2 (delta_max / v) * int_0^1 dx / sqrt(1 - x^(5/2)); the integral is B(2/5, 1/2) / (5/2).
    const double integral = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));
    return 2.0 * integral * peak_overlap(p, r_eff, m_eff, v) / v;
  }
  static double peak_overlap(const Params& p, double r_eff, double m_eff, double v) {
    return std::pow(15.0 * m_eff * v * v / (16.0 * p.normal.youngs_eff * std::sqrt(r_eff)), 0.4);
  }
};

}  // namespace porescale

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
#pragma once
#include <cmath>

#include "contact/contact.h"
#include "core/material.h"

namespace porescale {

struct HertzMindlin {
  static constexpr const char* name = "hertz_mindlin";

  struct Params {
    double youngs_eff;  // E*, Pa
    double shear_eff;   // G*, Pa
    double beta;        // ln e / sqrt(ln^2 e + pi^2), <= 0
    double friction;    // mu
    double shear_ratio; // sqrt(S_T / S_N) = sqrt(4 G* / E*), so gamma_T costs no extra root
    double min_normal = -INFINITY;  // floor of F_N, N (0 with limit_damping)
  };

  static Params mix(const Material& a, const Material& b) {
    Params p;
    p.youngs_eff = 1.0 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs);
    p.shear_eff = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / a.youngs + 2 * (2 - b.poisson) * (1 + b.poisson) / b.youngs);
    const double l = std::log(std::min(a.restitution, b.restitution));
    p.beta = l / std::sqrt(l * l + M_PI * M_PI);
    p.friction = std::min(a.friction, b.friction);
    p.shear_ratio = std::sqrt(4.0 * p.shear_eff / p.youngs_eff);
    return p;
  }

  // Elastic normal force 4/3 E* sqrt(R*) delta^1.5, N.
  static double elastic_normal_force(const Params& p, double overlap, double r_eff) {
    return 4.0 / 3.0 * p.youngs_eff * std::sqrt(r_eff * overlap) * overlap;
  }

  [[gnu::always_inline]] static inline ContactCoefficients coefficients(const Params& p, double overlap, double r_eff, double,
                                                                         double m_eff) {
    const double root = std::sqrt(r_eff * overlap);
    const double s_n = 2.0 * p.youngs_eff * root;
    constexpr double k56 = 1.8257418583505538;  // 2 sqrt(5/6)
    const double g_n = -k56 * p.beta * std::sqrt(s_n * m_eff);
    return {(2.0 / 3.0) * s_n, s_n, g_n, 8.0 * p.shear_eff * root, g_n * p.shear_ratio, p.friction, p.min_normal};
  }

  static void force(const Params& p, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) {
    contact_force(coefficients(p, c.overlap, c.r_eff, c.r_sum, c.m_eff), c, history, dt, out);
  }

  // Stored elastic energy, J: 8/15 E* sqrt(R*) delta^(5/2) (its -d/d(-delta) is the Hertz force)
  // plus the tangential spring 1/2 k_T |xi|^2 at the current overlap.
  static double energy(const Params& p, double overlap, double r_eff, double r_sum, const Vec3& history) {
    const double root = std::sqrt(r_eff * overlap);
    return 8.0 / 15.0 * p.youngs_eff * root * overlap * overlap +
           0.5 * 8.0 * p.shear_eff * root * history.squaredNorm();
  }

  // Undamped Hertz collision of two bodies at approach speed v: duration and peak overlap
  // (Johnson 1985, Contact Mechanics, Sec. 11.4).
  static double contact_duration(const Params& p, double r_eff, double m_eff, double v) {
    // t = 2 (delta_max / v) * int_0^1 dx / sqrt(1 - x^(5/2)); the integral is B(2/5, 1/2) / (5/2).
    const double integral = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));
    return 2.0 * integral * peak_overlap(p, r_eff, m_eff, v) / v;
  }
  static double peak_overlap(const Params& p, double r_eff, double m_eff, double v) {
    return std::pow(15.0 * m_eff * v * v / (16.0 * p.youngs_eff * std::sqrt(r_eff)), 0.4);
  }
};

}  // namespace porescale

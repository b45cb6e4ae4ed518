// What the engine hands a contact law for one touching pair (particle-particle or particle-wall),
// and what it gets back.  A law is a stateless kernel: the tangential spring history is owned by
// the pair (or the particle-wall slot) and passed in by reference.
#pragma once
#include <cmath>

#include "core/types.h"

namespace porescale {

struct ContactInput {
  double overlap;  // delta = R_i + R_j - |x_i - x_j| (seed Eq. 2.48), m; > 0 when touching
  double r_eff;    // R* = R_i R_j / (R_i + R_j), m; particle-wall: R_i (flat wall)
  double r_sum;    // R_i + R_j, m; particle-wall: 2 R_i (the wall acts as a mirror sphere)
  double m_eff;    // m* = m_i m_j / (m_i + m_j), kg; particle-wall: m_i
  Vec3 normal;     // unit normal from j (or the wall) towards i
  Vec3 v_rel;      // velocity of i relative to j at the contact point, m/s (half-step velocities,
                   // consistent with the position update that loads the tangential spring)
};

struct ContactOutput {
  Vec3 force = Vec3::Zero();       // total force on i (the reaction on j is -force), N
  Vec3 tangential = Vec3::Zero();  // tangential part of force, N (drives the torques)
  double normal_force = 0.0;       // signed normal force along +normal, N
  double normal_stiffness = 0.0;   // dF_N/d delta at this overlap, N/m (servo gain, time step)
  double normal_damping = 0.0;     // dashpot coefficient d_N, N s/m (servo gain)
  bool sliding = false;            // Coulomb cap active
};

// Tangential spring history, common to both laws (seed Eqs. 2.51-2.52): the spring is first
// rotated into the current tangent plane keeping its length, then loaded by v_t dt; the trial
// force -k_T xi - d_T v_t is capped at mu |F_N|, and on sliding the spring is reset to the length
// that reproduces the capped force (as LAMMPS/LIGGGHTS "tangential history").
[[gnu::always_inline]] inline Vec3 tangential_force(Vec3& history, const Vec3& n, const Vec3& v_t, double k_t, double d_t,
                                                    double friction, double normal_force, double dt, bool& sliding) {
  const double len2 = history.squaredNorm();
  if (len2 > 0.0) {
    history -= history.dot(n) * n;
    const double new2 = history.squaredNorm();
    if (new2 > 0.0) history *= std::sqrt(len2 / new2);
  }
  history += v_t * dt;
  Vec3 f = -k_t * history - d_t * v_t;
  const double cap = friction * std::abs(normal_force);
  const double f2 = f.squaredNorm();
  sliding = f2 > cap * cap;
  if (sliding) {
    f *= cap / std::sqrt(f2);
    history = k_t > 0.0 ? Vec3(-(f + d_t * v_t) / k_t) : Vec3::Zero();
  }
  return f;
}

// Damping ratio that gives normal restitution e for a linear oscillator,
// e = exp(-pi zeta / sqrt(1 - zeta^2))  <=>  zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

}  // namespace porescale

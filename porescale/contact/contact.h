// What the engine hands a contact law for one touching pair (particle-particle or particle-wall),
// and what it gets back.  A law is a stateless kernel: the tangential spring history is owned by
// the pair (or the particle-wall slot) and passed in by reference.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/types.h"
#include "wall/wall_batch.h"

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
  bool sliding = false;            // the spring slid this step (Coulomb limit)
};

// What a law contributes at one overlap: the rest of the contact is common to both laws.
struct ContactCoefficients {
  double k_n;       // secant normal stiffness, elastic F_N = k_n delta, N/m
  double s_n;       // tangent normal stiffness dF_N/d delta, N/m
  double d_n;       // normal dashpot, N s/m
  double k_t;       // tangential spring, N/m
  double d_t;       // tangential dashpot, N s/m
  double friction;  // Coulomb coefficient mu
  double min_normal;  // floor of F_N, N: -inf (the dashpot may pull near separation) or 0 (limit_damping)
};

// One contact in plain doubles and without branches (so the pair pass can run it in SIMD lanes),
// seed Eqs. 2.49, 2.51-2.52, with the history-based Mindlin rule of LIGGGHTS ("tangential
// history"): a tangential spring in series with a Coulomb slider, a dashpot beside the spring.
//   F_N = max(k_n delta - d_n v_n, min_normal)     (v_n = v_rel . n, > 0 separating)
//   xi  <- xi rotated into the current tangent plane, its length kept; xi += v_t dt   (trial)
//   Coulomb test on the spring: k_t |xi| > mu |F_N|  ->  sliding: xi *= mu |F_N| / (k_t |xi|)
//   sticking: F_T = -k_t xi - d_t v_t, capped at mu |F_N| (the spring is left as it is)
//   sliding:  F_T = -k_t xi (= mu |F_N| against the stored spring)
// The dashpot acts only while the contact sticks: while it slides, the slider carries the whole
// tangential force and the dashpot has no elastic motion to damp (as LIGGGHTS).  Unlike LIGGGHTS,
// the sum of spring and dashpot is also capped while sticking: at first contact the dashpot
// (~ delta^1/4 for Hertz) exceeds mu F_N (~ delta^3/2), and an uncapped sum gives a tangential
// impulse above mu J_n in a sliding impact (LIGGGHTS 3.8: 1.17 mu J_n at e = 0.5).  The spring
// never stores the dashpot's share (LAMMPS gran/hertz/history resets it to -(F_capped + d_t v_t)/k_t,
// which at first contact stores a spring pointing against the slip that then pushes it), so the
// slip of a step, s = xi_trial - xi = (1 - ratio) xi_trial, lies along the spring and the friction
// force -k_t xi does work -k_t ratio (1 - ratio) |xi_trial|^2 <= 0 on it: friction never pushes
// the slip, and |F_T| <= mu |F_N| always.
// The Coulomb limit is mu |F_N| (as LIGGGHTS): near separation the unclipped normal dashpot can
// make F_N attractive, and friction then still acts; in a sliding impact the tangential impulse is
// mu times the integral of |F_N|, which exceeds mu J_n by twice the attractive impulse (3.4% of J_n
// at e = 0.5, 10% at e = 0.2 for Hertz).  With min_normal = 0 (`limit_damping`) there is no
// attraction and J_t = mu J_n; the restitution is then above e (e = 0.5 -> 0.55).
// n: unit normal from j to i; v: velocity of i relative to j at the contact point; h: spring
// history (in/out); outputs: total force on i (f), its tangential part (ft), F_N, and whether the
// spring slid this step.
[[gnu::always_inline]] inline void contact_force(const ContactCoefficients& c, double overlap, double dt, double nx, double ny,
                                                 double nz, double vx, double vy, double vz, double& hx, double& hy, double& hz,
                                                 double& fx, double& fy, double& fz, double& ftx, double& fty, double& ftz,
                                                 double& fn, bool& sliding) {
  const double vn = vx * nx + vy * ny + vz * nz;
  fn = std::max(c.k_n * overlap - c.d_n * vn, c.min_normal);
  const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
  const double len2 = hx * hx + hy * hy + hz * hz;
  const double hn = hx * nx + hy * ny + hz * nz;
  hx -= hn * nx;
  hy -= hn * ny;
  hz -= hn * nz;
  const double new2 = hx * hx + hy * hy + hz * hz;
  const double keep = new2 > 0.0 ? std::sqrt(len2 / (new2 > 0.0 ? new2 : 1.0)) : 1.0;
  hx = hx * keep + vtx * dt;
  hy = hy * keep + vty * dt;
  hz = hz * keep + vtz * dt;
  const double cap = c.friction * std::abs(fn);
  const double spring2 = c.k_t * c.k_t * (hx * hx + hy * hy + hz * hz);
  sliding = spring2 > cap * cap;
  // sticking: spring and dashpot as they are, the sum capped; sliding: the spring scaled back, no
  // dashpot.  One root serves both (the scaled quantity is the spring when sliding, the sum when not).
  const double d_t = sliding ? 0.0 : c.d_t;
  double tx = -c.k_t * hx - d_t * vtx, ty = -c.k_t * hy - d_t * vty, tz = -c.k_t * hz - d_t * vtz;
  const double f2 = tx * tx + ty * ty + tz * tz;
  const double q = sliding ? spring2 : f2;
  const double limit = cap / std::sqrt(q > 0.0 ? q : 1.0);
  const double ratio = sliding ? limit : 1.0;                      // of the spring
  const double scale = sliding || f2 > cap * cap ? limit : 1.0;     // of the force
  hx *= ratio;
  hy *= ratio;
  hz *= ratio;
  tx *= scale;
  ty *= scale;
  tz *= scale;
  ftx = tx;
  fty = ty;
  ftz = tz;
  fx = fn * nx + tx;
  fy = fn * ny + ty;
  fz = fn * nz + tz;
}

// The same on Eigen vectors, for single contacts (walls, tests).
inline void contact_force(const ContactCoefficients& cc, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) {
  double fn;
  contact_force(cc, c.overlap, dt, c.normal.x(), c.normal.y(), c.normal.z(), c.v_rel.x(), c.v_rel.y(), c.v_rel.z(), history.x(),
                history.y(), history.z(), out.force.x(), out.force.y(), out.force.z(), out.tangential.x(), out.tangential.y(),
                out.tangential.z(), fn, out.sliding);
  out.normal_force = fn;
  out.normal_stiffness = cc.s_n;
  out.normal_damping = cc.d_n;
}

// Damping ratio that gives normal restitution e for a linear oscillator,
// e = exp(-pi zeta / sqrt(1 - zeta^2))  <=>  zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

}  // namespace porescale

// A contact law composed of sub-models, as LAMMPS GRANULAR composes `pair granular` (normal,
// damping, tangential, rolling, twisting; src/GRANULAR/gran_sub_mod_*.h there):
//   GranularLaw<Normal, Damping, Tangential, Rolling, Twisting>
// with the sub-models of contact/normal.h, damping.h, tangential.h and rolling.h.  The composition
// is resolved at compile time, so the pair pass inlines it into its SIMD loops; a law is registered
// under a name (hertz_mindlin.cpp, linear.cpp: register_granular_law), and adding a sub-model means
// one header with the model and a registrar of the compositions it offers.
//
// Per contact: NormalState from the normal model; d_N from the damping model; k_T, d_T from the
// tangential model; the tangential history rule and Coulomb limit of contact.h on them; then the
// torques, n x F_T with each body's lever arm, plus the rolling and twisting torques.  One tail
// (contact_tail) serves the particle-particle and the particle-wall pass, so both compute a
// contact with the same arithmetic.
// Units: SI throughout (m, kg, s, N, N m).
#pragma once
#include <memory>
#include <vector>

#include "contact/contact.h"
#include "contact/damping.h"
#include "contact/normal.h"
#include "contact/rolling.h"
#include "contact/tangential.h"
#include "core/material.h"

namespace porescale {

// A law that brings its own time scale (its .cpp defines ContactLawImpl<Law>::own_time_scale)
// sets this to true; others use ContactLawImpl::generic_time_scale.
template <class Law>
inline constexpr bool has_own_time_scale = false;

template <class Normal, class Damping, class Tangential, class Rolling = rolling::None, class Twisting = twisting::None>
struct GranularLaw {
  using normal_model = Normal;
  using damping_model = Damping;
  using tangential_model = Tangential;
  using rolling_model = Rolling;
  using twisting_model = Twisting;
  // whether a contact keeps a rolling history beside its tangential spring (one slot: a twisting
  // model with a history of its own would need a second)
  static constexpr bool rolling_history = Rolling::history;
  static_assert(!Twisting::history, "a twisting history needs a slot of its own");

  struct Params {
    typename Normal::Params normal;
    typename Damping::Params damping;
    typename Tangential::Params tangential;
    typename Rolling::Params rolling;
    typename Twisting::Params twisting;
    double min_normal = -INFINITY;  // floor of F_N, N (0 with limit_damping)
  };

  static Params mix(const Material& a, const Material& b) {
    Params p;
    p.normal = Normal::mix(a, b);
    p.damping = Damping::mix(a, b);
    p.tangential = Tangential::mix(a, b);
    p.rolling = Rolling::mix(a, b);
    p.twisting = Twisting::mix(a, b);
    return p;
  }

  // The [[material]] coefficients of the sub-models that declare some (static material_keys()).
  static std::vector<MaterialKey> material_keys() {
    std::vector<MaterialKey> keys;
    const auto add = [&keys](auto model) {
      using M = decltype(model);
      if constexpr (requires { M::material_keys(); })
        for (const MaterialKey& k : M::material_keys()) keys.push_back(k);
    };
    add(Normal{});
    add(Damping{});
    add(Tangential{});
    add(Rolling{});
    add(Twisting{});
    return keys;
  }

  [[gnu::always_inline]] static inline ContactCoefficients coefficients(const Params& p, double overlap, double r_eff, double r_sum,
                                                                         double m_eff) {
    const NormalState n = Normal::state(p.normal, overlap, r_eff, r_sum);
    const double d_n = Damping::coefficient(p.damping, n, m_eff);
    double k_t, d_t;
    Tangential::coefficients(p.tangential, n, d_n, k_t, d_t);
    return {n.k_n, n.s_n, d_n, k_t, d_t, p.tangential.friction, p.min_normal};
  }

  static void force(const Params& p, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) {
    contact_force(coefficients(p, c.overlap, c.r_eff, c.r_sum, c.m_eff), c, history, dt, out);
  }

  // Stored elastic energy, J: the normal model's (its -d/d(-delta) is the elastic normal force)
  // plus the tangential spring 1/2 k_T |xi|^2 at the current overlap, plus a rolling spring's.
  static double energy(const Params& p, double overlap, double r_eff, double r_sum, const Vec3& history, const Vec3& rolling) {
    const NormalState n = Normal::state(p.normal, overlap, r_eff, r_sum);
    double e = Normal::energy(p.normal, overlap, r_eff, r_sum) + Tangential::energy(p.tangential, n, history.squaredNorm());
    if constexpr (Rolling::history) {
      double k_t, d_t;
      Tangential::coefficients(p.tangential, n, 0.0, k_t, d_t);
      e += Rolling::energy(p.rolling, k_t, r_eff, rolling.data());
    }
    return e;
  }
};

// The tail every contact shares (particle-particle and particle-wall): from the overlap, the unit
// normal n (towards i), the relative velocity v at the contact point, the spring history h
// (in/out), the relative angular velocity w = w_i - w_j (a wall: w_i; read only by rolling and
// twisting models), the rolling history r (in/out; touched only by a model with history) and the
// lever arms a_i, a_j, the total force f on i, the torques t_i, t_j on
// the two bodies (-a_i n x F_T and -a_j n x F_T, then + m and - m of the rolling and twisting
// models; for a wall t_j is not used), F_N and the coefficients.  Plain doubles, no branches: it
// runs in SIMD lanes inside the passes.
template <class Law>
[[gnu::always_inline]] inline ContactCoefficients contact_tail(const typename Law::Params& prm, double overlap, double r_eff, double r_sum,
                                                              double m_eff, double dt, double nx, double ny, double nz, double vx,
                                                              double vy, double vz, [[maybe_unused]] double wx, [[maybe_unused]] double wy,
                                                              [[maybe_unused]] double wz, double ai, double aj, double& hx, double& hy,
                                                              double& hz, [[maybe_unused]] double* hr, double* f, double* ti, double* tj,
                                                              double& fn) {
  const ContactCoefficients cc = Law::coefficients(prm, overlap, r_eff, r_sum, m_eff);
  double tx, ty, tz;
  bool sliding;
  contact_force(cc, overlap, dt, nx, ny, nz, vx, vy, vz, hx, hy, hz, f[0], f[1], f[2], tx, ty, tz, fn, sliding);
  const double qx = ny * tz - nz * ty, qy = nz * tx - nx * tz, qz = nx * ty - ny * tx;  // n x F_T
  ti[0] = -ai * qx;
  ti[1] = -ai * qy;
  ti[2] = -ai * qz;
  tj[0] = -aj * qx;
  tj[1] = -aj * qy;
  tj[2] = -aj * qz;
  using R = typename Law::rolling_model;
  using T = typename Law::twisting_model;
  if constexpr (R::active || T::active) {
    const double n[3] = {nx, ny, nz}, w[3] = {wx, wy, wz};
    double m[3] = {0.0, 0.0, 0.0};
    if constexpr (R::active) R::torque(prm.rolling, cc, fn, w, n, r_eff, dt, hr, m);
    if constexpr (T::active) T::torque(prm.twisting, cc, fn, w, n, r_eff, dt, nullptr, m);
    for (int k = 0; k < 3; ++k) {
      ti[k] += m[k];
      tj[k] -= m[k];
    }
  }
  return cc;
}

}  // namespace porescale

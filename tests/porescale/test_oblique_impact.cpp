// Oblique impacts in the sticking regime against rigid-body impact theory with a tangential
// coefficient of restitution beta (Maw, Barber & Fawcett 1976, Wear 38:101; Walton 1993, in
// Particulate Two-Phase Flow, Ch. 25; Schaefer, Dippel & Wolf 1996, J. Phys. I 6:5, Sec. 3).
// Linear law, no damping (e = 1), initial spin 0, u = tangential velocity of the contact point.
//
// Sphere-wall (mass m, radius R, I = 2/5 m R^2).  A tangential impulse J on the sphere changes the
// contact-point velocity by J (1/m + R^2/I) = J / m_t with m_t = 2m/7.  u' = -beta u then gives
//   J = -(1 + beta) m_t u,  v_t' = v_t - (1 + beta) (2/7) u,  R w' = (1 + beta) (5/7) u
// (w about n x t: the spin that rolls the sphere along the slip direction).
// Two equal spheres (relative velocity v_rel, impulse +J on i and -J on j, both torques R n x J in
// the same sense): J / m_t = J (2/m + 2 R^2/I), m_t = m/7, m* = m/2, so
//   v_rel,t' = v_rel,t - (1 + beta) (2/7) u,  R w_i' = R w_j' = (1 + beta) (5/14) u.
//
// Linear spring in the no-slip regime: the contact-point displacement xi obeys m_t xi'' = -k_T xi,
// u(t) = u cos(w_t t), w_t = sqrt(k_T / m_t) = sqrt(3.5 k_T / m) (wall), sqrt(7 k_T / m) (pair);
// the undamped normal contact lasts t_c = pi sqrt(m* / k_N), so beta = -cos(w_t t_c) with
// w_t t_c = pi sqrt(3.5 k_T / k_N) in both cases:
//   k_T / k_N = 1/14: w_t t_c = pi/2, beta = 0 (the contact point stops: rolling exit)
//   k_T / k_N = 2/7:  w_t t_c = pi,   beta = 1 (the contact-point velocity reverses)
// |F_T| / F_N = (k_T/k_N) (u/v_n) (w_n/w_t) sin(w_t t) / sin(w_n t): constant (2/7) u/v_n for
// beta = 1, but for beta = 0 it diverges as F_N -> 0 at the end of contact, so a short final
// slip is unavoidable; with u/v_n = 0.05 and mu = 0.5 it starts at ~99.5% of t_c and removes
// < 0.4% of the tangential impulse (the fraction of contact steps at the Coulomb cap is checked).
// The model departs from rigid-body theory by O(delta_max/R) (lever arm R - delta/2; measured:
// errors fall ~5x when v_n drops 5x) and by O(dt/t_c); v_n = 0.2 m/s (delta_max/R ~ 1e-3) and
// dt = t_c/100 keep both below 1%.
// Tolerance: 2% on the post-impact tangential velocity and spins; 1% on the normal rebound speed.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>

#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

constexpr double kRadius = 1e-3, kNormalSpeed = 0.2, kTangentialSpeed = 0.01, kFriction = 0.5;

struct Rebound {
  double tangential_velocity;  // sphere-wall: v_t'; pair: v_rel,t'
  double spin_i, spin_j;       // R w' about the rolling axis
  double normal_velocity;      // rebound normal speed (e = 1: kNormalSpeed)
  double slipping_fraction;    // contact steps with |F_T| at the Coulomb cap
  long contact_steps;
};

Simulation& setup(Simulation& sim, double stiffness_ratio, double safety) {
  // A physics check, not a threading one (test_threads.cpp shows that thread counts give identical
  // results): serial, so a loaded machine cannot slow it with OpenMP barriers.
  omp_set_num_threads(1);
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e8;
  m.friction = kFriction;
  m.restitution = 1.0;
  m.stiffness_ratio = stiffness_ratio;
  sim.materials().add(m);
  sim.set_contact_law("linear");
  sim.settings().safety = safety;
  return sim;
}

// Sphere moving at (v_t, 0, -v_n) onto the plane z = 0; rolling axis +y.
Rebound sphere_wall(double stiffness_ratio, double safety) {
  Simulation sim;
  setup(sim, stiffness_ratio, safety);
  auto w = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3::UnitZ());
  w->name = "floor";
  sim.add_wall(std::move(w));
  sim.particles().add(Vec3(0, 0, 1.0001 * kRadius), kRadius, 0, sim.materials(), Vec3(kTangentialSpeed, 0, -kNormalSpeed));
  sim.initialize();
  const Wall& wall = *sim.walls()[0];
  Rebound r{};
  bool touched = false;
  long slipping = 0;
  for (long s = 0; s < 100000; ++s) {
    sim.step();
    if (wall.contacts > 0) {
      touched = true;
      ++r.contact_steps;
      const Vec3 f_t = wall.force - wall.force.dot(Vec3::UnitZ()) * Vec3::UnitZ();
      slipping += f_t.norm() >= kFriction * wall.normal_force * (1 - 1e-9);
    } else if (touched) {
      break;
    }
  }
  const auto& P = sim.particles();
  r.tangential_velocity = P.velocity[0].x();
  r.normal_velocity = P.velocity[0].z();
  r.spin_i = r.spin_j = kRadius * P.angular_velocity[0].y();
  r.slipping_fraction = static_cast<double>(slipping) / r.contact_steps;
  return r;
}

// Sphere i at -x moving (v_n/2, v_t/2, 0), sphere j at +x moving (-v_n/2, -v_t/2, 0): the normal
// from j to i is -x, u = v_t along +y, and the rolling axis (n x t) is -z.
Rebound sphere_sphere(double stiffness_ratio, double safety) {
  Simulation sim;
  setup(sim, stiffness_ratio, safety);
  const Vec3 v(0.5 * kNormalSpeed, 0.5 * kTangentialSpeed, 0);
  sim.particles().add(Vec3(-1.0001 * kRadius, 0, 0), kRadius, 0, sim.materials(), v);
  sim.particles().add(Vec3(1.0001 * kRadius, 0, 0), kRadius, 0, sim.materials(), -v);
  sim.initialize();
  Rebound r{};
  bool touched = false;
  long slipping = 0;
  for (long s = 0; s < 100000; ++s) {
    sim.step();
    if (sim.touching_pairs() > 0) {
      touched = true;
      ++r.contact_steps;
      const auto& P = sim.particles();
      const auto& pl = sim.pairs();
      for (size_t k = 0; k < pl.size(); ++k) {
        if (!pl.touching[k]) continue;
        // the only force on particle i is this contact's (no gravity, no walls)
        const Vec3 n = (P.position[pl.i[k]] - P.position[pl.j[k]]).normalized();
        const Vec3& force = P.force[pl.i[k]];
        const double f_n = force.dot(n);
        slipping += (force - f_n * n).norm() >= kFriction * f_n * (1 - 1e-9);
      }
    } else if (touched) {
      break;
    }
  }
  const auto& P = sim.particles();
  const long i = sim.index_of(0), j = sim.index_of(1);
  const Vec3 v_rel = P.velocity[i] - P.velocity[j];
  r.tangential_velocity = v_rel.y();
  r.normal_velocity = -v_rel.x();
  r.spin_i = -kRadius * P.angular_velocity[i].z();
  r.spin_j = -kRadius * P.angular_velocity[j].z();
  r.slipping_fraction = static_cast<double>(slipping) / r.contact_steps;
  return r;
}

// spin_factor: R w' / ((1 + beta) u), 5/7 for the wall and 5/14 for each sphere of a pair.
void check(const std::string& what, bool wall, const Rebound& r, double beta, double spin_factor) {
  const double u = kTangentialSpeed;
  const double v_expected = u - (1 + beta) * 2.0 / 7.0 * u;
  const double spin_expected = (1 + beta) * spin_factor * u;
  // u' = v_t' - R w' (wall), v_rel,t' - R w_i' - R w_j' (pair)
  const double beta_measured = -(r.tangential_velocity - (wall ? r.spin_i : r.spin_i + r.spin_j)) / u;
  std::printf("%s, beta = %g: v_t' = %.6g (theory %.6g, error %.2e), R w' = %.6g, %.6g (theory %.6g, error %.2e), measured beta "
              "%.4f, normal rebound %.6f, %ld contact steps, %.1f%% slipping\n",
              what.c_str(), beta, r.tangential_velocity, v_expected, r.tangential_velocity / v_expected - 1, r.spin_i, r.spin_j,
              spin_expected, r.spin_i / spin_expected - 1, beta_measured, r.normal_velocity / kNormalSpeed, r.contact_steps,
              100 * r.slipping_fraction);
  EXPECT_NEAR(r.tangential_velocity / v_expected, 1.0, 0.02) << what << " beta " << beta;
  EXPECT_NEAR(r.spin_i / spin_expected, 1.0, 0.02) << what << " beta " << beta;
  EXPECT_NEAR(r.spin_j / spin_expected, 1.0, 0.02) << what << " beta " << beta;
  EXPECT_NEAR(beta_measured, beta, 0.02) << what;
  EXPECT_NEAR(r.normal_velocity / kNormalSpeed, 1.0, 0.01) << what << ": undamped normal rebound";
  EXPECT_LT(r.slipping_fraction, 0.02) << what << ": the impact must stay in the sticking regime";
}

constexpr double kSafety = 0.01;  // dt = t_c / 100 (the linear law's time scale is t_c here)

}  // namespace

TEST(ObliqueImpact, SphereWallRollingExit) { check("wall", true, sphere_wall(1.0 / 14.0, kSafety), 0.0, 5.0 / 7.0); }
TEST(ObliqueImpact, SphereWallFullReversal) { check("wall", true, sphere_wall(2.0 / 7.0, kSafety), 1.0, 5.0 / 7.0); }
TEST(ObliqueImpact, SphereSphereRollingExit) { check("pair", false, sphere_sphere(1.0 / 14.0, kSafety), 0.0, 5.0 / 14.0); }
TEST(ObliqueImpact, SphereSphereFullReversal) { check("pair", false, sphere_sphere(2.0 / 7.0, kSafety), 1.0, 5.0 / 14.0); }

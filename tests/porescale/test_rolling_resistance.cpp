// Rolling resistance: the constant torque (contact/rolling_constant_torque.cpp, law
// `hertz_mindlin_rolling`) and the elastic-plastic spring-dashpot EPSD (contact/rolling_epsd.h,
// laws `hertz_mindlin_epsd`, `linear_epsd`), against rigid-body theory: a sphere rolling without
// slip on a plane under gravity, with the resisting
// torque M_r = mu_r R |F_N| (R* = R at a wall), obeys (m R + I / R) dv/dt = -M_r, so
//   a = -M_r / (m R (1 + 2/5)) = -5/7 mu_r g,   R dw/dt = a.
// The velocity and spin are fitted by least squares over 0.01..0.15 s (the sphere stops near
// 0.29 s); tolerance 1%.  Without the coefficient (mu_r = 0) the sphere keeps rolling.  A touching
// pair with rolling torques conserves angular momentum (the torques are equal and opposite, and
// the tangential couples balance: sum of lever arms = distance of the centres) to 1e-12.  The scene
// reader accepts `rolling_friction` only with a law that reads it, within [0, 1].
// The spring-dashpot (EPSD) besides: the sphere then comes to rest (|v|, R|w| < 1e-5 v0 after it
// stops); its spring follows the elastic-perfectly-plastic loop M = -k_r theta up to M_y =
// mu_r R* F_N, k_r = k_T R*^2, unloading at k_r, dissipating 4 M_y (theta_a - M_y/k_r) per cycle
// of amplitude theta_a (to 1e-3), with its stored energy M^2/(2 k_r) such that -dE/dtheta = M
// (1e-6); the dashpot d_T R*^2 acts only below the limit; and the rolling mode does not shorten
// the automatic step.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "contact/rolling_epsd.h"
#include "fit.h"
#include "engine/simulation.h"
#include "scene/scene.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

constexpr double kG = 9.81, kRadius = 1e-3, kSpeed = 0.1;

Material steel(double rolling_friction) {
  Material m;
  m.name = "steel";
  m.density = 7800;
  m.youngs = 1e8;
  m.poisson = 0.3;
  m.friction = 0.5;
  m.restitution = 0.3;
  m.model["rolling_friction"] = rolling_friction;
  return m;
}

struct Rolling {
  double acceleration, spin_rate;  // m/s^2 along x, R dw_y/dt
  double late_speed = 0.0, late_spin = 0.0;  // largest |v| and R |w| over [0.45, 0.5] s (with `late`)
};

Rolling roll(double rolling_friction, const std::string& law = "hertz_mindlin_rolling", bool late = false) {
  omp_set_num_threads(1);
  Simulation sim;
  const int mat = sim.materials().add(steel(rolling_friction));
  sim.set_contact_law(law);
  auto floor = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3::UnitZ());
  floor->material = mat;
  floor->name = "floor";
  sim.add_wall(std::move(floor));
  sim.settings().gravity_on = true;
  sim.settings().gravity = Vec3(0, 0, -kG);
  // rolling along +x without slip: w_y = v / R
  sim.particles().add(Vec3(0, 0, kRadius), kRadius, mat, sim.materials(), Vec3(kSpeed, 0, 0), Vec3(0, kSpeed / kRadius, 0));
  sim.initialize();
  std::vector<double> t, v, w;
  while (sim.time() < 0.15) {
    sim.step();
    if (sim.time() > 0.01 && sim.steps() % 10 == 0) {
      const ParticleStore& P = std::as_const(sim).particles();
      t.push_back(sim.time());
      v.push_back(P.velocity[0].x());
      w.push_back(kRadius * P.angular_velocity[0].y());
    }
  }
  Rolling out{porelab_test::fitted_slope(t, v), porelab_test::fitted_slope(t, w)};
  while (late && sim.time() < 0.5) {
    sim.step();
    if (sim.time() < 0.45) continue;
    const ParticleStore& P = std::as_const(sim).particles();
    out.late_speed = std::max(out.late_speed, P.velocity[0].norm());
    out.late_spin = std::max(out.late_spin, kRadius * P.angular_velocity[0].norm());
  }
  return out;
}

}  // namespace

TEST(RollingResistance, SphereOnAPlaneDeceleratesAtFiveSeventhsMuRG) {
  const double mu_r = 0.05, expected = -5.0 / 7.0 * mu_r * kG;
  const Rolling r = roll(mu_r);
  std::printf("rolling, mu_r = %.3g: a = %.6g m/s^2, R dw/dt = %.6g m/s^2, theory %.6g (errors %.2e, %.2e)\n", mu_r, r.acceleration,
              r.spin_rate, expected, r.acceleration / expected - 1, r.spin_rate / expected - 1);
  EXPECT_NEAR(r.acceleration / expected, 1.0, 0.01);
  EXPECT_NEAR(r.spin_rate / expected, 1.0, 0.01);
  const Rolling free = roll(0.0);
  std::printf("rolling, mu_r = 0: a = %.3g m/s^2\n", free.acceleration);
  EXPECT_LT(std::abs(free.acceleration), 1e-3 * std::abs(expected));
}

static void pair_conserves_angular_momentum(const std::string& law) {
  omp_set_num_threads(1);
  Simulation sim;
  const int mat = sim.materials().add(steel(0.3));
  sim.set_contact_law(law);
  // overlapping slightly along x, one spinning about y and z: rolling, twisting and sliding at once
  sim.particles().add(Vec3(0, 0, 0), kRadius, mat, sim.materials(), Vec3(0, 0, 0), Vec3(0, 300, 200));
  sim.particles().add(Vec3(1.998 * kRadius, 0, 0), 0.9 * kRadius, mat, sim.materials(), Vec3(-0.01, 0.002, 0), Vec3(0, -50, 0));
  sim.initialize();
  const Vec3 l0 = sim.angular_momentum();
  double worst = 0.0;
  for (int s = 0; s < 2000; ++s) {
    sim.step();
    worst = std::max(worst, (sim.angular_momentum() - l0).norm() / l0.norm());
  }
  const ParticleStore& P = std::as_const(sim).particles();
  std::printf("%s pair with rolling torques: |L - L0| / |L0| <= %.2e over 2000 steps; spins %g, %g rad/s\n", law.c_str(), worst, P.angular_velocity[0].norm(),
              P.angular_velocity[1].norm());
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(P.angular_velocity[0].norm(), 360.0) << "the rolling torque and friction slow the spin";
}

TEST(RollingResistance, PairConservesAngularMomentum) {
  for (const char* law : {"hertz_mindlin_rolling", "hertz_mindlin_epsd"}) {
    SCOPED_TRACE(law);
    pair_conserves_angular_momentum(law);
  }
}

TEST(RollingResistance, EpsdSphereDeceleratesAtFiveSeventhsMuRGAndComesToRest) {
  const double mu_r = 0.05, expected = -5.0 / 7.0 * mu_r * kG;
  const Rolling r = roll(mu_r, "hertz_mindlin_epsd", true);
  std::printf("epsd, mu_r = %.3g: a = %.6g m/s^2, R dw/dt = %.6g m/s^2, theory %.6g (errors %.2e, %.2e)\n", mu_r, r.acceleration,
              r.spin_rate, expected, r.acceleration / expected - 1, r.spin_rate / expected - 1);
  EXPECT_NEAR(r.acceleration / expected, 1.0, 0.01);
  EXPECT_NEAR(r.spin_rate / expected, 1.0, 0.01);
  // stopped near 0.29 s; over [0.45, 0.5] s
  const Rolling cdt = roll(mu_r, "hertz_mindlin_rolling", true);
  std::printf("after stopping: epsd |v| <= %.3g m/s, R|w| <= %.3g m/s; constant torque |v| <= %.3g, R|w| <= %.3g (v0 = %g m/s)\n",
              r.late_speed, r.late_spin, cdt.late_speed, cdt.late_spin, kSpeed);
  EXPECT_LT(r.late_speed, 1e-5 * kSpeed);
  EXPECT_LT(r.late_spin, 1e-5 * kSpeed);
}

TEST(RollingResistance, EpsdSpringLoopAndEnergy) {
  using rolling::Epsd;
  const Epsd::Params p{0.2};
  const double k_n = 4e5, k_t = 0.5 * k_n, r_eff = 0.5e-3, fn = 2.0, dt = 1e-6;
  const ContactCoefficients spring{k_n, k_n, 0.0, k_t, 0.0, 0.5, -INFINITY};  // no dashpot
  const double k_r = k_t * r_eff * r_eff, m_y = p.mu_r * r_eff * fn, theta_y = m_y / k_r;
  EXPECT_DOUBLE_EQ(Epsd::rotational_stiffness(p, k_t, r_eff), k_r);
  const double n[3] = {0.0, 0.0, 1.0};
  double hr[3] = {0.0, 0.0, 0.0};
  // rolling about x at a rate that takes 400 steps to yield; amplitude 2.5 theta_y
  const double rate = theta_y / (400 * dt), theta_a = 2.5 * theta_y;
  double theta = 0.0, work = 0.0, worst_elastic = 0.0, worst_energy = 0.0;
  const auto step = [&](double sign) {
    const double w[3] = {sign * rate, 0.0, 0.0};
    double m[3] = {0.0, 0.0, 0.0};
    const double before = hr[0];
    Epsd::torque(p, spring, fn, w, n, r_eff, dt, hr, m);
    EXPECT_EQ(m[0], hr[0]);
    EXPECT_EQ(m[1], 0.0);
    work += -0.5 * (before + hr[0]) * sign * rate * dt;  // dissipated: -integral M dtheta
    theta += sign * rate * dt;
    return std::abs(hr[0]);
  };
  // first loading: elastic M = -k_r theta up to the yield, then |M| = M_y
  while (theta < theta_a - 0.5 * rate * dt) {
    const double mag = step(1.0);
    if (theta < theta_y * (1 - 1e-9)) {
      worst_elastic = std::max(worst_elastic, std::abs(hr[0] / (-k_r * theta) - 1.0));
      // -dE/dtheta = M: the stored energy M(theta)^2 / (2 k_r), differenced
      const double h = 1e-3 * theta;
      const double e_plus[3] = {-k_r * (theta + h), 0, 0}, e_minus[3] = {-k_r * (theta - h), 0, 0};
      const double dE = (Epsd::energy(p, k_t, r_eff, e_plus) - Epsd::energy(p, k_t, r_eff, e_minus)) / (2 * h);
      worst_energy = std::max(worst_energy, std::abs(-dE / hr[0] - 1.0));
    } else if (theta > theta_y * (1 + 1e-9)) {
      EXPECT_NEAR(mag, m_y, 1e-12 * m_y);
    }
  }
  EXPECT_LT(worst_elastic, 1e-9);
  EXPECT_LT(worst_energy, 1e-6);
  // one closed cycle: unload to -theta_a, reload to +theta_a
  work = 0.0;
  const double m_start = hr[0];
  while (theta > -theta_a + 0.5 * rate * dt) step(-1.0);
  EXPECT_NEAR(hr[0], m_y, 1e-12 * m_y) << "reversed to the opposite limit";
  while (theta < theta_a - 0.5 * rate * dt) step(1.0);
  EXPECT_NEAR(hr[0], m_start, 1e-12 * m_y);
  const double expected = 4.0 * m_y * (theta_a - theta_y);
  std::printf("epsd loop: k_r = %.4g N m/rad, M_y = %.4g N m, elastic slope error %.2e, -dE/dtheta error %.2e, cycle work %.6g J (theory %.6g)\n",
              k_r, m_y, worst_elastic, worst_energy, work, expected);
  EXPECT_NEAR(work / expected, 1.0, 1e-3);

  // the dashpot d_T R*^2: below the limit the torque is the spring's minus d_r w_r (the spring
  // itself unchanged by it); at the limit the spring's alone
  const double d_t = 3.0;
  const ContactCoefficients dashpot{k_n, k_n, 0.0, k_t, d_t, 0.5, -INFINITY};
  const double w[3] = {0.0, 10.0, 0.0};
  double free_spring[3] = {0.0, 0.0, 0.0}, damped_spring[3] = {0.0, 0.0, 0.0}, m_free[3] = {0, 0, 0}, m_damped[3] = {0, 0, 0};
  Epsd::torque(p, spring, fn, w, n, r_eff, dt, free_spring, m_free);
  Epsd::torque(p, dashpot, fn, w, n, r_eff, dt, damped_spring, m_damped);
  EXPECT_EQ(damped_spring[1], free_spring[1]);
  EXPECT_NEAR(m_damped[1], m_free[1] - d_t * r_eff * r_eff * w[1], 1e-15);
  double at_limit[3] = {0.0, -m_y, 0.0}, m_limit[3] = {0, 0, 0};
  Epsd::torque(p, dashpot, fn, w, n, r_eff, dt, at_limit, m_limit);
  EXPECT_NEAR(m_limit[1], -m_y, 1e-12 * m_y);
}

TEST(RollingResistance, EpsdRollingModeDoesNotShortenTheStep) {
  // k_r (1/I_i + 1/I_j) = k_T R*^2 (1/I_i + 1/I_j) < k_T (1/m* + R_i^2/I_i + R_j^2/I_j), since R* is
  // below both radii: the same automatic step as without the rolling spring, for a soft and a stiff
  // tangential spring and unequal spheres
  const auto scale = [](const std::string& law, double stiffness_ratio) {
    Simulation sim;
    Material m = steel(1.0);
    m.stiffness_ratio = stiffness_ratio;
    const int mat = sim.materials().add(m);
    sim.set_contact_law(law);
    sim.particles().add(Vec3(0, 0, 0), kRadius, mat, sim.materials());
    sim.particles().add(Vec3(3 * kRadius, 0, 0), 0.2 * kRadius, mat, sim.materials());
    sim.initialize();
    return sim.time_scale().time;
  };
  for (double ratio : {0.1, 1.0}) {
    const double plain = scale("linear", ratio), rolling = scale("linear_epsd", ratio);
    std::printf("time scale, k_T/k_N = %g: linear %.6g s, linear_epsd %.6g s\n", ratio, plain, rolling);
    EXPECT_NEAR(rolling / plain, 1.0, 1e-12);
  }
}

TEST(RollingResistance, SceneKeyOnlyWithALawThatReadsIt) {
  const std::string head = R"([run]
steps = 10
[contact]
law = "LAW"
[[material]]
name = "steel"
density = 7800
youngs = "100 MPa"
rolling_friction = VALUE
[particles]
source = "lattice"
min = [0, 0, 0]
max = ["3 mm", "3 mm", "3 mm"]
radius = "0.5 mm"
)";
  const auto scene = [&](const std::string& law, const std::string& value) {
    std::string s = head;
    s.replace(s.find("LAW"), 3, law);
    s.replace(s.find("VALUE"), 5, value);
    return s;
  };
  {
    Simulation sim;
    load_scene_text(scene("hertz_mindlin_rolling", "0.1"), "rolling.toml", sim);
    EXPECT_EQ(sim.materials()[0].coefficient("rolling_friction"), 0.1);
  }
  for (const char* law : {"linear_epsd", "hertz_mindlin_epsd"}) {
    Simulation sim;
    load_scene_text(scene(law, "0.2"), "rolling.toml", sim);
    EXPECT_EQ(sim.materials()[0].coefficient("rolling_friction"), 0.2) << law;
  }
  const auto message = [&](const std::string& law, const std::string& value) {
    Simulation sim;
    try {
      load_scene_text(scene(law, value), "rolling.toml", sim);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string unknown = message("hertz_mindlin", "0.1");
  EXPECT_NE(unknown.find("unknown key 'rolling_friction'"), std::string::npos) << unknown;
  const std::string range = message("hertz_mindlin_rolling", "1.5");
  EXPECT_NE(range.find("rolling_friction"), std::string::npos) << range;
  EXPECT_NE(range.find("must be in [0, 1]"), std::string::npos) << range;
}

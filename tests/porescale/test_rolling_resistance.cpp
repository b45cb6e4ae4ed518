// Rolling resistance (contact/rolling_constant_torque.cpp, law `hertz_mindlin_rolling`), against
// rigid-body theory: a sphere rolling without slip on a plane under gravity, with the resisting
// torque M_r = mu_r R |F_N| (R* = R at a wall), obeys (m R + I / R) dv/dt = -M_r, so
//   a = -M_r / (m R (1 + 2/5)) = -5/7 mu_r g,   R dw/dt = a.
// The velocity and spin are fitted by least squares over 0.01..0.15 s (the sphere stops near
// 0.29 s); tolerance 1%.  Without the coefficient (mu_r = 0) the sphere keeps rolling.  A touching
// pair with rolling torques conserves angular momentum (the torques are equal and opposite, and
// the tangential couples balance: sum of lever arms = distance of the centres) to 1e-12.  The scene
// reader accepts `rolling_friction` only with a law that reads it, within [0, 1].
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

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
};

Rolling roll(double rolling_friction) {
  omp_set_num_threads(1);
  Simulation sim;
  const int mat = sim.materials().add(steel(rolling_friction));
  sim.set_contact_law("hertz_mindlin_rolling");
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
  return {porelab_test::fitted_slope(t, v), porelab_test::fitted_slope(t, w)};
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

TEST(RollingResistance, PairConservesAngularMomentum) {
  omp_set_num_threads(1);
  Simulation sim;
  const int mat = sim.materials().add(steel(0.3));
  sim.set_contact_law("hertz_mindlin_rolling");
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
  std::printf("pair with rolling torques: |L - L0| / |L0| <= %.2e over 2000 steps; spins %g, %g rad/s\n", worst, P.angular_velocity[0].norm(),
              P.angular_velocity[1].norm());
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(P.angular_velocity[0].norm(), 360.0) << "the rolling torque and friction slow the spin";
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

// A sphere released from rest on an inclined plane wall (slope angle theta, gravity g, Coulomb
// friction mu), rigid-body theory (e.g. Goldstein, Classical Mechanics, or any text on rolling;
// the criterion is from I = 2/5 m R^2):
//   rolling without slip when tan(theta) < 7/2 mu:   a = 5/7 g sin(theta),  R dw/dt = a
//   sliding when tan(theta) > 7/2 mu:                a = g (sin(theta) - mu cos(theta)),
//                                                    dw/dt = 5 mu g cos(theta) / (2 R)
// Both contact laws.  The contact settles first (restitution 0.3 damps the bounce and the
// tangential spring oscillation); the down-slope velocity and the spin are then fitted by least
// squares over a long window.  Tolerance: 1% on the fitted acceleration and spin-up rate.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>

#include "fit.h"
#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

constexpr double kG = 9.81, kRadius = 1e-3;

struct Rates {
  double acceleration, spin_rate;  // m/s^2 down the slope, rad/s^2 about the rolling axis
};

Rates roll_down(const std::string& law, double theta_deg, double friction) {
  const double theta = theta_deg * std::numbers::pi / 180.0;
  // A physics check, not a threading one (test_threads.cpp shows that thread counts give identical
  // results): serial, so a loaded machine cannot slow it with OpenMP barriers.
  omp_set_num_threads(1);
  Simulation sim;
  Material m;
  m.name = "steel";
  m.density = 7800;
  m.youngs = 1e8;
  m.poisson = 0.3;
  m.friction = friction;
  m.restitution = 0.3;
  m.stiffness_ratio = 2.0 / 7.0;
  const int mat = sim.materials().add(m);
  sim.set_contact_law(law);
  // plane z = -x tan(theta) through the origin; down the slope is +s
  const Vec3 normal(std::sin(theta), 0, std::cos(theta)), downhill(std::cos(theta), 0, -std::sin(theta));
  const Vec3 axis = normal.cross(downhill);  // = +y: rolling downhill spins about it
  auto wall = std::make_unique<PlaneWall>(Vec3::Zero(), normal);
  wall->material = mat;
  wall->name = "incline";
  sim.add_wall(std::move(wall));
  sim.settings().gravity_on = true;
  sim.settings().gravity = Vec3(0, 0, -kG);
  sim.particles().add(kRadius * normal, kRadius, mat, sim.materials());  // just touching, at rest
  sim.initialize();

  const double settle = 0.01, window = 0.04;  // s; the contact oscillation decays in < 1 ms
  std::vector<double> t, v, w;
  while (sim.time() < settle + window) {
    sim.step();
    if (sim.time() > settle && sim.steps() % 10 == 0) {
      const auto& P = sim.particles();
      t.push_back(sim.time());
      v.push_back(P.velocity[0].dot(downhill));
      w.push_back(P.angular_velocity[0].dot(axis));
    }
  }
  EXPECT_GT(sim.walls()[0]->contacts, 0) << "sphere left the incline";
  return {porelab_test::fitted_slope(t, v), porelab_test::fitted_slope(t, w)};
}

}  // namespace

TEST(FrictionIncline, RollsWithoutSlip) {
  // tan(20 deg) = 0.36 < 3.5 mu = 1.75
  const double theta = 20.0, mu = 0.5, s = std::sin(theta * std::numbers::pi / 180.0);
  const double a_theory = 5.0 / 7.0 * kG * s;
  for (const std::string law : {"hertz_mindlin", "linear"}) {
    const Rates r = roll_down(law, theta, mu);
    std::printf("%s rolling: a = %.6g m/s^2 (theory %.6g, error %.2e), R dw/dt = %.6g (error %.2e)\n", law.c_str(), r.acceleration,
                a_theory, r.acceleration / a_theory - 1, kRadius * r.spin_rate, kRadius * r.spin_rate / a_theory - 1);
    EXPECT_NEAR(r.acceleration / a_theory, 1.0, 0.01) << law;
    EXPECT_NEAR(kRadius * r.spin_rate / a_theory, 1.0, 0.01) << law;
  }
}

TEST(FrictionIncline, SlidesAndSpinsUp) {
  // tan(35 deg) = 0.70 > 3.5 mu = 0.35
  const double theta = 35.0, mu = 0.1, rad = theta * std::numbers::pi / 180.0;
  const double a_theory = kG * (std::sin(rad) - mu * std::cos(rad));
  const double spin_theory = 5.0 * mu * kG * std::cos(rad) / (2.0 * kRadius);
  for (const std::string law : {"hertz_mindlin", "linear"}) {
    const Rates r = roll_down(law, theta, mu);
    std::printf("%s sliding: a = %.6g m/s^2 (theory %.6g, error %.2e), dw/dt = %.6g rad/s^2 (theory %.6g, error %.2e)\n",
                law.c_str(), r.acceleration, a_theory, r.acceleration / a_theory - 1, r.spin_rate, spin_theory,
                r.spin_rate / spin_theory - 1);
    EXPECT_NEAR(r.acceleration / a_theory, 1.0, 0.01) << law;
    EXPECT_NEAR(r.spin_rate / spin_theory, 1.0, 0.01) << law;
  }
}

// Validation (label `validate`, run by ./porelab validate): the observed order of the engine's
// time-integration errors as the time-step safety factor is halved.
//  - Undamped Hertz gas in a wall box (verify/experiments.h): velocity Verlet's energy error is
//    O(dt^2) (Hairer, Lubich & Wanner 2006, Ch. IX): observed order in [1.6, 2.6] between safety
//    0.2, 0.1 and 0.05 over the same simulated time.
//  - Binary Hertz impact: the contact-duration error against Johnson (1985) falls at least at
//    first order (the separation instant is resolved to one step) and is below 0.5% at 0.02.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_mindlin.h"
#include "verify/experiments.h"

using namespace porescale;

TEST(Convergence, GasEnergyErrorIsSecondOrder) {
  std::vector<double> drift;
  for (double s : {0.2, 0.1, 0.05}) {
    GasSetup g;
    g.safety = s;
    g.steps = static_cast<long>(std::lround(2000.0 * 0.1 / s));  // same simulated time
    drift.push_back(wall_box_gas(g).max_relative_drift);
  }
  for (size_t k = 0; k + 1 < drift.size(); ++k) {
    const double order = std::log2(drift[k] / drift[k + 1]);
    EXPECT_GT(order, 1.6) << "drift " << drift[k] << " -> " << drift[k + 1];
    EXPECT_LT(order, 2.6) << "drift " << drift[k] << " -> " << drift[k + 1];
  }
}

TEST(Convergence, HertzContactDurationConverges) {
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.25;
  m.restitution = 1.0;
  const auto p = HertzMindlin::mix(m, m);
  const double r = 1e-3, mass = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
  const double theory = HertzMindlin::contact_duration(p, 0.5 * r, 0.5 * mass, 0.5);
  std::vector<double> err;
  for (double s : {0.08, 0.04, 0.02}) {
    ImpactSetup is;
    is.material = m;
    is.safety = s;
    err.push_back(std::abs(normal_impact(is).duration / theory - 1));
  }
  EXPECT_LT(err.back(), 0.005);
  EXPECT_LT(err[2], err[0] / 2.0) << err[0] << " " << err[1] << " " << err[2];
}

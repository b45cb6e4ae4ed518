// Normal impact against Hertz theory (Johnson 1985, Contact Mechanics, Sec. 11.4): contact
// duration t_c = 2.9432 delta_max / v and peak overlap delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
// for an undamped collision, both within 1%; and the linear spring-dashpot restitution
// e = exp(-pi zeta / sqrt(1 - zeta^2)) within 1% (seed Eqs. 2.49-2.50).
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_mindlin.h"
#include "verify/experiments.h"

using namespace porescale;

namespace {

Material glass(double restitution) {
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.25;
  m.friction = 0.3;
  m.restitution = restitution;
  m.stiffness_ratio = 2.0 / 7.0;
  return m;
}

void expect_hertz(bool wall) {
  ImpactSetup s;
  s.material = glass(1.0);
  s.wall = wall;
  s.safety = 0.02;  // ~0.8% of the contact duration per step
  const ImpactResult res = normal_impact(s);
  const auto p = HertzMindlin::mix(s.material, s.material);
  const double mass = 2500 * 4.0 / 3.0 * M_PI * std::pow(s.radius, 3);
  const double m_eff = wall ? mass : 0.5 * mass, r_eff = wall ? s.radius : 0.5 * s.radius;
  EXPECT_NEAR(res.peak_overlap / HertzMindlin::peak_overlap(p, r_eff, m_eff, s.speed), 1.0, 0.01);
  EXPECT_NEAR(res.duration / HertzMindlin::contact_duration(p, r_eff, m_eff, s.speed), 1.0, 0.01);
  EXPECT_NEAR(res.rebound_speed / s.speed, 1.0, 0.01);  // elastic: e = 1
}

}  // namespace

TEST(HertzImpact, SphereSphereDurationAndPeakOverlap) { expect_hertz(false); }

TEST(HertzImpact, SphereWallDurationAndPeakOverlap) { expect_hertz(true); }

TEST(LinearImpact, RestitutionMatchesDampingRatio) {
  for (double e : {0.9, 0.5, 0.2}) {
    for (bool wall : {false, true}) {
      ImpactSetup s;
      s.law = "linear";
      s.material = glass(e);
      s.wall = wall;
      // The dashpot force jumps from -d_N v to 0 at separation, an O(zeta omega dt) error in the
      // rebound speed: 1% at e = 0.2 needs ~600 steps per contact (safety 0.005).
      s.safety = 0.005;
      const ImpactResult res = normal_impact(s);
      const double zeta = damping_ratio_from_restitution(e);
      const double expected = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
      EXPECT_NEAR(res.rebound_speed / s.speed, expected, 0.01 * expected) << "e = " << e << (wall ? " wall" : " pair");
    }
  }
}

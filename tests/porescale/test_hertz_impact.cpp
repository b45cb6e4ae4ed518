// Normal impact against Hertz theory (Johnson 1985, Contact Mechanics, Sec. 11.4): contact
// duration t_c = 2.9432 delta_max / v and peak overlap delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
// for an undamped collision, both within 1%; and the linear spring-dashpot restitution
// e = exp(-pi zeta / sqrt(1 - zeta^2)) within 1% (seed Eqs. 2.49-2.50).
#include <gtest/gtest.h>

#include "contact/hertz_mindlin.h"
#include "core/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

struct ImpactResult {
  double duration = 0, peak_overlap = 0, rebound_speed = 0;
};

// Two equal spheres approaching head-on at relative speed v (or one sphere onto a plane wall).
ImpactResult collide(const std::string& law, double restitution, double v, bool wall, double safety) {
  Simulation sim;
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.25;
  m.friction = 0.3;
  m.restitution = restitution;
  m.stiffness_ratio = 2.0 / 7.0;
  const int mat = sim.materials().add(m);
  sim.set_contact_law(law);
  const double r = 1e-3;
  sim.settings().safety = safety;
  if (wall) {
    sim.particles().add(Vec3(0, 0, r * 1.001), r, mat, sim.materials(), Vec3(0, 0, -v));
    auto w = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3(0, 0, 1));
    w->material = mat;
    w->name = "floor";
    sim.add_wall(std::move(w));
  } else {
    sim.particles().add(Vec3(-r * 1.001, 0, 0), r, mat, sim.materials(), Vec3(0.5 * v, 0, 0));
    sim.particles().add(Vec3(r * 1.001, 0, 0), r, mat, sim.materials(), Vec3(-0.5 * v, 0, 0));
  }
  sim.initialize();
  ImpactResult res;
  double t_start = -1, t_end = -1;
  for (long s = 0; s < 2000000 && t_end < 0; ++s) {
    sim.step();
    const auto& P = sim.particles();
    double overlap = wall ? P.radius[0] - P.position[0].z() : 2 * r - (P.position[1] - P.position[0]).norm();
    if (overlap > 0 && t_start < 0) t_start = sim.time() - overlap / v;  // interpolate the first touch
    if (overlap > res.peak_overlap) res.peak_overlap = overlap;
    if (t_start >= 0 && overlap <= 0) {
      // last step crossed the separation: interpolate with the current separation speed
      const double vs = wall ? P.velocity[0].z() : (P.velocity[1] - P.velocity[0]).x();
      t_end = sim.time() + overlap / vs;
      res.rebound_speed = vs;
    }
  }
  res.duration = t_end - t_start;
  return res;
}

}  // namespace

TEST(HertzImpact, SphereSphereDurationAndPeakOverlap) {
  const double v = 0.5, r = 1e-3;
  const ImpactResult res = collide("hertz_mindlin", 1.0, v, false, 0.02);
  Material m;
  m.youngs = 1e9;
  m.poisson = 0.25;
  const auto p = HertzMindlin::mix(m, m);
  const double mass = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_eff = 0.5 * mass, r_eff = 0.5 * r;
  EXPECT_NEAR(res.peak_overlap / HertzMindlin::peak_overlap(p, r_eff, m_eff, v), 1.0, 0.01);
  EXPECT_NEAR(res.duration / HertzMindlin::contact_duration(p, r_eff, m_eff, v), 1.0, 0.01);
  EXPECT_NEAR(res.rebound_speed / v, 1.0, 0.01);
}

TEST(HertzImpact, SphereWallDurationAndPeakOverlap) {
  const double v = 0.5, r = 1e-3;
  const ImpactResult res = collide("hertz_mindlin", 1.0, v, true, 0.02);
  Material m;
  m.youngs = 1e9;
  m.poisson = 0.25;
  const auto p = HertzMindlin::mix(m, m);
  const double mass = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(res.peak_overlap / HertzMindlin::peak_overlap(p, r, mass, v), 1.0, 0.01);
  EXPECT_NEAR(res.duration / HertzMindlin::contact_duration(p, r, mass, v), 1.0, 0.01);
}

TEST(LinearImpact, RestitutionMatchesDampingRatio) {
  for (double e : {0.9, 0.5, 0.2}) {
    for (bool wall : {false, true}) {
      // The dashpot force jumps from -d_N v to 0 at separation, an O(zeta omega dt) error in the
      // rebound speed: 1% at e = 0.2 needs ~600 steps per contact (safety 0.005).
      const ImpactResult res = collide("linear", e, 0.5, wall, 0.005);
      const double zeta = damping_ratio_from_restitution(e);
      const double expected = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
      EXPECT_NEAR(res.rebound_speed / 0.5, expected, 0.01 * expected) << "e = " << e << (wall ? " wall" : " pair");
    }
  }
}

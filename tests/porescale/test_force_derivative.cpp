// Contact forces against their potentials by central finite differences (Ceres loss_function_test
// style).  For every registered contact law, with the dashpots off (restitution 1):
//   normal:      F_N = dE/d(delta) = -dE/dr  (r = centre distance; E from ContactLaw::energy, xi = 0)
//   stiffness:   normal_stiffness = dF_N/d(delta)  (feeds the servo gain and the time step)
//   tangential:  F_T = -dE/d(xi)  at fixed overlap, for xi in the tangent plane (seed Eq. 2.51)
// Central differences with step h = 1e-4 x (the quantity) have truncation error ~(h/x)^2 = 1e-8
// and rounding error ~1e-16 x/h = 1e-12, so the tolerance is a relative error < 1e-6.
// The kernels (HertzMindlin, LinearSpringDashpot) are also checked directly, without the registry.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "contact/contact_law.h"
#include "contact/hertz_mindlin.h"
#include "contact/linear.h"

using namespace porescale;

namespace {

constexpr double kTolerance = 1e-6;
constexpr double kStep = 1e-4;  // relative finite-difference step

MaterialTable two_materials() {
  MaterialTable t;
  Material a;
  a.name = "glass";
  a.density = 2500;
  a.youngs = 7e10;
  a.poisson = 0.22;
  a.friction = 0.5;
  a.restitution = 1.0;  // no dashpot: the force is purely elastic
  a.stiffness_ratio = 2.0 / 7.0;
  Material b = a;
  b.name = "quartz";
  b.density = 2650;
  b.youngs = 9e10;
  b.poisson = 0.17;
  b.stiffness_ratio = 0.4;
  t.add(a);
  t.add(b);
  return t;
}

// Geometry of one particle-particle contact: R_i = 1 mm, R_j = 0.6 mm, or a wall (R_j -> infinity).
struct Geometry {
  double r_eff, r_sum, m_eff, r_min;
};
const Geometry kPair{1e-3 * 0.6e-3 / 1.6e-3, 1.6e-3, 5e-6, 0.6e-3};
const Geometry kWall{1e-3, 2e-3, 1e-5, 1e-3};

ContactInput input(const Geometry& g, double overlap) {
  ContactInput c;
  c.overlap = overlap;
  c.r_eff = g.r_eff;
  c.r_sum = g.r_sum;
  c.m_eff = g.m_eff;
  c.normal = Vec3(1, 2, -2).normalized();
  c.v_rel = Vec3::Zero();
  return c;
}

using ForceFn = std::function<void(const ContactInput&, Vec3& history, ContactOutput&)>;
using EnergyFn = std::function<double(double overlap, double r_eff, double r_sum, const Vec3& history)>;

// Central difference of f at x with step h.
double derivative(const std::function<double(double)>& f, double x, double h) { return (f(x + h) - f(x - h)) / (2 * h); }

void check_normal(const ForceFn& force, const EnergyFn& energy, const Geometry& g, const std::string& what) {
  for (double fraction : {1e-5, 1e-4, 1e-3, 1e-2, 5e-2}) {
    const double overlap = fraction * g.r_min;
    ContactOutput out;
    Vec3 history = Vec3::Zero();
    force(input(g, overlap), history, out);
    const double dE = derivative([&](double d) { return energy(d, g.r_eff, g.r_sum, Vec3::Zero()); }, overlap, kStep * overlap);
    EXPECT_GT(out.normal_force, 0.0) << what;
    EXPECT_NEAR(out.normal_force / dE, 1.0, kTolerance) << what << ": F_N vs dE/d(delta) at delta/R = " << fraction;
    // the force is along +normal (repulsive) and has no tangential part without history
    EXPECT_NEAR((out.force - out.normal_force * input(g, overlap).normal).norm() / out.normal_force, 0.0, 1e-14) << what;

    const double dF = derivative(
        [&](double d) {
          ContactOutput o;
          Vec3 h = Vec3::Zero();
          force(input(g, d), h, o);
          return o.normal_force;
        },
        overlap, kStep * overlap);
    EXPECT_NEAR(out.normal_stiffness / dF, 1.0, kTolerance) << what << ": normal_stiffness vs dF_N/d(delta) at delta/R = " << fraction;
  }
}

void check_tangential(const ForceFn& force, const EnergyFn& energy, const Geometry& g, const std::string& what) {
  for (double fraction : {1e-4, 1e-3, 1e-2}) {
    const double overlap = fraction * g.r_min;
    const ContactInput c = input(g, overlap);
    const Vec3 t1 = c.normal.unitOrthogonal(), t2 = c.normal.cross(t1);
    // A spring well below the Coulomb cap (|xi| = delta/100); asserted below.
    const double xi_scale = 0.01 * overlap;
    const Vec3 xi0 = xi_scale * (0.8 * t1 - 0.6 * t2);
    ContactOutput out;
    Vec3 history = xi0;
    force(c, history, out);  // v_rel = 0, dt = 0: the spring neither loads nor relaxes
    ASSERT_FALSE(out.sliding) << what << ": test spring must stay below the Coulomb cap";
    EXPECT_LT((history - xi0).norm(), 1e-12 * xi_scale) << what << ": history changed without motion";
    for (const Vec3& t : {t1, t2}) {
      const double dE = derivative([&](double s) { return energy(overlap, g.r_eff, g.r_sum, xi0 + s * t); }, 0.0, kStep * xi_scale);
      const double f_t = out.tangential.dot(t);
      EXPECT_NEAR(f_t / -dE, 1.0, kTolerance) << what << ": F_T vs -dE/d(xi) at delta/R = " << fraction;
    }
    EXPECT_NEAR(out.tangential.dot(c.normal), 0.0, 1e-12 * out.tangential.norm()) << what;
  }
}

}  // namespace

TEST(ForceDerivative, EveryRegisteredLaw) {
  const MaterialTable mats = two_materials();
  const auto names = ContactLawRegistry::instance().names();
  ASSERT_GE(names.size(), 2u);
  for (const std::string& name : names) {
    auto law = ContactLawRegistry::instance().create(name);
    law->set_materials(mats);
    for (auto [a, b] : {std::pair{0, 0}, std::pair{0, 1}, std::pair{1, 1}}) {
      ForceFn force = [&, a = a, b = b](const ContactInput& c, Vec3& h, ContactOutput& o) { law->contact(a, b, c, h, 0.0, o); };
      EnergyFn energy = [&, a = a, b = b](double d, double re, double rs, const Vec3& h) { return law->energy(a, b, d, re, rs, h, Vec3::Zero()); };
      const std::string what = name + " materials " + std::to_string(a) + "-" + std::to_string(b);
      check_normal(force, energy, kPair, what + " pair");
      check_normal(force, energy, kWall, what + " wall");
      check_tangential(force, energy, kPair, what + " pair");
      check_tangential(force, energy, kWall, what + " wall");
    }
  }
}

TEST(ForceDerivative, Kernels) {
  const MaterialTable mats = two_materials();
  {
    const auto p = HertzMindlin::mix(mats[0], mats[1]);
    ForceFn force = [&](const ContactInput& c, Vec3& h, ContactOutput& o) { HertzMindlin::force(p, c, h, 0.0, o); };
    EnergyFn energy = [&](double d, double re, double rs, const Vec3& h) { return HertzMindlin::energy(p, d, re, rs, h, Vec3::Zero()); };
    check_normal(force, energy, kPair, "HertzMindlin kernel");
    check_tangential(force, energy, kPair, "HertzMindlin kernel");
    // and the elastic force is Hertz's 4/3 E* sqrt(R*) delta^1.5 (Johnson 1985, Eq. 4.23)
    const double overlap = 1e-6;
    ContactOutput out;
    Vec3 h = Vec3::Zero();
    force(input(kPair, overlap), h, out);
    EXPECT_NEAR(out.normal_force / HertzMindlin::elastic_normal_force(p, overlap, kPair.r_eff), 1.0, 1e-14);
  }
  {
    const auto p = LinearSpringDashpot::mix(mats[0], mats[1]);
    ForceFn force = [&](const ContactInput& c, Vec3& h, ContactOutput& o) { LinearSpringDashpot::force(p, c, h, 0.0, o); };
    EnergyFn energy = [&](double d, double re, double rs, const Vec3& h) { return LinearSpringDashpot::energy(p, d, re, rs, h, Vec3::Zero()); };
    check_normal(force, energy, kPair, "LinearSpringDashpot kernel");
    check_tangential(force, energy, kPair, "LinearSpringDashpot kernel");
  }
}

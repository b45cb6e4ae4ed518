// Servo-controlled walls (wall/wall.h gain law): a stress-controlled lid on a confined pack and a
// stress-controlled cylinder (radial servo, as a triaxial membrane) hold their target within 1%
// once settled, measured as the mean over the last 2,000 steps; force control holds the lid's
// total normal force within 1%.  No gravity, local damping 0.3, Hertz-Mindlin, mu = 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

int add_material(Simulation& sim) {
  Material m;
  m.name = "sand";
  m.density = 2650;
  m.youngs = 1e8;
  m.poisson = 0.3;
  m.friction = 0.3;
  m.restitution = 0.5;
  sim.set_contact_law("hertz_mindlin");
  sim.settings().local_damping = 0.3;
  return sim.materials().add(m);
}

// Spheres of radius 0.45-0.5 mm on a jittered cubic grid (spacing 1.1 mm) filling [0, L]^2 x [0, H].
void add_grid(Simulation& sim, int mat, int nx, int nz, bool disk, double disk_radius) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double s = 1.1e-3;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 x((i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s);
        if (disk && std::hypot(x.x() - 0.5 * nx * s, x.y() - 0.5 * nx * s) > disk_radius - 0.6e-3) continue;
        sim.particles().add(x + 0.02e-3 * Vec3(u(rng), u(rng), u(rng)), 0.45e-3 + 0.05e-3 * u(rng), mat, sim.materials());
      }
}

std::unique_ptr<PlaneWall> plane(const char* name, const Vec3& p, const Vec3& n, int mat) {
  auto w = std::make_unique<PlaneWall>(p, n);
  w->name = name;
  w->material = mat;
  return w;
}

// Mean of `value` over the last `window` of `steps` steps.
template <class F>
double settled_mean(Simulation& sim, long steps, long window, F value) {
  double sum = 0.0;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    if (s >= steps - window) sum += value();
  }
  return sum / static_cast<double>(window);
}

}  // namespace

TEST(Servo, PlaneLidHoldsStressAndForce) {
  for (bool by_force : {false, true}) {
    Simulation sim;
    const int mat = add_material(sim);
    const int n = 8;
    const double L = n * 1.1e-3;
    add_grid(sim, mat, n, 8, false, 0);
    sim.add_wall(plane("floor", Vec3::Zero(), Vec3(0, 0, 1), mat));
    sim.add_wall(plane("x0", Vec3::Zero(), Vec3(1, 0, 0), mat));
    sim.add_wall(plane("x1", Vec3(L, 0, 0), Vec3(-1, 0, 0), mat));
    sim.add_wall(plane("y0", Vec3::Zero(), Vec3(0, 1, 0), mat));
    sim.add_wall(plane("y1", Vec3(0, L, 0), Vec3(0, -1, 0), mat));
    auto lid = plane("lid", Vec3(0.5 * L, 0.5 * L, 8 * 1.1e-3 + 0.1e-3), Vec3(0, 0, -1), mat);
    lid->set_rectangle(Vec3(1, 0, 0), 0.5 * L, 0.5 * L);
    lid->control = WallControl::servo;
    const double target = 20e3, area = L * L;
    if (by_force) lid->servo.target_force = target * area;
    else lid->servo.target_stress = target;
    lid->servo.max_velocity = 0.2;
    Wall& w = sim.add_wall(std::move(lid));
    sim.initialize();
    const double mean = settled_mean(sim, 25000, 2000, [&] { return by_force ? w.normal_force / area : w.stress; });
    EXPECT_NEAR(mean / target, 1.0, 0.01) << (by_force ? "force" : "stress") << " control: mean " << mean << " Pa";
    EXPECT_GT(w.contacts, 10);
  }
}

TEST(Servo, CylinderMembraneHoldsRadialStress) {
  Simulation sim;
  const int mat = add_material(sim);
  const int n = 10;
  const double L = n * 1.1e-3, R = 0.5 * L, H = 8 * 1.1e-3;
  add_grid(sim, mat, n, 8, true, R);
  const Vec3 axis_point(0.5 * L, 0.5 * L, 0.5 * H);
  sim.add_wall(plane("floor", Vec3::Zero(), Vec3(0, 0, 1), mat));
  sim.add_wall(plane("top", Vec3(0, 0, H), Vec3(0, 0, -1), mat));
  auto cyl = std::make_unique<CylinderWall>(axis_point, Vec3(0, 0, 1), R, true, 0.5 * H);
  cyl->name = "membrane";
  cyl->material = mat;
  cyl->control = WallControl::servo;
  cyl->servo.target_stress = 20e3;
  cyl->servo.max_velocity = 0.05;
  Wall& w = sim.add_wall(std::move(cyl));
  sim.initialize();
  const double mean = settled_mean(sim, 30000, 2000, [&] { return w.stress; });
  EXPECT_NEAR(mean / 20e3, 1.0, 0.01) << "mean radial stress " << mean << " Pa";
  EXPECT_GT(w.contacts, 10);
  EXPECT_GT(w.displacement, 0.0);  // the membrane moved in to load the sample
}

// Two opposite servos (floor and lid) at the same target, with a body force on the sample (gravity
// x 10 here; in a triaxial cell, a membrane's net axial push): as independent servos they cannot
// both hold the target, so sample and walls fall together at a steady speed; as a paired servo
// (ServoSettings::partner) they move at the same speed towards the sample, the pair's midpoint
// stays put exactly, the mean stress holds the target within 1% and the two stresses differ by the
// weight over the area (within 5%).
TEST(Servo, PairedPlatensDoNotDrift) {
  struct Outcome {
    double drift, mean_stress, difference, weight_stress;
  };
  const auto run = [](bool paired) {
    Simulation sim;
    const int mat = add_material(sim);
    const int n = 6;
    const double L = n * 1.1e-3, H = 6 * 1.1e-3;
    add_grid(sim, mat, n, 6, false, 0);
    Material smooth = sim.materials()[mat];  // frictionless side walls: nothing else carries the weight
    smooth.name = "smooth";
    smooth.friction = 0.0;
    const int side = sim.materials().add(smooth);
    sim.settings().gravity = Vec3(0, 0, -98.1);
    sim.settings().gravity_on = true;
    sim.add_wall(plane("x0", Vec3::Zero(), Vec3(1, 0, 0), side));
    sim.add_wall(plane("x1", Vec3(L, 0, 0), Vec3(-1, 0, 0), side));
    sim.add_wall(plane("y0", Vec3::Zero(), Vec3(0, 1, 0), side));
    sim.add_wall(plane("y1", Vec3(0, L, 0), Vec3(0, -1, 0), side));
    const double target = 20e3, area = L * L;
    Wall* walls[2];
    int index = 4;
    for (int k = 0; k < 2; ++k) {
      auto w = plane(k == 0 ? "floor" : "lid", Vec3(0.5 * L, 0.5 * L, k == 0 ? -0.05e-3 : H + 0.05e-3), Vec3(0, 0, k == 0 ? 1 : -1), mat);
      w->set_rectangle(Vec3(1, 0, 0), 0.5 * L, 0.5 * L);
      w->control = WallControl::servo;
      w->servo.target_stress = target;
      w->servo.max_velocity = 0.2;
      w->servo.integral_factor = 0.02;
      if (paired) w->servo.partner = k == 0 ? index + 1 : index;
      walls[k] = &sim.add_wall(std::move(w));
    }
    sim.initialize();
    double mass = 0.0;
    for (double m : sim.particles().mass) mass += m;
    for (int s = 0; s < 10000; ++s) sim.step();
    const double mid0 = 0.5 * (walls[0]->displacement - walls[1]->displacement);
    double sum = 0.0, diff = 0.0;
    const int window = 3000;
    for (int s = 0; s < window; ++s) {
      sim.step();
      sum += 0.5 * (walls[0]->normal_force + walls[1]->normal_force) / area;
      diff += (walls[0]->normal_force - walls[1]->normal_force) / area;
    }
    const double mid1 = 0.5 * (walls[0]->displacement - walls[1]->displacement);
    return Outcome{mid1 - mid0, sum / window, diff / window, mass * 98.1 / area};
  };
  const Outcome independent = run(false), paired = run(true);
  std::printf("independent: drift %.3e m, mean %.1f Pa; paired: drift %.3e m, mean %.1f Pa, difference %.1f Pa (weight %.1f Pa)\n",
              independent.drift, independent.mean_stress, paired.drift, paired.mean_stress, paired.difference, paired.weight_stress);
  EXPECT_LT(independent.drift, -1e-5) << "independent servos: the sample should fall (midpoint moved " << independent.drift << " m)";
  EXPECT_EQ(paired.drift, 0.0);
  EXPECT_NEAR(paired.mean_stress / 20e3, 1.0, 0.01);
  EXPECT_NEAR(paired.difference / paired.weight_stress, 1.0, 0.05) << paired.difference << " vs " << paired.weight_stress;
}

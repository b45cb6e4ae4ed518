// Virtual lab, "servo control": a bonded block under a stress target reaches it within 1% and holds it
// while the sample deforms.  The block: 5 x 5 x 8 spheres of R = 0.5 mm on a simple-cubic lattice
// (touching; grains E = 4 GPa), every touching pair bonded (E_b = 1 GPa, k_T/k_N = 1, lambda = 0.8), on a fixed floor
// and unconfined at the sides; a servo lid (wall/wall.h gain law) holds sigma = 1 MPa on it.  After
// it has reached the target, the bonds dissolve: lambda falls linearly from 0.8 to 0.4, so the bond
// cross-section, and the block's stiffness, fall by about 4x and the block shortens under the
// constant load.  Checked: the lid stress averaged over each 2,000-step window, while reaching and
// while the block deforms, within 1% of the target; the block shortens by at least 80% of what the
// bonds' axial compliance adds from lambda 0.8 to 0.4 (41.8 um), so the sample
// really deforms under the held stress; no bond breaks.
#include <gtest/gtest.h>

#include <cmath>

#include "bond/bond_model.h"
#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

TEST(LabServo, BondedBlockHoldsStressWhileDissolving) {
  Simulation sim;
  Material m;
  m.name = "grain";
  m.density = 2650;
  m.youngs = 4e9;  // grains as in seed Table 5.1: 1 MPa compresses a lid contact by about 1% of R
  m.poisson = 0.25;
  m.friction = 0.5;
  m.restitution = 0.5;
  const int mat = sim.materials().add(m);
  sim.set_contact_law("hertz_mindlin");
  sim.settings().local_damping = 0.5;  // quasi-static
  const double R = 0.5e-3, s = 2.0 * R;
  const int nx = 5, nz = 8;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) sim.particles().add(Vec3((i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s), R, mat, sim.materials());
  BondValues v;
  v.youngs = 1e9;
  v.shear_modulus = 1e9;
  v.lambda = 0.8;
  v.tensile_strength = 1e12;  // unbreakable: this test is about the servo
  v.shear_strength = 1e12;
  const size_t made = sim.bonds().cement(sim.particles(), 1e-7, [&](uint32_t, uint32_t) { return v; });
  ASSERT_EQ(made, 2u * (nx - 1) * nx * nz + static_cast<size_t>(nx) * nx * (nz - 1));

  auto floor = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3(0, 0, 1));
  floor->name = "floor";
  floor->material = mat;
  sim.add_wall(std::move(floor));
  const double L = nx * s, H = nz * s;
  auto lid = std::make_unique<PlaneWall>(Vec3(0.5 * L, 0.5 * L, H + 1e-7), Vec3(0, 0, -1));
  lid->name = "lid";
  lid->material = mat;
  lid->set_rectangle(Vec3(1, 0, 0), L, L);
  lid->control = WallControl::servo;
  const double target = 1e6;
  lid->servo.target_stress = target;
  lid->servo.max_velocity = 1.0;  // m/s: at dt ~ 3e-8 s, 0.03 um per step
  Wall& w = sim.add_wall(std::move(lid));
  sim.initialize();

  const long window = 2000;
  auto window_mean = [&](long steps, auto&& each_step) {
    double sum = 0.0;
    for (long q = 0; q < steps; ++q) {
      each_step(q);
      sim.step();
      if (q >= steps - window) sum += w.stress;
    }
    return sum / static_cast<double>(window);
  };
  // reach the target
  const double reached = window_mean(8000, [](long) {});
  EXPECT_NEAR(reached / target, 1.0, 0.01) << "mean lid stress " << reached << " Pa after 8000 steps";
  const double shortening0 = w.displacement;  // the lid's travel towards the particles
  ASSERT_GT(shortening0, 0.0);

  // dissolve: lambda 0.8 -> 0.4 over `stage` steps, holding the stress
  BondModel& bonds = sim.bonds();
  const long stage = 20000;
  double worst = 0.0;
  for (long part = 0; part < stage / window; ++part) {
    const double mean = window_mean(window, [&](long q) {
      if (q % 50 != 0) return;
      const double lambda = 0.8 - 0.4 * static_cast<double>(part * window + q) / static_cast<double>(stage);
      for (size_t b = 0; b < bonds.size(); ++b) bonds.set_lambda(sim.particles(), b, lambda);
    });
    worst = std::max(worst, std::abs(mean / target - 1.0));
  }
  // then let it settle at lambda = 0.4
  const double final_mean = window_mean(6000, [](long) {});
  worst = std::max(worst, std::abs(final_mean / target - 1.0));
  const double shortening1 = w.displacement;
  std::printf("lid stress: reached %.5g Pa, worst 2000-step window while dissolving %.3g%%, final %.5g Pa; "
              "shortening %.3g um at lambda 0.8, %.3g um at 0.4\n",
              reached, 100.0 * worst, final_mean, 1e6 * shortening0, 1e6 * shortening1);
  EXPECT_LT(worst, 0.01);
  // the deformation dissolution adds: 7 bonds in series per column, each carrying 1 N, lose
  // stiffness k_n = E_b pi (lambda R)^2 / L0 from lambda 0.8 to 0.4 (contacts in parallel only stiffen)
  const double column_force = target * s * s;
  const auto k_n = [&](double lambda) { return v.youngs * M_PI * std::pow(lambda * R, 2) / s; };
  const double predicted = (nz - 1) * column_force * (1.0 / k_n(0.4) - 1.0 / k_n(0.8));
  std::printf("added shortening %.3g um, bond-axial estimate %.3g um\n", 1e6 * (shortening1 - shortening0), 1e6 * predicted);
  EXPECT_GT(shortening1 - shortening0, 0.8 * predicted) << "the block must deform under the held stress";
  EXPECT_EQ(bonds.breaks().size(), 0u);
}

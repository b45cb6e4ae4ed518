// Conservation laws of the Newton-Euler equations (seed Eq. 2.47) under velocity Verlet.
//
// 1. Energy.  A frictionless, undamped (mu = 0, e = 1) Hertz contact is conservative with
//    potential 8/15 E* sqrt(R*) delta^(5/2) (Johnson 1985, Sec. 4.2; HertzMindlin::energy), and
//    plane walls are static, so the total energy  sum 1/2 m v^2 + 1/2 I w^2 + elastic  is
//    constant.  Velocity Verlet is symplectic: its energy error stays bounded (O(dt^2) within each
//    contact, no secular drift; Hairer, Lubich & Wanner 2006, Geometric Numerical Integration,
//    Ch. IX).  Tolerance: |E(t) - E(0)| / E(0) < 1e-4 at every 10th step over 10^4 steps of a
//    dense gas of 1,000 spheres in a box of six plane walls.  The error scales as dt^2 (measured
//    max 2.2e-4 at safety 0.2, 4.5e-5 at 0.1 over the same 0.015 s), so the scene halves the
//    automatic step (safety 0.1, ~30 steps per collision) for a margin below 1e-4.
// 2. Momentum.  Without walls every contact force acts on i and j as +F and -F and the contact
//    torques balance the moment of the tangential force about the centres
//    (x_i - x_j) x F - (a_i + a_j) n x F_T = 0, since a_i + a_j = |x_i - x_j|; velocity Verlet then
//    conserves linear and angular momentum exactly (Hairer et al., Ch. IV), so only rounding
//    is left.  Tolerance: 1e-12 relative to the momentum scale sum m |v| (linear) and
//    sum (m |x| |v| + I |w|) (angular, about the origin), with friction mu = 0.5 and damping on.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

Material grain(double friction, double restitution) {
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.25;
  m.friction = friction;
  m.restitution = restitution;
  return m;
}

// Spheres of radius 0.9-1.1 mm on a jittered cubic lattice of spacing `spacing` (n per side),
// centred on the origin, with random velocities of rms `speed` per component and random spins.
void add_cloud(Simulation& sim, int mat, int n, double spacing, const Vec3& centre, const Vec3& drift, double speed,
               std::mt19937_64& rng) {
  std::uniform_real_distribution<double> radius(0.9e-3, 1.1e-3), jitter(-0.04, 0.04);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double half = 0.5 * (n - 1) * spacing;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x = centre + Vec3(i * spacing - half, j * spacing - half, k * spacing - half) +
                       spacing * Vec3(jitter(rng), jitter(rng), jitter(rng));
        const Vec3 v = drift + speed * Vec3(gauss(rng), gauss(rng), gauss(rng));
        const Vec3 w = (speed / 1e-3) * Vec3(gauss(rng), gauss(rng), gauss(rng));
        sim.particles().add(x, radius(rng), mat, sim.materials(), v, w);
      }
}

double total_energy(const Simulation& sim) {
  return sim.translational_energy() + sim.rotational_energy() + sim.elastic_energy();
}

}  // namespace

TEST(EnergyConservation, HertzGasInWallBox) {
  // A physics check, not a threading one (test_threads.cpp shows that thread counts give identical
  // results): serial, so a loaded machine cannot slow it with OpenMP barriers.
  omp_set_num_threads(1);
  Simulation sim;
  const int mat = sim.materials().add(grain(0.0, 1.0));
  sim.set_contact_law("hertz_mindlin");
  sim.settings().safety = 0.1;
  std::mt19937_64 rng(12345);
  // 10^3 spheres, spacing 2.4 mm: solid fraction ~0.3.
  const int n = 10;
  const double spacing = 2.4e-3;
  add_cloud(sim, mat, n, spacing, Vec3::Zero(), Vec3::Zero(), 1.0, rng);
  const double half = 0.5 * n * spacing;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      Vec3 normal = Vec3::Zero();
      normal[axis] = -side;  // pointing into the box
      auto w = std::make_unique<PlaneWall>(side * half * Vec3::Unit(axis), normal);
      w->material = mat;
      w->name = "wall";
      sim.add_wall(std::move(w));
    }
  sim.initialize();
  const double e0 = total_energy(sim);
  double worst = 0.0;
  long contacts = 0, wall_contacts = 0;
  const long steps = 10000;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    if (s % 10 == 0) {
      worst = std::max(worst, std::abs(total_energy(sim) - e0) / e0);
      contacts += sim.touching_pairs();
      for (const auto& w : sim.walls()) wall_contacts += w->contacts;
    }
  }
  const double elastic_share = sim.elastic_energy() / e0;
  RecordProperty("max_relative_energy_error", std::to_string(worst));
  std::printf("energy: max |dE|/E0 = %.3e over %ld steps (dt = %.3g s, t = %.3g s), mean touching pairs %.1f, "
              "mean wall contacts %.1f, neighbour builds %ld, final elastic share %.2e\n",
              worst, steps, sim.dt(), sim.time(), contacts / (steps / 10.0), wall_contacts / (steps / 10.0),
              sim.neighbor_builds(), elastic_share);
  EXPECT_LT(worst, 1e-4);
  // the scene must really collide: particle-particle and wall contacts at any time
  EXPECT_GT(contacts / (steps / 10.0), 20.0);
  EXPECT_GT(wall_contacts, 0);
}

namespace {

// Two clouds thrown at each other off-centre (nonzero orbital angular momentum), random spins.
struct MomentumRun {
  double linear_error, angular_error, spin_exchange;
  long touching, deflected;  // peak touching pairs; particles whose velocity changed by > 0.5 m/s
};

MomentumRun throw_clumps(const std::string& law) {
  // A physics check, not a threading one (test_threads.cpp shows that thread counts give identical
  // results): serial, so a loaded machine cannot slow it with OpenMP barriers.
  omp_set_num_threads(1);
  Simulation sim;
  Material m = grain(0.5, 0.5);
  m.stiffness_ratio = 2.0 / 7.0;
  const int mat = sim.materials().add(m);
  sim.set_contact_law(law);
  std::mt19937_64 rng(777);
  const double spacing = 2.5e-3, offset = 9.5e-3;
  add_cloud(sim, mat, 7, spacing, Vec3(-offset, -3e-3, 0), Vec3(2.0, 0, 0), 0.3, rng);
  add_cloud(sim, mat, 7, spacing, Vec3(offset, 3e-3, 1e-3), Vec3(-1.5, 0.2, 0), 0.3, rng);
  sim.settings().sort_interval = 3;
  sim.initialize();
  const Vec3 p0 = sim.linear_momentum(), l0 = sim.angular_momentum();
  const auto& P = sim.particles();
  auto spin_momentum = [&] {
    Vec3 s = Vec3::Zero();
    for (size_t k = 0; k < P.size(); ++k) s += P.angular_velocity[k] / P.inv_inertia[k];
    return s;
  };
  const Vec3 spin0 = spin_momentum();
  const std::vector<Vec3> v0 = P.velocity;  // indexed by id: the particles were added in id order
  double p_scale = 0.0, l_scale = 0.0;
  for (size_t k = 0; k < P.size(); ++k) {
    p_scale += P.mass[k] * P.velocity[k].norm();
    l_scale += P.mass[k] * P.position[k].norm() * P.velocity[k].norm() + P.angular_velocity[k].norm() / P.inv_inertia[k];
  }
  MomentumRun r{0, 0, 0, 0, 0};
  // 6 ms: the clumps (2 mm apart, closing at 3.5 m/s) pass through each other
  while (sim.time() < 6e-3) {
    sim.step();
    if (sim.steps() % 20 == 0) {
      r.linear_error = std::max(r.linear_error, (sim.linear_momentum() - p0).norm() / p_scale);
      r.angular_error = std::max(r.angular_error, (sim.angular_momentum() - l0).norm() / l_scale);
      r.touching = std::max(r.touching, sim.touching_pairs());
    }
  }
  // friction must have moved angular momentum between orbit and spin, or the check is idle
  r.spin_exchange = (spin_momentum() - spin0).norm() / l_scale;
  for (size_t k = 0; k < P.size(); ++k) r.deflected += (P.velocity[k] - v0[P.id[k]]).norm() > 0.5;
  std::printf("%s: max |dP|/P_scale = %.3e, max |dL|/L_scale = %.3e, spin exchanged %.3e L_scale, peak touching pairs %ld, "
              "%ld of %zu particles deflected, %ld steps, neighbour builds %ld\n",
              law.c_str(), r.linear_error, r.angular_error, r.spin_exchange, r.touching, r.deflected, P.size(), sim.steps(),
              sim.neighbor_builds());
  return r;
}

}  // namespace

TEST(MomentumConservation, ClumpsCollideWithFrictionAndDamping) {
  for (const std::string law : {"hertz_mindlin", "linear"}) {
    const MomentumRun r = throw_clumps(law);
    EXPECT_LT(r.linear_error, 1e-12) << law;
    EXPECT_LT(r.angular_error, 1e-12) << law;
    EXPECT_GT(r.deflected, 343) << law << ": most particles must collide";
    EXPECT_GT(r.spin_exchange, 1e-4) << law << ": friction must exchange orbital and spin angular momentum";
  }
}

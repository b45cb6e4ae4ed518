// Serial vs OpenMP regression (LAMMPS unittest/force-styles style): the same scene run with one
// and with two threads must give bit-identical particle states.  The engine is written for this
// (simulation.h): each thread scatters the pairs of the particles it owns in pair order, particles
// reached from a lower thread's range are gathered from per-pair results in that same order, the
// wall sums are serial and the neighbour list is assembled in thread order, so no floating-point
// sum depends on the thread count or on where the threads' ranges are split.  Any race or thread-order-dependent sum shows
// up as a difference in the last bit, amplified by the chaotic dynamics of a granular packing.
// Scenes: ~3,000 frictional spheres thrown down (0.5 m/s plus random velocities and spins) and
// settling under gravity onto walls, for 2,000 steps with neighbour rebuilds and spatial
// re-sorts (sort_interval 3): Hertz-Mindlin in a box of plane walls; linear law with Cundall local
// damping in a cylinder with a floor; and the Hertz box again with the load balancer fed random
// thread times every 7 steps, so that the threads' ranges move at random; and two of them with
// particle groups (clamps, prescribed velocities, external loads); and the linear cylinder with a
// rolling spring-dashpot per contact.  Compared by stable id
// (particles().id); tolerance: exact.
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cstring>
#include <random>

#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

struct State {
  std::vector<double> values;  // per id: position, velocity, angular velocity, orientation (13 doubles)
  long builds = 0;
  bool resorted = false;
  long touching = 0, wall_contacts = 0;
  long fused = 0;  // steps run as one parallel region
};

constexpr int kSide = 14, kLayers = 16;
constexpr double kSpacing = 2.4e-3;

void add_wall(Simulation& sim, std::unique_ptr<Wall> w, const std::string& name) {
  w->material = 0;
  w->name = name;
  sim.add_wall(std::move(w));
}

// fused: EngineSettings::fuse_steps (the loop between steps only reads through const access and
// pokes the load balancer, which is performance data), so that most steps run as one parallel
// region; otherwise every step runs the separate passes.
// groups: every 5th particle clamped in z and rotation, every 7th driven at a prescribed x
// velocity, every 11th pushed by an external force and torque, every 13th not integrated at all
// (core/groups.h), so the per-degree-of-freedom kernels run; the interaction forces are compared too.
void add_groups(Simulation& sim) {
  ParticleStore& P = sim.particles();
  P.enable_groups();
  P.enable_external_loads();
  for (const char* name : {"clamped", "driven", "loaded", "anchored"}) sim.groups().add(name);
  for (size_t p = 0; p < P.size(); ++p) {
    if (p % 5 == 0) {
      P.fixed[p] |= dof::kFixZ | dof::kFixRotation;
      P.group_bits[p] |= 1;
    }
    if (p % 7 == 1) {
      P.fixed[p] |= dof::kPrescribedX;
      P.velocity[p].x() = 0.01;
      P.group_bits[p] |= 2;
    }
    if (p % 11 == 2) {
      P.external_force[p] = Vec3(1e-4, -2e-5, 5e-5);
      P.external_torque[p] = Vec3(0, 0, 1e-9);
      P.group_bits[p] |= 4;
    }
    if (p % 13 == 3) {
      P.fixed[p] = dof::kFixAll;
      P.group_bits[p] |= 8;
    }
  }
  P.zero_clamped_velocities();
}

// via_setting: OpenMP's default stays at one thread and the engine is given `threads` through
// EngineSettings::threads (as a scene's [run] threads or --threads do).
State run(const std::string& law, bool cylinder, int threads, bool resplit = false, bool fused = false, bool groups = false,
          bool via_setting = false) {
  omp_set_num_threads(via_setting ? 1 : threads);
  int used = 0;
#pragma omp parallel
  {
#pragma omp single
    used = omp_get_num_threads();
  }
  EXPECT_EQ(used, via_setting ? 1 : threads) << "OpenMP did not give the requested thread count";

  Simulation sim;
  if (via_setting) sim.settings().threads = threads;
  Material m;
  m.name = "sand";
  m.density = 2650;
  m.youngs = law.starts_with("linear") ? 1e7 : 1e8;
  m.poisson = 0.25;
  m.friction = 0.5;
  m.restitution = 0.5;
  m.stiffness_ratio = 2.0 / 7.0;
  if (law.ends_with("_epsd")) m.model["rolling_friction"] = 0.3;
  sim.materials().add(m);
  sim.set_contact_law(law);
  sim.settings().gravity_on = true;
  sim.settings().gravity = Vec3(0, 0, -9.81);
  sim.settings().sort_interval = 3;
  sim.settings().fuse_steps = fused;
  if (cylinder) sim.settings().local_damping = 0.1;

  const double half = 0.5 * kSide * kSpacing;
  add_wall(sim, std::make_unique<PlaneWall>(Vec3(0, 0, -half), Vec3::UnitZ()), "floor");
  if (cylinder) {
    add_wall(sim, std::make_unique<CylinderWall>(Vec3::Zero(), Vec3::UnitZ(), 1.42 * half, true), "membrane");
  } else {
    for (int axis = 0; axis < 2; ++axis)
      for (double side : {-1.0, 1.0}) {
        Vec3 n = Vec3::Zero();
        n[axis] = -side;
        add_wall(sim, std::make_unique<PlaneWall>(side * half * Vec3::Unit(axis), n), "side");
      }
  }
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> radius(0.9e-3, 1.1e-3), jitter(-0.04, 0.04);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < kLayers; ++k)
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i) {
        const Vec3 x = Vec3((i + 0.5) * kSpacing - half, (j + 0.5) * kSpacing - half, -half + (k + 0.6) * kSpacing) +
                       kSpacing * Vec3(jitter(rng), jitter(rng), jitter(rng));
        if (cylinder && x.head<2>().norm() > 1.42 * half - 1.2e-3) continue;
        const Vec3 v = Vec3(0, 0, -0.5) + 0.3 * Vec3(gauss(rng), gauss(rng), gauss(rng));
        const Vec3 w = 300.0 * Vec3(gauss(rng), gauss(rng), gauss(rng));
        sim.particles().add(x, radius(rng), 0, sim.materials(), v, w);
      }
  if (groups) add_groups(sim);
  sim.initialize();
  const auto t0 = std::chrono::steady_clock::now();
  State s;
  std::mt19937_64 split_rng(7);
  std::uniform_real_distribution<double> share(0.05, 1.0);
  long resplits = 0;
  for (int step = 0; step < 2000; ++step) {
    const Simulation& reader = sim;
    const PairList& pl = reader.pairs();
    const std::vector<uint32_t> split_before = pl.owner_start;
    if (resplit && step % 7 == 3 && pl.partitioned(reader.particles().size(), threads)) {
      // as if the threads had been busy for random times: the next pair pass re-balances
      sim.pair_load().busy = {share(split_rng), share(split_rng)};
      sim.pair_load().calls = sim.pair_load().every - 1;
    }
    sim.step();
    resplits += resplit && step % 7 == 3 && reader.pairs().owner_start != split_before;
    s.touching += sim.touching_pairs();
    for (const auto& w : sim.walls()) s.wall_contacts += w->contacts;
  }
  const auto& P = sim.particles();
  const size_t per = groups ? 16 : 13;
  s.values.assign(per * P.size(), 0.0);
  for (size_t p = 0; p < P.size(); ++p) {
    s.resorted = s.resorted || P.id[p] != static_cast<int64_t>(p);
    double* out = &s.values[per * P.id[p]];
    if (groups)
      for (int c = 0; c < 3; ++c) out[13 + c] = P.interaction_force[p][c];
    for (int c = 0; c < 3; ++c) {
      out[c] = P.position[p][c];
      out[3 + c] = P.velocity[p][c];
      out[6 + c] = P.angular_velocity[p][c];
    }
    out[9] = P.orientation[p].w();
    out[10] = P.orientation[p].x();
    out[11] = P.orientation[p].y();
    out[12] = P.orientation[p].z();
  }
  s.builds = sim.neighbor_builds();
  s.fused = sim.fused_steps();
  if (resplit) {
    EXPECT_GT(resplits, 50);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s%s, %d thread(s), %.2f s: %zu particles, %ld neighbour builds, mean touching pairs %.0f, mean wall contacts %.0f\n",
              law.c_str(), cylinder ? " (cylinder, local damping)" : " (box)", threads, seconds, P.size(), s.builds, s.touching / 2000.0,
              s.wall_contacts / 2000.0);
  return s;
}

void compare(const std::string& law, bool cylinder, bool resplit = false, bool fused = false, bool groups = false) {
  const int before = omp_get_max_threads();
  const State serial = run(law, cylinder, 1, false, false, groups);
  const State threaded = run(law, cylinder, 2, resplit, fused, groups);
  omp_set_num_threads(before);
  EXPECT_EQ(serial.fused, 0) << "one thread never fuses";
  // all but the steps that may need a rebuild (and the first) run fused
  if (fused) EXPECT_GT(threaded.fused, 2000 - 4 * threaded.builds - 1) << law;
  else EXPECT_EQ(threaded.fused, 0) << law;
  // the scene must exercise what can break: rebuilds, re-sorts, contacts with walls and pairs
  EXPECT_GT(serial.builds, 10) << law;
  EXPECT_TRUE(serial.resorted) << law;
  EXPECT_GT(serial.touching, 0) << law;
  EXPECT_GT(serial.wall_contacts, 0) << law;
  EXPECT_EQ(serial.builds, threaded.builds) << law;
  ASSERT_EQ(serial.values.size(), threaded.values.size());
  size_t differing = 0;
  for (size_t k = 0; k < serial.values.size(); ++k)
    differing += std::memcmp(&serial.values[k], &threaded.values[k], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u) << law << ": " << differing << " of " << serial.values.size()
                           << " state values differ between 1 and 2 threads";
}

}  // namespace

TEST(Threads, HertzBoxBitIdentical) { compare("hertz_mindlin", false); }
TEST(Threads, LinearCylinderBitIdentical) { compare("linear", true); }
TEST(Threads, HertzBoxRandomSplitsBitIdentical) { compare("hertz_mindlin", false, true); }
// The step as one parallel region with point-to-point waits (Simulation::fused_forces).
TEST(Threads, FusedStepHertzBoxBitIdentical) { compare("hertz_mindlin", false, false, true); }
TEST(Threads, FusedStepLinearCylinderBitIdentical) { compare("linear", true, false, true); }
TEST(Threads, FusedStepRandomSplitsBitIdentical) { compare("hertz_mindlin", false, true, true); }
// A rolling spring per contact (contact/rolling_epsd.h), carried through rebuilds and re-sorts.
TEST(Threads, FusedStepRollingSpringsBitIdentical) { compare("linear_epsd", true, false, true); }
// Groups: clamped and prescribed degrees of freedom, external loads (core/groups.h), separate and fused.
// The thread count is the engine's setting, not OpenMP's process-wide default: two threads by
// settings().threads (with OpenMP at one) fuse their steps and give the serial numbers.
TEST(Threads, EngineSettingChoosesTheThreadCount) {
  const int before = omp_get_max_threads();
  const State serial = run("hertz_mindlin", false, 1);
  const State set = run("hertz_mindlin", false, 2, false, true, false, /*via_setting=*/true);
  omp_set_num_threads(before);
  EXPECT_GT(set.fused, 0) << "two threads from the setting run fused steps";
  ASSERT_EQ(serial.values.size(), set.values.size());
  for (size_t k = 0; k < serial.values.size(); ++k) ASSERT_EQ(serial.values[k], set.values[k]) << k;
}

TEST(Threads, GroupsLinearCylinderBitIdentical) { compare("linear", true, false, false, true); }
TEST(Threads, FusedStepGroupsHertzBoxBitIdentical) { compare("hertz_mindlin", false, true, true, true); }

// Restart regression (as LAMMPS unittest/force-styles: the same forces after a restart).  A box
// of 288 frictional Hertz-Mindlin spheres settles under gravity onto five plane walls while a
// servo-controlled lid presses down.  Running N + M steps straight must give bit-identical
// positions, velocities, spins, forces and wall states (EXPECT_EQ on doubles, particles matched by
// id) to running N steps, writing a checkpoint, restoring it into a freshly built Simulation and
// running M more.  The scene is set up so that contacts, neighbour rebuilds, spatial re-sorts and
// the servo are all active in the M steps after the restart.  The same with an elastic-plastic
// rolling spring per contact (law hertz_mindlin_epsd), whose springs the checkpoint carries.
#include <gtest/gtest.h>
#include "scratch.h"
#include <unistd.h>

#include <filesystem>
#include <random>

#include "engine/simulation.h"
#include "io/checkpoint.h"
#include "core/types.h"
#include "porelab/h5.h"
#include "wall/wall.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

using porelab_test::scratch_file;

constexpr double kSpacing = 2.2e-3;  // lattice spacing, m
constexpr int kNx = 6, kNy = 6, kNz = 8;
constexpr long kStepsBefore = 1500, kStepsAfter = 1500;




std::unique_ptr<PlaneWall> plane(const std::string& name, const Vec3& point, const Vec3& normal) {
  auto w = std::make_unique<PlaneWall>(point, normal);
  w->name = name;
  w->material = 0;
  return w;
}

// The scene, as a scene file would build it: same materials, law, walls and particles each time.
void build_scene(Simulation& sim, const std::string& law = "hertz_mindlin") {
  Material m;
  m.name = "quartz";
  m.density = 2650;
  m.youngs = 1e8;
  m.poisson = 0.25;
  m.friction = 0.5;
  m.restitution = 0.5;
  if (law != "hertz_mindlin") m.model["rolling_friction"] = 0.3;
  const int mat = sim.materials().add(m);
  sim.set_contact_law(law);
  sim.settings().gravity_on = true;
  sim.settings().gravity = Vec3(0, 0, -9.81);
  sim.settings().local_damping = 0.05;
  sim.settings().skin = 0.2e-3;
  sim.settings().sort_interval = 2;

  const double lx = kNx * kSpacing, ly = kNy * kSpacing, lz = kNz * kSpacing;
  sim.add_wall(plane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1)));
  sim.add_wall(plane("x_lo", Vec3(0, 0, 0), Vec3(1, 0, 0)));
  sim.add_wall(plane("x_hi", Vec3(lx, 0, 0), Vec3(-1, 0, 0)));
  sim.add_wall(plane("y_lo", Vec3(0, 0, 0), Vec3(0, 1, 0)));
  sim.add_wall(plane("y_hi", Vec3(0, ly, 0), Vec3(0, -1, 0)));
  auto lid = plane("lid", Vec3(0, 0, lz + 0.2e-3), Vec3(0, 0, -1));
  lid->control = WallControl::servo;
  lid->servo.target_stress = 500.0;
  lid->servo.max_velocity = 0.2;
  sim.add_wall(std::move(lid));

  std::mt19937_64 rng(20240607);
  std::uniform_real_distribution<double> radius(0.9e-3, 1.05e-3), jitter(-0.05e-3, 0.05e-3), speed(-0.1, 0.1), spin(-50, 50);
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        const Vec3 x((i + 0.5) * kSpacing + jitter(rng), (j + 0.5) * kSpacing + jitter(rng), (k + 0.5) * kSpacing + jitter(rng));
        sim.particles().add(x, radius(rng), mat, sim.materials(), Vec3(speed(rng), speed(rng), speed(rng)),
                            Vec3(spin(rng), spin(rng), spin(rng)));
      }
}

void expect_same_state(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.steps(), b.steps());
  EXPECT_EQ(a.neighbor_builds(), b.neighbor_builds());
  const ParticleStore& P = a.particles();
  const ParticleStore& Q = b.particles();
  size_t mismatched = 0;
  for (size_t p = 0; p < P.size(); ++p) {
    const long q = b.index_of(P.id[p]);
    ASSERT_GE(q, 0) << "particle " << P.id[p] << " missing after restart";
    const bool same = P.position[p] == Q.position[q] && P.velocity[p] == Q.velocity[q] &&
                      P.angular_velocity[p] == Q.angular_velocity[q] && P.force[p] == Q.force[q] &&
                      P.torque[p] == Q.torque[q] && P.orientation[p].coeffs() == Q.orientation[q].coeffs();
    if (!same && mismatched++ < 5) {
      ADD_FAILURE() << "particle " << P.id[p] << " differs: position " << P.position[p].transpose() << " vs "
                    << Q.position[q].transpose() << ", velocity " << P.velocity[p].transpose() << " vs " << Q.velocity[q].transpose();
    }
    EXPECT_EQ(P.position[p].x(), Q.position[q].x());
    EXPECT_EQ(P.velocity[p].z(), Q.velocity[q].z());
    EXPECT_EQ(P.angular_velocity[p].y(), Q.angular_velocity[q].y());
  }
  EXPECT_EQ(mismatched, 0u);
  ASSERT_EQ(a.walls().size(), b.walls().size());
  for (size_t k = 0; k < a.walls().size(); ++k) {
    const Wall& u = *a.walls()[k];
    const Wall& v = *b.walls()[k];
    EXPECT_EQ(u.force, v.force) << u.name;
    EXPECT_EQ(u.normal_force, v.normal_force) << u.name;
    EXPECT_EQ(u.stress, v.stress) << u.name;
    EXPECT_EQ(u.displacement, v.displacement) << u.name;
    EXPECT_EQ(u.normal_velocity, v.normal_velocity) << u.name;
    EXPECT_EQ(u.contacts, v.contacts) << u.name;
    EXPECT_EQ(static_cast<const PlaneWall&>(u).point(), static_cast<const PlaneWall&>(v).point()) << u.name;
  }
}

static void restart_is_bit_identical(const std::string& law) {
  Simulation straight;
  build_scene(straight, law);
  straight.initialize();
  straight.run(kStepsBefore);
  const long builds_at_checkpoint = straight.neighbor_builds();
  const fs::path path = scratch_file("restart.h5");
  write_checkpoint(path, straight);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  straight.run(kStepsAfter);

  Simulation restored;
  build_scene(restored, law);  // same scene; its particles are replaced by the checkpoint's
  read_checkpoint(path, restored);
  EXPECT_EQ(restored.steps(), kStepsBefore);
  restored.run(kStepsAfter);

  // the restarted segment exercised what can break a restart
  EXPECT_GE(straight.neighbor_builds() - builds_at_checkpoint, 3) << "too few neighbour rebuilds after the restart";
  EXPECT_GT(straight.touching_pairs(), 20);  // the restart must carry live contact histories
  EXPECT_GT(straight.walls()[0]->contacts, 0);
  EXPECT_GT(straight.walls().back()->contacts, 0) << "the servo lid never reached the packing";
  expect_same_state(straight, restored);
}

TEST(Checkpoint, RestartIsBitIdentical) { restart_is_bit_identical("hertz_mindlin"); }

TEST(Checkpoint, RestartIsBitIdenticalWithRollingSprings) {
  {
    // the springs are live at the checkpoint: some pair's and some wall contact's are loaded
    Simulation sim;
    build_scene(sim, "hertz_mindlin_epsd");
    sim.initialize();
    sim.run(kStepsBefore);
    const PairList& pl = std::as_const(sim).pairs();
    ASSERT_EQ(pl.rolling.size(), pl.size());
    size_t loaded = 0;
    for (const Vec3& m : pl.rolling) loaded += m.norm() > 0.0;
    EXPECT_GT(loaded, 10u);
    size_t wall_loaded = 0;
    for (const Vec3& m : sim.walls()[0]->rolling) wall_loaded += m.norm() > 0.0;
    EXPECT_GT(wall_loaded, 0u);
  }
  restart_is_bit_identical("hertz_mindlin_epsd");
}

TEST(Checkpoint, GroupInRunFileIsReplacedAndRestored) {
  Simulation straight;
  build_scene(straight);
  straight.initialize();
  const fs::path path = scratch_file("run.h5");
  porelab::h5::File file = porelab::h5::File::create(path);
  file.create_group("frames");
  straight.run(200);
  write_checkpoint(file, straight);
  straight.run(300);
  write_checkpoint(file, straight);  // replaces the first
  EXPECT_TRUE(file.exists("frames"));
  EXPECT_EQ(file.group("checkpoint").int_attribute("steps"), 500);
  straight.run(200);

  Simulation restored;
  build_scene(restored);
  read_checkpoint(file, restored);
  restored.run(200);
  expect_same_state(straight, restored);
}

TEST(Checkpoint, SceneMismatchIsReported) {
  Simulation sim;
  build_scene(sim);
  sim.initialize();
  sim.run(10);
  const fs::path path = scratch_file("mismatch.h5");
  write_checkpoint(path, sim);

  auto message = [&](auto&& tweak) {
    Simulation other;
    build_scene(other);
    tweak(other);
    try {
      read_checkpoint(path, other);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string walls = message([](Simulation& s) { s.walls().pop_back(); });
  EXPECT_NE(walls.find("6 walls in the checkpoint, 5 in the scene"), std::string::npos) << walls;
  const std::string law = message([](Simulation& s) { s.set_contact_law("linear"); });
  EXPECT_NE(law.find("contact law 'hertz_mindlin' in the checkpoint, 'linear' in the scene"), std::string::npos) << law;
  const std::string name = message([](Simulation& s) { s.walls()[2]->name = "x_max"; });
  EXPECT_NE(name.find("wall 2 is 'x_hi'"), std::string::npos) << name;
  const std::string missing = [&] {
    Simulation other;
    build_scene(other);
    try {
      read_checkpoint(scratch_file("no_such_file.h5"), other);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_NE(missing.find("no_such_file.h5"), std::string::npos) << missing;
}

}  // namespace

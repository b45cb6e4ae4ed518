// Isotropic compaction (lab/isotropic_compaction.h) of a simple-cubic block of 4 x 4 x 4 equal
// spheres (R = 0.5 mm, touching, frictionless, linear contacts E_c = 1 GPa) in a cuboid cell.
// Each row of 4 spheres between two opposite walls carries F = sigma L^2 / 16 through 3 sphere
// contacts and 2 wall contacts of the same stiffness k = 2 E_c (2R) (linear.h, Eq. 2.50; the wall a
// mirror sphere), so the side L of the cubic cell under the isotropic stress sigma is
//   L = 2 R N - (N + 1) F / k,   F = sigma L^2 / N^2   (N = 4; the positive root of the quadratic)
// and the porosity n = 1 - N^3 (4/3) pi R^3 / L^3.  Checked at each held stress (1 and 10 MPa, the
// unloading to 0.5 MPa) within 1e-4 of the closed form at the measured platen stress; the servo
// holds each target within the equilibrium tolerance (1%), the porosity falls on loading and comes
// back on unloading (frictionless contacts are elastic), and target_porosity stops the walls
// within a step of it, the sample then settling between them.  Scene key errors name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "engine/simulation.h"
#include "lab/lab_test.h"
#include "lab_run.h"
#include "scene/scene.h"

using namespace porescale;
using nlohmann::json;

namespace {

json run_test(const std::string& text, long max_steps = 2000000) { return porelab_test::run_lab_test(text, max_steps); }

std::string block(const std::string& test_keys) {
  return R"([run]
name = "sc compaction"
seed = 1
[damping]
local = 0.7
[contact]
law = "linear"
[[material]]
name = "grain"
density = "2650 kg/m^3"
youngs = "1 GPa"
friction = 0.0
stiffness_ratio = 1.0
[particles]
source = "lattice"
lattice = "sc"
radius = "0.5 mm"
min = [0, 0, 0]
max = ["4 mm", "4 mm", "4 mm"]
[test]
kind = "isotropic_compaction"
shape = "cuboid"
max_velocity = "0.2 m/s"
)" + test_keys;
}

// The closed form of the header at stress sigma (Pa).
double lattice_porosity(double sigma) {
  const double R = 0.5e-3, E = 1e9, N = 4, k = 2 * E * 2 * R;
  const double a = (N + 1) * sigma / (N * N * k);  // L = 2 R N - a L^2
  const double L = 2 * (2 * R * N) / (1 + std::sqrt(1 + 4 * a * 2 * R * N));  // the root without cancellation
  return 1 - N * N * N * 4.0 / 3.0 * std::numbers::pi * R * R * R / (L * L * L);
}

}  // namespace

TEST(IsotropicCompaction, SimpleCubicBlockFollowsTheClosedFormAndRecoversOnUnloading) {
  const json s = run_test(block("stresses = [\"1 MPa\", \"10 MPa\"]\nunload_to = \"0.5 MPa\"\n"));
  ASSERT_TRUE(s["complete"].get<bool>()) << s.dump(1);
  const json& p = s["points"];
  ASSERT_EQ(p.size(), 3u) << s.dump(1);
  for (const json& q : p) {
    const double target = q["sigma_target_Pa"].get<double>(), sigma = q["sigma_a_Pa"].get<double>();
    EXPECT_NEAR(sigma / target, 1.0, 0.01) << q.dump();
    EXPECT_NEAR(q["sigma_lat_Pa"].get<double>() / target, 1.0, 0.01) << q.dump();
    EXPECT_NEAR(q["porosity_1"].get<double>(), lattice_porosity(sigma), 1e-4) << q.dump();
    EXPECT_NEAR(q["coordination_1"].get<double>(), 2.0 * 3 * 4 * 4 * 3 / 64, 1e-12) << "every lattice neighbour touches";
  }
  const double n1 = p[0]["porosity_1"], n10 = p[1]["porosity_1"], n05 = p[2]["porosity_1"];
  EXPECT_LT(n10, n1 - 5e-3);  // 10 MPa: overlaps of 1% of R
  EXPECT_GT(n05, n1);         // elastic: unloading gives the porosity back
  EXPECT_NEAR(1 - std::numbers::pi / 6, lattice_porosity(1e-3), 1e-8);  // the closed form's zero-stress limit
}

TEST(IsotropicCompaction, TargetPorosityStopsTheWallsThere) {
  const json s = run_test(block("stresses = [\"1 MPa\", \"10 MPa\", \"20 MPa\"]\ntarget_porosity = 0.47\n"));
  ASSERT_TRUE(s["complete"].get<bool>()) << s.dump(1);
  ASSERT_EQ(s["points"].size(), 2u) << "1 MPa held, then 0.47 reached on the way to 10 MPa and settled: " << s.dump(1);
  EXPECT_EQ(s["target_reached_at_Pa"].get<double>(), 10e6);
  const double n = s["points"][1]["porosity_1"].get<double>();
  EXPECT_LE(n, 0.47);
  EXPECT_GT(n, 0.47 - 1e-5) << "the walls stop within a step of the target";
  EXPECT_EQ(s["stages"].back()["name"], "settle at porosity 0.47");
}

TEST(IsotropicCompaction, BadKeysNameTheKey) {
  auto error_of = [](const std::string& text) {
    try {
      Simulation sim;
      load_scene_text(text, "test.toml", sim);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = error_of(block("stresses = [\"10 MPa\", \"1 MPa\"]\n"));
  EXPECT_NE(e.find("'stresses'"), std::string::npos) << e;
  EXPECT_NE(e.find("must increase"), std::string::npos) << e;
  e = error_of(block("stresses = [\"1 MPa\"]\nunload_to = \"2 MPa\"\n"));
  EXPECT_NE(e.find("'unload_to'"), std::string::npos) << e;
  e = error_of(block("stresses = [\"1 MPa\"]\ntarget_porosity = 1.5\n"));
  EXPECT_NE(e.find("'target_porosity'"), std::string::npos) << e;
  e = error_of(block("stresses = [\"1 MPa\"]\ntarget_porosity = 0.4\nunload_to = \"0.5 MPa\"\n"));
  EXPECT_NE(e.find("'unload_to'"), std::string::npos) << e;
}

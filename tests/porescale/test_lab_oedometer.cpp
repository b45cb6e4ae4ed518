// Lab tests on a box cell with fixed lateral walls (lab/box_test.h): "uniaxial_strain"
// (lab/uniaxial_strain.h) and "stressed_dissolution" (lab/stressed_dissolution.h).
//  1. Elastic uniaxial strain of a bonded simple-cubic block (4 x 4 x 6 spheres, R = 0.5 mm,
//     touching, bonds only along the axes, linear contacts E_c = 4 GPa, bonds E_b = 4 GPa,
//     lambda = 0.8, unbreakable).  Each vertical column is a chain of springs in series: 5
//     sphere-sphere links, each a bond k_b = E_b pi (lambda R)^2 / (2R) in parallel with the contact
//     k_c = 2 E_c (2R) (linear.h, Eq. 2.50), and 2 sphere-platen contacts k_w = 2 E_c (2R) (wall as a
//     mirror sphere).  Under uniaxial strain each column carries sigma_v s^2 (s = 2R), so
//       d eps_zz / d sigma_v = s^2 (5 / (k_b + k_c) + 2 / k_w) / H_0          (H_0 = 6 s)
//     = 1.2491e-4 per MPa; checked within 0.5% (servo and equilibrium tolerance 1e-2 on stresses
//     that are held to ~1e-10 here; the contact overlap changes H_0 by < 1e-4).  Laterally nothing
//     couples (axial links only, frictionless walls): the side forces stay at their seating value,
//     so K0_incremental = d sigma_h / d sigma_v is only the shrinking wall area, sigma_h0 eps / dsigma
//     ~ 1.2e-5; checked |K0_incremental| < 1e-4.  Eq. 6.2 against the measured porosity: with
//     fixed lateral walls and incompressible spheres V = V_0 (1 - eps_zz), so
//     1 - V_s / V = (phi_0 - eps_zz) / (1 - eps_zz) is an identity; checked to 1e-12 at each step.
//  2. Stressed dissolution of a small bonded random packing (0.5 mm cube, diameters 50-100 um, porosity 0.45,
//     Table 5.1 parameters) at sigma_zz = 30 MPa, lambda 0.8 -> 0.4 (seed 5.4.1, Fig. 5.9):
//     eps_zz rises and sigma_xx / sigma_xx0 falls at every recorded lambda (monotone; the
//     recorded points are equilibrium states, so no noise margin is needed), and the platen
//     stress, averaged over each 200-step window while dissolving and equilibrating, stays within
//     1% of the target, and within 1% at every recorded point.
//  3. Grain dissolution (remove_fractions): the removed counts are round(V_diss N_0) and eps_zz
//     rises; a restart from a checkpoint taken mid-dissolution ends with the same summary numbers
//     as the uninterrupted run (bit-identical), and the same scene twice gives identical summaries.
//  4. A ramp with unloading (the same block): points at the 9 report stresses, unloading back along
//     the loading line (elastic, within 1%) with points at the report stresses on the way down, and
//     restarts split on the loading and on the unloading ramp end bit-identically.
//  5. Scene key errors name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "engine/simulation.h"
#include "lab/lab_test.h"
#include "run/runner.h"
#include "lab_run.h"
#include "scene/scene.h"
#include "scratch.h"

using namespace porescale;
using nlohmann::json;

namespace {

json run_test(const std::string& text, long max_steps = 2000000) { return porelab_test::run_lab_test(text, max_steps); }

// Through the runner (outputs; a checkpoint at the end), optionally restarted from `restart`.
json run(const std::string& text, const std::filesystem::path& out, const std::filesystem::path& restart = {}) {
  Simulation sim;
  Scene scene = load_scene_text(text, "test.toml", sim);
  RunOptions o;
  o.out = out;
  o.progress = false;
  o.install_signal_handlers = false;
  o.restart = restart;
  if (!restart.empty()) o.extra_steps = 10000000;
  run_scene(scene, sim, o);
  return scene.test->summary(sim);
}

// The scene stopped at step `split` ([run] steps) and restarted from its checkpoint ends as `full`.
void expect_restart_identical(const std::string& base, long split, const json& full, const std::string& name) {
  std::string capped = base;
  capped.replace(capped.find("[run]\n"), 6, "[run]\nsteps = " + std::to_string(split) + "\n");
  const auto first = porelab_test::scratch_dir(name + "_first");
  run(capped, first);
  const json resumed = run(base, porelab_test::scratch_dir(name + "_resumed"), first / "run.h5");
  EXPECT_EQ(resumed.dump(), full.dump());
}

const std::string kMaterial = R"(
[damping]
local = 0.7
[contact]
law = "linear"
[[material]]
name = "grain"
density = "2650 kg/m^3"
youngs = "4 GPa"
friction = 0.5
stiffness_ratio = 1.0
)";

const std::string kCubic = R"([run]
name = "sc"
seed = 1
)" + kMaterial + R"(
[particles]
source = "lattice"
lattice = "sc"
radius = "0.5 mm"
min = [0, 0, 0]
max = ["4 mm", "4 mm", "6 mm"]
[bonds]
when = "start"
gap = "0.1 um"
youngs = "4 GPa"
stiffness_ratio = 1.0
lambda = 0.8
tensile_strength = "1e6 MPa"
shear_strength = "1e6 MPa"
[test]
kind = "uniaxial_strain"
seating_stress = "0.1 MPa"
max_stress = "1.1 MPa"
stresses = ["0.6 MPa", "1.1 MPa"]
max_velocity = "0.5 m/s"
)";

std::string packing(double side_mm, int seed) {
  return "[run]\nname = \"packing\"\nseed = " + std::to_string(seed) + "\n" + kMaterial + R"(
[particles]
source = "random"
region = "box"
min = [0, 0, 0]
max = [")" + std::to_string(side_mm) + " mm\", \"" + std::to_string(side_mm) + " mm\", \"" + std::to_string(side_mm) + R"( mm"]
diameter_min = "50 um"
diameter_max = "100 um"
porosity = 0.45
[bonds]
when = "start"
gap_fraction = 0.05
youngs = "4 GPa"
stiffness_ratio = 1.0
lambda = 0.8
tensile_strength = "20 MPa"
shear_strength = "80 MPa"
)";
}

const std::string kLambdaTest = R"(
[test]
kind = "stressed_dissolution"
stress = "30 MPa"
lambda_to = 0.4
dissolution_steps = 8000
lambda_points = [0.7, 0.6, 0.5]
)";

const std::string kRemovalTest = R"(
[test]
kind = "stressed_dissolution"
stress = "30 MPa"
remove_fractions = [0.04, 0.08]
)";

}  // namespace

TEST(UniaxialStrain, SimpleCubicColumnsFollowSeriesSprings) {
  const json t = run_test(kCubic);
  ASSERT_TRUE(t["completed"].get<bool>());
  const double R = 0.5e-3, s = 2 * R, E = 4e9, lambda = 0.8;
  const double k_b = E * std::numbers::pi * std::pow(lambda * R, 2) / s, k_c = 2 * E * s, k_w = 2 * E * s;
  const double H0 = t["height0_m"].get<double>();
  const double compliance = s * s * (5.0 / (k_b + k_c) + 2.0 / k_w) / H0;  // 1/Pa
  const auto& p = t["load_points"];
  ASSERT_EQ(p.size(), 3u);  // seated, 0.6 MPa, 1.1 MPa
  const double slope = (p[2]["eps_zz_1"].get<double>() - p[0]["eps_zz_1"].get<double>()) /
                       (p[2]["sigma_v_Pa"].get<double>() - p[0]["sigma_v_Pa"].get<double>());
  std::printf("d eps_zz / d sigma_v: measured %.6g /MPa, series springs %.6g /MPa; K0_incremental %.3g; K0 at the end %.4g\n",
              1e6 * slope, 1e6 * compliance, t["K0_incremental_1"].get<double>(), t["K0_end_of_loading_1"].get<double>());
  EXPECT_NEAR(slope / compliance, 1.0, 0.005);
  EXPECT_LT(std::abs(t["K0_incremental_1"].get<double>()), 1e-4);
  for (const auto& q : p) {
    EXPECT_NEAR(q["porosity_eq62_1"].get<double>(), q["porosity_measured_1"].get<double>(), 1e-12) << q.dump();
    EXPECT_NEAR(q["sigma_v_Pa"].get<double>() / q["sigma_target_Pa"].get<double>(), 1.0, 0.01);
  }
  // the block's own porosity: 1 - pi/6 for simple cubic, less the seating compression
  EXPECT_NEAR(t["porosity0_1"].get<double>(), 1.0 - std::numbers::pi / 6.0, 1e-3);
}

TEST(StressedDissolution, CementDissolutionCompactsAndRelaxesTheHorizontalStress) {
  const json t = run_test(packing(0.5, 11) + kLambdaTest);
  ASSERT_TRUE(t["completed"].get<bool>());
  const auto& p = t["points"];
  ASSERT_EQ(p.size(), 5u);  // lambda 0.8 (reference), 0.7, 0.6, 0.5, 0.4
  for (size_t k = 0; k < p.size(); ++k) {
    std::printf("lambda %.3f  eps_zz %.4e  sigma_xx/sigma_xx0 %.4f  sigma_zz %.5g MPa  broken %ld tensile, %ld shear\n",
                p[k]["lambda_1"].get<double>(), p[k]["eps_zz_1"].get<double>(), p[k]["sigma_xx_over_sigma_xx0_1"].get<double>(),
                1e-6 * p[k]["sigma_zz_Pa"].get<double>(), p[k]["broken_tensile_1"].get<long>(), p[k]["broken_shear_1"].get<long>());
    EXPECT_NEAR(p[k]["sigma_zz_Pa"].get<double>() / 30e6, 1.0, 0.01);
    if (k == 0) continue;
    EXPECT_GT(p[k]["eps_zz_1"].get<double>(), p[k - 1]["eps_zz_1"].get<double>()) << "point " << k;
    EXPECT_LT(p[k]["sigma_xx_over_sigma_xx0_1"].get<double>(), p[k - 1]["sigma_xx_over_sigma_xx0_1"].get<double>()) << "point " << k;
  }
  EXPECT_NEAR(p[4]["lambda_1"].get<double>(), 0.4, 1e-12);
  const double worst = std::max(t["servo_worst_window_deviation_dissolving_1"].get<double>(),
                                t["servo_worst_window_deviation_equilibrating_1"].get<double>());
  std::printf("servo: worst 200-step window deviation from 30 MPa %.3g%%\n", 100 * worst);
  EXPECT_LT(worst, 0.01);
}

TEST(StressedDissolution, GrainRemovalRestartsBitIdenticallyAndRepeats) {
  const std::string base = packing(0.5, 5) + kRemovalTest;
  const json full = run(base, porelab_test::scratch_dir("removal_full"));
  ASSERT_TRUE(full["completed"].get<bool>());
  const auto& p = full["points"];
  ASSERT_EQ(p.size(), 3u);
  for (size_t k = 1; k < p.size(); ++k) {
    std::printf("V_diss %.3f (%ld removed, solid volume %.4f)  eps_zz %.4e  sigma_xx/sigma_xx0 %.4f\n", p[k]["V_diss_1"].get<double>(),
                p[k]["removed_particles"].get<long>(), p[k]["removed_solid_volume_fraction_1"].get<double>(), p[k]["eps_zz_1"].get<double>(),
                p[k]["sigma_xx_over_sigma_xx0_1"].get<double>());
    EXPECT_GT(p[k]["eps_zz_1"].get<double>(), p[k - 1]["eps_zz_1"].get<double>());
    EXPECT_NEAR(p[k]["V_diss_1"].get<double>(), k == 1 ? 0.04 : 0.08, 0.5 / 100.0);  // rounding to whole particles (N0 > 100)
  }
  // the same scene again: identical numbers
  const json again = run(base, porelab_test::scratch_dir("removal_again"));
  EXPECT_EQ(again.dump(), full.dump());
  // stopped mid-way (after the first removal) and restarted from its checkpoint
  expect_restart_identical(base, p[1]["step"].get<long>() - 300, full, "removal");
}

TEST(UniaxialStrain, RampRestartsBitIdentically) {
  std::string ramp = kCubic;
  ramp.replace(ramp.find("stresses = "), std::string("stresses = [\"0.6 MPa\", \"1.1 MPa\"]").size(),
               "stress_rate = \"5e9 Pa/s\"\nunload_to = \"0.5 MPa\"");
  const json full = run(ramp, porelab_test::scratch_dir("ramp_full"));
  ASSERT_TRUE(full["completed"].get<bool>());
  ASSERT_EQ(full["load_points"].size(), 11u);  // seated, 9 on the ramp, the end of loading
  // on the way down: the report stresses 1.0 ... 0.6 MPa (below max_stress, above unload_to), then
  // the unloaded equilibrium
  const json& un = full["unload_points"];
  ASSERT_EQ(un.size(), 6u);
  // unloading is elastic here: back along the loading line (within 1% at equilibrium, 3% on the ramp)
  const double slope = full["end_of_loading"]["eps_zz_1"].get<double>() / (1.1e6 - 0.1e6);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(un[k]["sigma_target_Pa"].get<double>(), 1.0e6 - 0.1e6 * static_cast<double>(k), 0.01e6) << k;
    EXPECT_NEAR(un[k]["eps_zz_1"].get<double>() / (slope * (un[k]["sigma_target_Pa"].get<double>() - 0.1e6)), 1.0, 0.03) << k;
  }
  EXPECT_NEAR(un[5]["eps_zz_1"].get<double>() / (slope * 0.4e6), 1.0, 0.01);
  // split on the loading ramp, and on the unloading ramp
  expect_restart_identical(ramp, full["load_points"][5]["step"].get<long>(), full, "ramp");
  expect_restart_identical(ramp, un[2]["step"].get<long>(), full, "unload_ramp");
}

TEST(LabOedometerScene, BadKeysAreNamed) {
  struct Case {
    std::string test, key;
  };
  const std::vector<Case> cases = {
      {"kind = \"uniaxial_strain\"\nstress_rate = \"1 MPa/s\"", "max_stress"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"", "stress_rate"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 m\"\nstress_rate = \"1 MPa/s\"", "max_stress"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstresses = [\"3 MPa\", \"2 MPa\"]", "stresses"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1 MPa\"", "stress_rate"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\nunload_to = \"6 MPa\"", "unload_to"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\ngrain_size = \"sand\"", "grain_size"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\nwall_material = \"steel\"", "wall_material"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\nmax_velocity = \"-1 m/s\"", "max_velocity"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\nbox = {lo = [0, 0, 0], hi = [1, 1, -1]}", "hi"},
      {"kind = \"uniaxial_strain\"\nmax_stress = \"5 MPa\"\nstress_rate = \"1e6 MPa/s\"\nseating = \"1 MPa\"", "seating"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"", "lambda_to"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"\nlambda_to = 0.4", "dissolution_steps"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"\nlambda_to = 0.4\ndissolution_steps = 100\nlambda_points = [0.3]", "lambda_points"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"\nremove_fractions = [0.1, 0.05]", "remove_fractions"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"\nremove_fractions = [0.1]\nlambda_every = 10", "lambda_every"},
      {"kind = \"stressed_dissolution\"\nstress = \"-3 MPa\"\nremove_fractions = [0.1]", "stress"},
      {"kind = \"stressed_dissolution\"\nstress = \"30 MPa\"\nremove_fractions = [0.1]\nequilibrium_stress_tolerance = 2", "equilibrium_stress_tolerance"},
  };
  const std::string base = kCubic.substr(0, kCubic.find("[test]"));
  for (const auto& c : cases) {
    Simulation sim;
    try {
      load_scene_text(base + "[test]\n" + c.test + "\n", "bad.toml", sim);
      ADD_FAILURE() << "no error for:\n" << c.test;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'" + c.key + "'"), std::string::npos) << "error for\n" << c.test << "\ndoes not name '" << c.key << "': " << msg;
    }
  }
}

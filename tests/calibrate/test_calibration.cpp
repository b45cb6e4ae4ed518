// Calibration (calibrate/): lab data read into SI from the units of its header; calibration files
// and the scene texts they make; the NLopt wrapper's repeatability; and the twin experiment: data
// made by the model itself on a ~120-sphere bonded triaxial sample with known bond modulus and
// tensile strength (4 GPa, 20 MPa): its pre-peak curve and its peak, recovered from a start 50% off within 2%, the 95% intervals
// holding the truth; the calibration killed (SIGKILL) part-way and rerun reuses every finished
// run, continues the one cut short from its checkpoint and ends at the identical optimum, and a
// third run makes no run at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "calibration.h"
#include "calibration_file.h"
#include "gauss_newton.h"
#include "lab_data.h"
#include "objective.h"
#include "run_store.h"
#include "minimize.h"
#include <fmt/format.h>

#include "porelab/h5.h"
#include "porelab/sha256.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"
#include "porelab/types.h"
#include "scratch.h"
#include "spawn.h"
#include "sweep/scene_run.h"

#if !defined(PORELAB_TEST_DATA_DIR) || !defined(CALIBRATE_EXE) || !defined(PORELAB_DATA_DIR)
#error "tests/CMakeLists.txt defines PORELAB_TEST_DATA_DIR, PORELAB_DATA_DIR and CALIBRATE_EXE"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

const std::string kScene = std::string(PORELAB_TEST_DATA_DIR) + "/calibrate/twin_triaxial.toml";

// The twin's free parameters (E_b, sigma_c, from 6 GPa and 30 MPa) and its one test.
const char* const kTwinParameters = R"([[parameter]]
key = "bonds.youngs"
lower = "1 GPa"
upper = "16 GPa"
start = "6 GPa"
scale = "log"

[[parameter]]
key = "bonds.tensile_strength"
lower = "5 MPa"
upper = "80 MPa"
start = "30 MPa"
scale = "log"

[[test]]
name = "0.69 MPa"
)";

// A scalar target of the twin's test at 2% uncertainty.
std::string twin_target(const std::string& quantity, double value) {
  return fmt::format("[[target]]\ntest = \"0.69 MPa\"\nquantity = \"{}\"\nvalue = {}\nuncertainty = 0.02\n", quantity, calibrate::toml_number(value));
}

// The twin's truth (E_b = 4 GPa, sigma_c = 20 MPa: the scene as written) into DIR/truth.
void run_truth(const fs::path& d) {
  const std::string text = porelab::read_text_file(kScene, "scene");
  const std::atomic<bool> stop{false};
  const auto r = upscale::sweep::run_scene_text(text, kScene, d / "truth", 1, 1, stop);
  ASSERT_EQ(r.status, "completed") << r.message;
}

}  // namespace

TEST(LabData, ColumnsInSIFromTheirUnits) {
  const fs::path d = porelab_test::scratch_dir("lab_units");
  write(d / "lab.csv", "# source: a test\naxial_strain_percent, deviatoric_stress_MPa,density_kg_per_m3,poisson_1\n0.5,12.5,2650,0.2\n1.0,20,2650,0.21\n");
  const calibrate::LabTable t = calibrate::read_lab_csv(d / "lab.csv");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.notes.at(0), "source: a test");
  EXPECT_DOUBLE_EQ(t.column("axial_strain_percent").si[1], 0.01);
  EXPECT_DOUBLE_EQ(t.column("deviatoric_stress_MPa").si[0], 12.5e6);
  EXPECT_TRUE(t.column("deviatoric_stress_MPa").dimension == porelab::dim::pressure);
  EXPECT_TRUE(t.column("density_kg_per_m3").dimension == porelab::dim::density);
  EXPECT_DOUBLE_EQ(t.column("poisson_1").si[1], 0.21);
  EXPECT_EQ(t.row_lines[1], 4u);
}

TEST(LabData, RefusesWhatItCannotRead) {
  const fs::path d = porelab_test::scratch_dir("lab_bad");
  auto err = [&](const std::string& text) {
    write(d / "bad.csv", text);
    return error_of([&] { (void)calibrate::read_lab_csv(d / "bad.csv"); });
  };
  EXPECT_NE(err("strain,stress_MPa\n0,1\n").find("bad.csv:1: column 'strain' has no unit"), std::string::npos);
  EXPECT_NE(err("strain_1,stress_furlong\n0,1\n").find("'furlong' is not a unit"), std::string::npos);
  EXPECT_NE(err("strain_1,stress_MPa\n0,1,2\n").find("bad.csv:2: 3 values in the row, 2 columns"), std::string::npos);
  EXPECT_NE(err("strain_1,stress_MPa\n0,abc\n").find("bad.csv:2: column 'stress_MPa': 'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(err("# only notes\n").find("no header"), std::string::npos);
  EXPECT_NE(err("strain_1,stress_MPa\n").find("no data rows"), std::string::npos);
}

TEST(OverrideKey, ArraysOfTablesByTheirOnlyTableOrTheirIndex) {
  const std::string text = "[[material]]\nname = \"a\"\nyoungs = 1\n[[material]]\nname = \"b\"\nyoungs = 2\n[run]\nseed = 1\n";
  const std::string second = porelab::override_toml_key(text, "material[1].youngs", "5.0");
  EXPECT_NE(second.find("name = \"b\"\nyoungs = 5.0"), std::string::npos);
  EXPECT_NE(second.find("name = \"a\"\nyoungs = 1\n"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)porelab::override_toml_key(text, "material.youngs", "5.0"); }).find("there are 2 [[material]] tables"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)porelab::override_toml_key(text, "material[2].youngs", "5.0"); }).find("no [[material]] table number 2"),
            std::string::npos);
  const std::string one = porelab::override_toml_key("[[material]]\nyoungs = 1\n", "material.youngs", "3.0");
  EXPECT_NE(one.find("youngs = 3.0"), std::string::npos);
}

TEST(CalibrationFile, ReadsTheDocumentedKeysAndMakesTheScenes) {
  const fs::path d = porelab_test::scratch_dir("calib_read");
  write(d / "targets.csv", "# Table-5.2-like\nconfining_stress_MPa,youngs_GPa,peak_MPa\n0.69,5.5,60\n6.9,12.4,115\n");
  write(d / "c.toml", "[calibration]\nscene = \"" + kScene +
                          "\"\nalgorithm = \"sbplx\"\nstarts = 3\nseed = 9\nmax_evaluations = 12\n[set]\n\"bonds.lambda\" = 0.7\n"
                          "[[parameter]]\nkey = \"bonds.youngs\"\nlower = \"1 GPa\"\nupper = \"16 GPa\"\nscale = \"log\"\n"
                          "[[parameter]]\nkey = \"material.friction\"\nlower = 0.2\nupper = 0.8\n"
                          "[[test]]\nname = \"low\"\nset = { \"test.confining_stress\" = \"0.69 MPa\" }\n"
                          "[[test]]\nname = \"high\"\nrole = \"predict\"\nset = { \"test.confining_stress\" = \"6.9 MPa\" }\n"
                          "[[target]]\ntest = \"low\"\nquantity = \"youngs_Pa\"\nfile = \"targets.csv\"\ncolumn = \"youngs_GPa\"\n"
                          "row = { confining_stress_MPa = 0.69 }\nuncertainty = 0.1\n"
                          "[[target]]\ntest = \"high\"\nquantity = \"peak_Pa\"\nfile = \"targets.csv\"\ncolumn = \"peak_MPa\"\n"
                          "row = { confining_stress_MPa = \"6.9 MPa\" }\n"
                          "[[fidelity]]\nname = \"coarse\"\nset = { \"test.axial_strain_rate\" = \"2000 1/s\" }\nmax_evaluations = 5\n"
                          "initial_step = 0.25\n");
  const calibrate::CalibrationFile c = calibrate::read_calibration(d / "c.toml");
  EXPECT_EQ(c.options.algorithm, "LN_SBPLX");
  EXPECT_DOUBLE_EQ(c.options.initial_step, 0.1);  // the default of the full level
  ASSERT_EQ(c.fidelities.size(), 1u);
  EXPECT_DOUBLE_EQ(c.fidelities[0].initial_step, 0.25);
  EXPECT_EQ(c.options.starts, 3);
  ASSERT_EQ(c.parameters.size(), 2u);
  EXPECT_DOUBLE_EQ(c.parameters[0].start, 4e9);  // geometric middle of 1 .. 16 GPa
  EXPECT_EQ(c.parameters[0].column, "bonds_youngs_Pa");
  EXPECT_DOUBLE_EQ(c.parameters[1].start, 0.5);
  EXPECT_EQ(c.parameters[1].column, "material_friction_1");
  EXPECT_NEAR(c.parameters[0].from_unit(c.parameters[0].to_unit(3e9)), 3e9, 1e-3);
  EXPECT_DOUBLE_EQ(c.parameters[0].from_unit(0.5), 4e9);
  ASSERT_EQ(c.targets.size(), 2u);
  EXPECT_DOUBLE_EQ(c.targets[0].value, 5.5e9);
  EXPECT_DOUBLE_EQ(c.targets[0].uncertainty, 0.1);
  EXPECT_DOUBLE_EQ(c.targets[1].value, 115e6);
  EXPECT_NE(c.targets[1].source.find("line 4"), std::string::npos);
  EXPECT_TRUE(c.tests[1].predict);
  EXPECT_EQ(c.levels(), 2u);
  const std::string coarse = c.scene_text(0, 0, {2e9, 0.3}), full = c.scene_text(1, 1, {2e9, 0.3});
  EXPECT_NE(coarse.find("axial_strain_rate = \"2000 1/s\""), std::string::npos);
  EXPECT_NE(coarse.find("lambda = 0.7"), std::string::npos);
  EXPECT_NE(coarse.find("youngs = 2000000000.0"), std::string::npos);
  EXPECT_NE(coarse.find("friction = 0.3"), std::string::npos);
  EXPECT_NE(full.find("confining_stress = \"6.9 MPa\""), std::string::npos);
  EXPECT_EQ(full.find("2000 1/s"), std::string::npos);
  EXPECT_NO_THROW(calibrate::check_scenes(c));
}

// The misfit of a run against a target and a curve, by hand: a fake run directory whose series
// has a consolidation stage at x = 0 (counted once on the rising envelope) and ends before the
// lab curve's last point (its last value is taken there).
TEST(Objective, TargetAndCurveResidualsByHand) {
  const fs::path d = porelab_test::scratch_dir("objective");
  write(d / "curve.csv", "axial_strain_percent,deviatoric_stress_MPa\n0.5,10\n1.0,20\n3.0,20\n");
  write(d / "c.toml", "[calibration]\nscene = \"" + kScene +
                          "\"\n[[parameter]]\nkey = \"bonds.youngs\"\nlower = \"1 GPa\"\nupper = \"8 GPa\"\n[[test]]\nname = \"t\"\n"
                          "[[target]]\ntest = \"t\"\nquantity = \"peak_Pa\"\nvalue = \"50 MPa\"\nuncertainty = 0.1\nweight = 4\n"
                          "[[curve]]\ntest = \"t\"\nfile = \"curve.csv\"\nx = \"axial_strain_percent\"\ny = \"deviatoric_stress_MPa\"\n"
                          "uncertainty = 0.05\nweight = 3\n");
  const calibrate::CalibrationFile c = calibrate::read_calibration(d / "c.toml");
  EXPECT_EQ(c.curves.at(0).series_x, "axial_strain_1");
  EXPECT_EQ(c.curves.at(0).series_y, "deviatoric_stress_Pa");
  const fs::path run = d / "run";
  fs::create_directories(run);
  write(run / "summary.json", R"({"status": "completed", "test": {"peak_Pa": 55e6}})");
  {
    porelab::h5::File h5 = porelab::h5::File::create(run / "run.h5");
    porelab::h5::Group g = h5.create_group("series");
    g.write("axial_strain_1", std::vector<double>{0, 0, 0, 0.004, 0.008, 0.02});
    g.write("deviatoric_stress_Pa", std::vector<double>{0, 1e6, 2e6, 8e6, 16e6, 22e6});
    h5.close();
  }
  const calibrate::TestMisfit m = calibrate::test_misfit(c, 0, run);
  ASSERT_EQ(m.residuals.size(), 4u);
  EXPECT_DOUBLE_EQ(m.residuals[0], 2.0 * (55e6 - 50e6) / (0.1 * 50e6));  // sqrt(4) (s - d) / (u d)
  // envelope (0, 0), (0.004, 8), (0.008, 16), (0.02, 22) MPa: s(0.005) = 10, s(0.01) = 17, s(0.03) = 22
  const double scale = std::sqrt(3.0 / 3.0) / (0.05 * 20e6);
  EXPECT_NEAR(m.residuals[1], scale * (10e6 - 10e6), 1e-9);
  EXPECT_NEAR(m.residuals[2], scale * (17e6 - 20e6), 1e-9);
  EXPECT_NEAR(m.residuals[3], scale * (22e6 - 20e6), 1e-9);
  EXPECT_NEAR(m.misfit[1], std::sqrt((0.0 + 9.0 + 4.0) / 3.0) / 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.misfit[0], 0.1);
  EXPECT_EQ(calibrate::residual_count(c, 0), 4u);
}

// The seed's calibrations of data/calibrations/ read, and every scene loads at the bounds.
TEST(CalibrationFile, TheSeedWorkflowsCheck) {
  for (const char* name : {"entrada_069.toml", "entrada_joint.toml"}) {
    const calibrate::CalibrationFile c = calibrate::read_calibration(std::string(PORELAB_DATA_DIR) + "/calibrations/" + name);
    EXPECT_EQ(c.parameters.size(), 4u) << name;
    EXPECT_EQ(c.targets.size(), 6u) << name;
    EXPECT_EQ(c.levels(), 2u) << name;
    EXPECT_DOUBLE_EQ(c.targets[1].value, 60e6) << name;  // Table 5.2: the experimental peak at 0.69 MPa
    EXPECT_NO_THROW(calibrate::check_scenes(c)) << name;
  }
}

// The joint fit of the bond strengths with the rolling spring-dashpot: its fixed keys reach the scenes.
TEST(CalibrationFile, TheRollingWorkflowChecks) {
  const calibrate::CalibrationFile c = calibrate::read_calibration(std::string(PORELAB_DATA_DIR) + "/calibrations/entrada_joint_rolling.toml");
  EXPECT_EQ(c.parameters.size(), 2u);
  EXPECT_EQ(c.targets.size(), 3u);
  EXPECT_EQ(c.levels(), 2u);
  EXPECT_DOUBLE_EQ(c.targets[0].value, 60e6);
  EXPECT_NO_THROW(calibrate::check_scenes(c));
}

TEST(CalibrationFile, TheStiffContactWorkflowChecks) {
  const calibrate::CalibrationFile c = calibrate::read_calibration(std::string(PORELAB_DATA_DIR) + "/calibrations/entrada_joint_hertz.toml");
  ASSERT_EQ(c.parameters.size(), 3u);
  EXPECT_EQ(c.parameters[2].key, "material.rolling_friction");
  EXPECT_EQ(c.targets.size(), 3u);
  EXPECT_EQ(c.levels(), 2u);
  EXPECT_DOUBLE_EQ(c.targets[2].value, 179e6);
  EXPECT_NO_THROW(calibrate::check_scenes(c));
}

// Gauss-Newton covariance C = (J^T J)^-1 for a modulus in Pa beside a dimensionless friction: in SI
// J^T J spans 18 orders of magnitude (its eigenvalue ratio far below 1e-12) although the fit is
// regular; in relative changes it is, and C equals D (Js^T Js)^-1 D from the 2x2 inverse by hand.
TEST(GaussNewton, MixedUnitsAreRegularAndFreeDirectionsAreNamed) {
  const double E = 2e9, mu = 0.4;
  Eigen::MatrixXd Js(3, 2);  // d r / d ln theta
  Js << 1.0, 0.5, 0.3, 1.0, 0.2, 0.2;
  Eigen::MatrixXd J(3, 2);  // d r / d theta, SI
  J.col(0) = Js.col(0) / E;
  J.col(1) = Js.col(1) / mu;
  const Eigen::Vector2d theta(E, mu), range(1e10, 1.0);
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> si(J.transpose() * J);
    ASSERT_LT(si.eigenvalues().minCoeff(), 1e-12 * si.eigenvalues().maxCoeff());  // the trap in SI
  }
  const calibrate::GaussNewton g = calibrate::gauss_newton(J, theta, range);
  ASSERT_FALSE(g.singular);
  EXPECT_TRUE(g.free.empty());
  // (Js^T Js) = [[a, b], [b, d]] and its inverse by hand
  const double a = 1.0 + 0.09 + 0.04, b = 0.5 + 0.3 + 0.04, d = 0.25 + 1.0 + 0.04, det = a * d - b * b;
  EXPECT_NEAR(g.covariance(0, 0), E * E * d / det, 1e-10 * E * E * d / det);
  EXPECT_NEAR(g.covariance(1, 1), mu * mu * a / det, 1e-10 * mu * mu * a / det);
  EXPECT_NEAR(g.covariance(0, 1), -E * mu * b / det, 1e-10 * E * mu * b / det);
  EXPECT_NEAR(g.condition, (a + d + std::sqrt((a - d) * (a - d) + 4 * b * b)) / (a + d - std::sqrt((a - d) * (a - d) + 4 * b * b)), 1e-9);

  // residuals linear in theta, r = J (theta - theta*) + e with e orthogonal to J's columns: the
  // Gauss-Newton step lands on theta*
  {
    const Eigen::Vector2d target(2.5e9, 0.35);
    Eigen::Vector3d e = Eigen::Vector3d(0.1, -0.2, 0.3);
    e -= Js * (Js.transpose() * Js).ldlt().solve(Js.transpose() * e);  // the part of e no theta can fit
    const Eigen::VectorXd r = J * (theta - target) + e;
    const calibrate::GaussNewton h = calibrate::gauss_newton(J, theta, range, r);
    ASSERT_EQ(h.step.size(), 2);
    EXPECT_NEAR((theta + h.step)(0), target(0), 1e-6 * target(0));
    EXPECT_NEAR((theta + h.step)(1), target(1), 1e-9);
  }

  // proportional columns (in relative changes): one free direction, (2, -1)/sqrt(5) up to its sign
  Eigen::MatrixXd K(3, 2);
  K << 1.0 / E, 2.0 / mu, 2.0 / E, 4.0 / mu, 0.5 / E, 1.0 / mu;
  const calibrate::GaussNewton s = calibrate::gauss_newton(K, theta, range);
  ASSERT_TRUE(s.singular);
  ASSERT_EQ(s.free.size(), 1u);
  EXPECT_NEAR(std::abs(s.free[0].dot(Eigen::Vector2d(2, -1) / std::sqrt(5.0))), 1.0, 1e-9);
  EXPECT_TRUE(std::isinf(s.condition));

  // one residual for two parameters; a zero parameter is scaled by its range
  Eigen::MatrixXd R(1, 2);
  R << 3.0 / 1e10, 4.0 / mu;
  const calibrate::GaussNewton u = calibrate::gauss_newton(R, Eigen::Vector2d(0.0, mu), range);
  ASSERT_TRUE(u.singular);
  ASSERT_EQ(u.free.size(), 1u);
  EXPECT_NEAR(std::abs(u.free[0].dot(Eigen::Vector2d(4, -3) / 5.0)), 1.0, 1e-9);
}

// The runs of an evaluation start longest first (the tests' last run times), unknowns and ties in
// request order: with two jobs, runs of 39, 50 and 74 s end after 89 s instead of 113.
TEST(RunStore, LongestExpectedRunStartsFirst) {
  EXPECT_EQ(calibrate::longest_first({39, 50, 74}), (std::vector<size_t>{2, 1, 0}));
  EXPECT_EQ(calibrate::longest_first({0, 5, 2, 5, 0}), (std::vector<size_t>{1, 3, 2, 0, 4}));
  EXPECT_EQ(calibrate::longest_first({0, 0, 0}), (std::vector<size_t>{0, 1, 2}));
  EXPECT_TRUE(calibrate::longest_first({}).empty());
}

TEST(Minimize, SeededGlobalSearchRepeatsAndErrorsPassThrough) {
  auto f = [](const std::vector<double>& x) { return (x[0] - 0.3) * (x[0] - 0.3) + (x[1] - 0.7) * (x[1] - 0.7); };
  calibrate::MinimizeOptions o;
  o.algorithm = "crs2";
  o.lower = {0, 0};
  o.upper = {1, 1};
  o.max_evaluations = 300;
  o.seed = 5;
  const auto a = calibrate::minimize(f, {0.5, 0.5}, o), b = calibrate::minimize(f, {0.5, 0.5}, o);
  EXPECT_EQ(a.x, b.x);
  EXPECT_NEAR(a.x[0], 0.3, 0.02);
  EXPECT_NEAR(a.x[1], 0.7, 0.02);
  struct Custom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  o.algorithm = "bobyqa";
  EXPECT_THROW(calibrate::minimize([](const std::vector<double>&) -> double { throw Custom("from the objective"); }, {0.5, 0.5}, o), Custom);
  EXPECT_THROW(calibrate::nlopt_algorithm_name("LD_LBFGS"), calibrate::OptimizerError);
  EXPECT_EQ(calibrate::nlopt_algorithm_name("direct_l"), "GN_DIRECT_L");
}

// Space mapping on the twin: E and peak of the model itself at E_b = 4 GPa, sigma_c = 20 MPa as
// the data (2%); the coarse level is the same sample loaded three times faster (its optimum 11% off
// the truth).  From the coarse optimum, the full level by space mapping recovers both within 2% in
// at most 6 full evaluations (a local BOBYQA refinement from the same point takes 13; measured,
// docs/calibration.md), each full evaluation followed by a search of the corrected coarse model.
TEST(Twin, SpaceMappingRefinesTheCoarseOptimumInAFewFullEvaluations) {
  const fs::path d = porelab_test::scratch_dir("space_mapping");
  ASSERT_NO_FATAL_FAILURE(run_truth(d));
  const json truth = read_json(d / "truth" / "summary.json");
  write(d / "sm.toml", fmt::format(R"([calibration]
scene = "{}"
max_evaluations = 12
xtol = 0.002
refine = "space_mapping"
threads = 1

{}
{}
{}
[[fidelity]]
name = "coarse"
set = {{ "test.axial_strain_rate" = "3000 1/s" }}
max_evaluations = 40
)",
                                   kScene, kTwinParameters, twin_target("youngs_Pa", truth["test"]["youngs_Pa"].get<double>()),
                                   twin_target("peak_Pa", truth["test"]["peak_Pa"].get<double>())));
  porelab_test::SpawnOptions o;
  o.timeout_s = 300;
  const porelab_test::Outcome run =
      porelab_test::spawn({CALIBRATE_EXE, "run", (d / "sm.toml").string(), "--out", (d / "out").string(), "--no-plots"}, d, o);
  ASSERT_EQ(run.code, 0) << run.err;
  const json r = read_json(d / "out" / "report.json");
  ASSERT_EQ(r["levels"].size(), 2u);
  const json& full = r["levels"][1];
  EXPECT_EQ(full["method"], "space_mapping");
  EXPECT_EQ(full["nlopt_status"].back(), "SPACE_MAPPING_XTOL_REACHED");
  EXPECT_LE(full["own_evaluations"].get<long>(), 6);
  EXPECT_EQ(full["distinct_runs"].get<long>(), full["own_evaluations"].get<long>());
  EXPECT_GT(full["surrogate_evaluations"].get<long>(), 0);
  const double coarse_e = r["levels"][0]["optimum"]["bonds.youngs"].get<double>();
  EXPECT_GT(std::abs(coarse_e / 4e9 - 1), 0.05) << "the coarse level should be biased for the test to mean anything";
  EXPECT_NEAR(r["optimum"]["bonds.youngs"].get<double>() / 4e9, 1.0, 0.02);
  EXPECT_NEAR(r["optimum"]["bonds.tensile_strength"].get<double>() / 20e6, 1.0, 0.02);
  // the trajectory marks the coarse runs of space mapping as phase 3 at the coarse level
  const std::string traj = porelab_test::read_file(d / "out" / "trajectory.csv");
  EXPECT_NE(traj.find(",0,0,3,"), std::string::npos);
}

// The twin: the model's own curve and peak at E_b = 4 GPa, sigma_c = 20 MPa; the calibration starts
// at 6 GPa and 30 MPa.  Killed once three runs are complete and a fourth has a checkpoint, then
// run to the end (that run continued from its checkpoint), then run once more.
TEST(Twin, RecoversBondModulusAndStrengthAndResumesAfterAKill) {
  const fs::path d = porelab_test::scratch_dir("twin");
  const double e_true = 4e9, s_true = 20e6;
  ASSERT_NO_FATAL_FAILURE(run_truth(d));
  // the lab data: 20 points of the truth's q - axial strain curve up to its peak, and the peak (the
  // curve past the peak follows the order in which bonds break, too rough a function of the
  // parameters for a local search)
  const json truth = read_json(d / "truth" / "summary.json");
  const double peak = truth["test"]["peak_Pa"].get<double>();
  {
    const porelab::h5::File h5 = porelab::h5::File::open(d / "truth" / "run.h5");
    const auto ea = h5.group("series").read<double>("axial_strain_1"), q = h5.group("series").read<double>("deviatoric_stress_Pa");
    std::vector<double> ex, ey;
    for (size_t i = 0; i < ea.size(); ++i)
      if (ex.empty() || ea[i] > ex.back()) {
        ex.push_back(ea[i]);
        ey.push_back(q[i]);
      }
    const size_t at_peak = static_cast<size_t>(std::max_element(ey.begin(), ey.end()) - ey.begin());
    std::string csv = "# the twin's own curve\naxial_strain_percent,deviatoric_stress_MPa\n";
    for (int k = 1; k <= 20; ++k) {
      const double x = ex[at_peak] * k / 20.0;
      csv += fmt::format("{},{}\n", 100 * x, calibrate::envelope_at(ex, ey, x) / 1e6);
    }
    write(d / "curve.csv", csv);
  }
  write(d / "twin.toml", fmt::format(R"([calibration]
name = "twin"
scene = "{}"
algorithm = "bobyqa"
max_evaluations = 40
xtol = 1e-4
initial_step = 0.1
jobs = 2
threads = 1

{}
[[curve]]
test = "0.69 MPa"
file = "curve.csv"
x = "axial_strain_percent"
y = "deviatoric_stress_MPa"
uncertainty = 0.02

{})",
                                     kScene, kTwinParameters, twin_target("peak_Pa", peak)));
  // a checkpoint every 50 ms of a run's wall time, so that the run a kill cuts short has one
  const std::vector<std::string> argv{CALIBRATE_EXE, "run", (d / "twin.toml").string(), "--out", (d / "out").string(), "--no-plots",
                                      "--checkpoint-interval", "0.05"};
  // killed as soon as three lab runs are complete and the next one has written a checkpoint,
  // whatever the machine's speed, so that the rerun has finished runs to reuse and one to continue
  const auto runs_with = [&](const std::string& status, bool checkpoint) {
    long n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d / "out" / "runs", ec)) {
      try {
        std::ifstream in(e.path() / "summary.json");
        n += in && json::parse(in).value("status", "") == status && (!checkpoint || fs::exists(e.path() / "checkpoint.h5"));
      } catch (const std::exception&) {  // a summary being written
      }
    }
    return n;
  };
  porelab_test::SpawnOptions killed;
  killed.kill_when = [&] { return runs_with("completed", false) >= 3 && runs_with("running", true) >= 1; };
  killed.timeout_s = 120;
  const porelab_test::Outcome first = porelab_test::spawn(argv, d, killed);
  ASSERT_TRUE(first.killed) << "the calibration ended before the kill: " << first.err;
  long finished_before = 0;
  for (const auto& e : fs::directory_iterator(d / "out" / "runs")) {
    try {  // the run the kill cut short may have no readable run.h5
      const std::string scene = porelab::h5::File::open(e.path() / "run.h5").string_attribute("scene");
      finished_before += upscale::sweep::completed_run(e.path(), porelab::sha256_hex(scene));
    } catch (const std::exception&) {
    }
  }
  ASSERT_GE(finished_before, 3) << "too few runs before the kill to test the reuse";

  porelab_test::SpawnOptions to_end;
  to_end.timeout_s = 300;
  const porelab_test::Outcome second = porelab_test::spawn(argv, d, to_end);
  ASSERT_EQ(second.code, 0) << second.err;
  const json r2 = read_json(d / "out" / "report.json");
  ASSERT_EQ(r2["status"], "completed");
  const long evaluations = r2["evaluations"].get<long>(), made = r2["runs_made"].get<long>();
  // the rerun replays the evaluations before the kill from the store, and continues the run the
  // kill cut short from its checkpoint
  EXPECT_LE(made, evaluations - finished_before + 1);
  long continued = 0;
  for (const auto& e : fs::directory_iterator(d / "out" / "runs")) continued += read_json(e.path() / "summary.json").contains("continued_from_step");
  EXPECT_GE(continued, 1) << "no run went on from the checkpoint of the one the kill cut short";
  const double e = r2["optimum"]["bonds.youngs"].get<double>(), s = r2["optimum"]["bonds.tensile_strength"].get<double>();
  EXPECT_NEAR(e / e_true, 1.0, 0.02) << "E_b " << e;
  EXPECT_NEAR(s / s_true, 1.0, 0.02) << "sigma_c " << s;
  EXPECT_LE(evaluations, 45);  // 40 search evaluations at most, then 4 for the Jacobian
  const json& q = r2["jacobian"]["parameters"];
  ASSERT_TRUE(q.is_array()) << r2["jacobian"].dump();
  EXPECT_LE(q[0]["lower_95"].get<double>(), e_true);
  EXPECT_GE(q[0]["upper_95"].get<double>(), e_true);
  EXPECT_LE(q[1]["lower_95"].get<double>(), s_true);
  EXPECT_GE(q[1]["upper_95"].get<double>(), s_true);
  EXPECT_TRUE(fs::exists(d / "out" / "best.toml"));
  EXPECT_NE(porelab_test::read_file(d / "out" / "best.toml").find("[bonds]\nyoungs = "), std::string::npos);

  // the search's first step is initial_step of each parameter's log range: BOBYQA's first points
  // after the start move one parameter each by that much
  {
    std::ifstream in(d / "out" / "trajectory.csv");
    std::string line;
    std::getline(in, line);
    std::vector<std::array<double, 2>> u;  // the first five evaluations in the unit box
    while (u.size() < 5 && std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
      u.push_back({std::log(v.at(4) / 1e9) / std::log(16.0), std::log(v.at(5) / 5e6) / std::log(16.0)});
    }
    ASSERT_EQ(u.size(), 5u);
    double largest = 0;
    for (size_t i = 1; i < u.size(); ++i)
      for (int k = 0; k < 2; ++k) largest = std::max(largest, std::abs(u[i][k] - u[0][k]));
    EXPECT_NEAR(largest, 0.1, 1e-6);
  }

  // once more: every run comes from the store, the same optimum to the last bit
  const porelab_test::Outcome third = porelab_test::spawn(argv, d, to_end);
  ASSERT_EQ(third.code, 0) << third.err;
  const json r3 = read_json(d / "out" / "report.json");
  EXPECT_EQ(r3["runs_made"].get<long>(), 0);
  EXPECT_EQ(r3["optimum"], r2["optimum"]);
  EXPECT_EQ(r3["objective"], r2["objective"]);

  // single fidelity: with a coarse level in the file, --from full skips it and starts the full
  // level from the parameters' start values (its first evaluation is the twin's first, replayed
  // from the store); --max-evaluations overrides the file's budget
  std::string levels = porelab::read_text_file(d / "twin.toml", "calibration");
  levels.replace(levels.find("algorithm = \"bobyqa\""), 20, "algorithm = \"bobyqa\"\nrefine = \"space_mapping\"");  // not without the coarse level
  levels += "\n[[fidelity]]\nname = \"coarse\"\nset = { \"test.axial_strain_rate\" = \"2000 1/s\" }\nmax_evaluations = 5\n";
  write(d / "levels.toml", levels);
  const porelab_test::Outcome single = porelab_test::spawn(
      {CALIBRATE_EXE, "run", (d / "levels.toml").string(), "--out", (d / "single").string(), "--cache", (d / "out" / "runs").string(), "--from", "full",
       "--max-evaluations", "1", "--no-plots"},
      d, to_end);
  ASSERT_EQ(single.code, 0) << single.err;
  const json rs = read_json(d / "single" / "report.json");
  EXPECT_EQ(rs["first_level"], "full");
  EXPECT_EQ(rs["command_line"]["max_evaluations"], 1);
  ASSERT_EQ(rs["levels"].size(), 1u);
  EXPECT_EQ(rs["levels"][0]["name"], "full");
  EXPECT_EQ(rs["levels"][0]["method"], "local");
  EXPECT_EQ(rs["levels"][0]["evaluations"].get<long>(), 1);
  EXPECT_EQ(rs["levels"][0]["runs"].get<long>(), 0) << "the start's run is the twin's";
  EXPECT_EQ(rs["levels"][0]["optimum"]["bonds.youngs"].get<double>(), 6e9);
  EXPECT_EQ(rs["levels"][0]["optimum"]["bonds.tensile_strength"].get<double>(), 30e6);

  // calibrate compare: a row per calibration, its evaluations at the last level and the coarser ones
  const std::string table = calibrate::compare_reports({d / "out", d / "single"});
  EXPECT_NE(table.find(fmt::format("| {} | completed | full | {} / 0 |", (d / "out").string(), evaluations - 4)), std::string::npos) << table;
  EXPECT_NE(table.find(fmt::format("| {} | completed | full | 1 / 0 | 1 / 0 / 4 |", (d / "single").string())), std::string::npos) << table;
  EXPECT_THROW(calibrate::compare_reports({d}), porelab::Error);
}

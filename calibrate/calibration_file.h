// Calibration files of `calibrate run` (TOML): which lab runs, which scene keys are free, which
// data they are fitted to, how, and on what budget.
//
//   [calibration]
//   name = "entrada at 0.69 MPa"        # default: the file's stem
//   scene = "../scenes/triaxial_entrada.toml"   # base scene of every test (relative to this file)
//   algorithm = "bobyqa"   # bobyqa | sbplx | cobyla | neldermead | praxis (local); direct_l | crs2 |
//                          # esch | isres (global, they ignore the start); or an NLopt LN_/GN_ name
//   starts = 1             # local runs from the [[parameter]] start, then from a seeded Latin
//                          # hypercube of the box (multi-start; the budget is shared)
//   seed = 1               # of the multi-start points and the stochastic global algorithms
//   max_evaluations = 60   # of the last (full) level, over all its starts
//   xtol = 1e-3            # stop when a step moves every parameter by less than this fraction of
//                          # its range (of its log range on a log scale)
//   initial_step = 0.1     # the local search's first step, as that fraction (at most half the room
//                          # to the nearer bound)
//   ftol_abs = 0           # stop when the objective changes by less than this
//   stop_objective = 0     # stop once the objective is at or below this
//   refine = "local"       # how the full level refines the coarse optimum: local (the algorithm,
//                          # started there) | space_mapping (needs a [[fidelity]]: at each full
//                          # evaluation x_k the coarse model's residuals are corrected by the
//                          # difference r_full(x_k) - r_coarse(x_k), the corrected coarse model is
//                          # minimised (BOBYQA, the coarse level's budget) to x_k+1, until a step
//                          # moves less than xtol or max_evaluations full evaluations are spent)
//   jacobian_step = 0.05   # relative change of each parameter for the residual Jacobian at the
//                          # optimum (central differences): sensitivities and intervals
//   jobs = 2               # lab runs at once;  threads = 0: engine threads per run (0: cores / jobs)
//
//   [set]                  # fixed scene keys of every test, "section.key" = TOML value
//   "bonds.lambda" = 0.8
//
//   [[parameter]]          # a free scene key
//   key = "bonds.youngs"
//   lower = "1 GPa"        # bounds (and start) with units, or plain SI numbers (then dimensionless
//   upper = "20 GPa"       # in the report's column names)
//   start = "4 GPa"        # default: the middle of the range (geometric on a log scale)
//   scale = "log"          # linear (default) | log (needs lower > 0)
//
//   [[test]]               # one lab run per evaluation
//   name = "0.69 MPa"
//   set = { "test.confining_stress" = "0.69 MPa" }   # this test's scene keys
//   scene = "other.toml"   # default: [calibration] scene
//   role = "fit"           # fit (in the objective) | predict (held out: run once at the optimum)
//
//   [[target]]             # a scalar of the run's summary.json "test" block against a value
//   test = "0.69 MPa"
//   quantity = "youngs_Pa" # the summary key; its unit is its suffix (dimensionless without one)
//   value = "6.5 GPa"      # or: file = "../labs/x.csv", column = "youngs_dem_GPa",
//                          #     row = { confining_stress_MPa = 0.69 }   (the row whose value matches)
//   uncertainty = 0.05     # relative standard uncertainty: the residual is (sim - value) / (u |value|)
//   weight = 1
//
//   [[curve]]              # a lab curve against the run's series.csv, on the lab's abscissa
//   test = "0.69 MPa"
//   file = "../labs/curve.csv"
//   x = "axial_strain_percent"   # lab columns (units in the header)
//   y = "deviatoric_stress_MPa"
//   series_x = "axial_strain_1"  # run columns; default: the lab column's quantity with its SI unit
//   series_y = "deviatoric_stress_Pa"
//   uncertainty = 0.05     # relative to the lab curve's largest |y|; residual per lab point
//   weight = 1             # the curve's weight, shared by its points
//
//   [[fidelity]]           # multi-fidelity: coarse levels first, explored before the full level (the
//   name = "reduced"       # tests as given), each starting at the optimum of the one before
//   scene = "triaxial_small.toml"   # this level's base scene for every test (default: the test's own)
//   set = { "test.axial_strain_rate" = "100 1/s" }   # and/or scene keys of every test at this level
//   max_evaluations = 40
//   initial_step = 0.1     # this level's first step (default: [calibration] initial_step); a finer
//                          # level, starting at the coarse optimum, can take a smaller one
//
// Each [[test]]'s scene text is its base scene (or its level's) with [set], then the test's own
// set, then (per level) the fidelity's set, then the parameters.  Checks, each a porelab::Error naming the file,
// the line and the key: unknown keys and sections, a missing or unknown value, bounds inverted or
// equal, a start outside them, log scale with lower <= 0, a parameter given twice or also fixed,
// an unknown algorithm, a global algorithm with several starts, test names missing or twice, a
// target or curve naming no test, no fit test, no data on a fit test, a lab file without units in
// its header or without the row or column named, dimensions that do not match, and (check_scenes)
// any scene that refuses a parameter's bounds or start, or its keys.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "porelab/units.h"

namespace calibrate {

struct SceneSet {
  std::string key, toml;  // "section.key", the TOML value as written
  size_t line = 0;
};

struct Parameter {
  std::string key;  // the scene's "section.key"
  size_t line = 0;
  double lower = 0, upper = 0, start = 0;  // SI
  bool log = false;
  porelab::Dimension dimension;  // of the bounds (dimensionless for plain numbers)
  std::string column;            // the report's column name, e.g. "bonds_youngs_Pa"
  std::string unit;              // for the report ("Pa", "1")

  // [0, 1] over the range (linear or logarithmic) and back
  double to_unit(double x) const;
  double from_unit(double u) const;
};

struct Test {
  std::string name;
  size_t line = 0;
  std::filesystem::path scene_path;
  std::string text;  // the base scene with [set] and the test's own set
  std::vector<SceneSet> set;
  std::vector<std::string> level_text;             // the same per level (a level may name its own scene)
  std::vector<std::filesystem::path> level_path;
  bool predict = false;
};

struct Target {
  size_t test = 0, line = 0;
  std::string quantity;  // key of summary.json "test"
  porelab::Dimension dimension;
  double value = 0, uncertainty = 0.05, weight = 1;
  std::string source;  // "value" or "FILE row N column C"
};

struct Curve {
  size_t test = 0, line = 0;
  std::string lab_x, lab_y, series_x, series_y;
  std::vector<double> x, y;  // SI, the lab's rows in order
  double uncertainty = 0.05, weight = 1;
  std::string source;  // the lab file
};

struct Fidelity {
  std::string name;
  size_t line = 0;
  std::filesystem::path scene_path;  // empty: each test's own scene
  std::vector<SceneSet> set;
  long max_evaluations = 0;
  double initial_step = 0.1;  // read with [calibration] initial_step as its default
};

struct CalibrationOptions {
  std::string algorithm = "LN_BOBYQA";  // NLopt name
  long starts = 1, seed = 1, max_evaluations = 60;
  double xtol = 1e-3, initial_step = 0.1, ftol_abs = 0, stop_objective = 0, jacobian_step = 0.05;
  long jobs = 1, threads = 0;
  std::string refine = "local";  // local | space_mapping
};

struct CalibrationFile {
  std::filesystem::path path;
  std::string text, name;
  CalibrationOptions options;
  std::vector<SceneSet> fixed;  // [set]
  std::vector<Parameter> parameters;
  std::vector<Test> tests;
  std::vector<Target> targets;
  std::vector<Curve> curves;
  std::vector<Fidelity> fidelities;  // coarse levels; the full level is fidelities.size()

  size_t levels() const { return fidelities.size() + 1; }
  std::string level_name(size_t level) const { return level < fidelities.size() ? fidelities[level].name : "full"; }
  // The scene text of a test at a level with the parameters at x (SI).
  std::string scene_text(size_t test, size_t level, const std::vector<double>& x) const;
  std::vector<double> starts() const;  // every parameter's start
  const std::filesystem::path& scene_path(size_t test, size_t level) const { return tests[test].level_path.at(level); }
};

// A parameter value as the TOML text written into a scene (SI, shortest round trip, always a float).
std::string toml_number(double x);

CalibrationFile read_calibration(const std::filesystem::path& path);

// Loads every test's scene (each level) with the parameters at their starts, and the first test's
// full-level scene with each parameter at its lower and its upper bound, into a throwaway
// simulation; a refusal names the calibration file, the line and key it is about and the scene's
// own message.
void check_scenes(const CalibrationFile& c);

}  // namespace calibrate

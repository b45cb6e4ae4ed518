// Running a calibration (calibration_file.h): NLopt over the free scene keys, each evaluation a
// set of lab runs (one per fit test) through the run store (run_store.h), level by level
// (multi-fidelity), then the residual Jacobian at the optimum, the held-out predictions and the
// report.
//
// DIR layout:
//   DIR/runs/<hash>/        every lab run, by scene SHA-256 (a restart reuses every finished one;
//                           `cache` may point elsewhere to share runs between calibrations)
//   DIR/trajectory.csv      one row per evaluation: evaluation_1, level_1, start_1 (the start of a
//                           multi-start; space mapping: its iteration), phase_1
//                           (0 search, 1 Jacobian, 2 prediction, 3 a coarse run of space mapping),
//                           the parameters (SI, the unit in the name), objective_1, new_runs_1,
//                           failed_runs_1, wall_s, then each target's simulated value
//                           (target_N_<quantity>) and each curve's RMS misfit (curve_N_rms_1)
//   DIR/best.toml           the optimum as a scene fragment ready to paste, with its intervals
//   DIR/sensitivity.csv     d ln s_i / d ln theta_j at the optimum, per target / curve and parameter
//   DIR/report.json, report.md   levels (evaluations, runs, wall time, optimum, how far the levels'
//                           optima differ), the optimum with 95% intervals (Gauss-Newton
//                           covariance (J^T J)^-1 of the residual Jacobian J; the residuals are
//                           scaled by the stated uncertainties), correlations (|rho| > 0.9
//                           flagged), the fit at the optimum and the blind predictions
//   DIR/runs_at_optimum.json  the run directory of each test at the optimum (for plots)
// An evaluation whose run fails (unstable, a test that cannot go on) scores kFailedObjective and
// is marked in the trajectory; the search goes on.  Ctrl-C (SIGINT/SIGTERM): the runs stop, the
// report is written from what was done with status "interrupted"; rerunning the same command
// replays every finished run from the store and goes on.  The search is deterministic (same file,
// same runs, same optimum).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "calibration_file.h"

namespace calibrate {

inline constexpr double kFailedObjective = 1e12;
inline constexpr double kFlagCorrelation = 0.9;

struct RunCalibrationOptions {
  std::filesystem::path out;
  std::filesystem::path cache;  // empty: DIR/runs
  long jobs = 0, threads = -1;  // overrides of [calibration] jobs / threads (0 / -1: the file's)
  bool overwrite = false;       // use a DIR that holds other files
  bool progress = false;        // a line per evaluation on stderr
  std::string level;            // stop after this level (its optimum gets the Jacobian and the
                                // predictions); empty: every level up to the full one
  std::string from;             // start at this level, from the parameters' start values (the
                                // coarser levels skipped, and with them space mapping: a
                                // single-fidelity run); empty: the coarsest
  long max_evaluations = 0;     // override of [calibration] max_evaluations (the full level's budget; 0: the file's)
  double initial_step = 0;      // override of [calibration] initial_step (the full level's first step; 0: the file's)
  double checkpoint_interval_s = 0;  // wall time between a lab run's checkpoints (0: the run store's, 300 s)
};

struct CalibrationOutcome {
  std::string status;  // completed | interrupted
  nlohmann::json report;
};

CalibrationOutcome run_calibration(const CalibrationFile& c, const RunCalibrationOptions& options);

// `calibrate compare DIR...`: one Markdown row per calibration output directory (its report.json):
// the levels run and the last one's method, the search evaluations, distinct lab runs and
// particle-steps at the last level and at the coarser ones (space mapping's corrected-coarse
// searches included), the Jacobian's and predictions' runs, the lab-run time, the objective and
// the optimum.  A directory without a readable report.json is an Error naming it.
std::string compare_reports(const std::vector<std::filesystem::path>& dirs);

}  // namespace calibrate

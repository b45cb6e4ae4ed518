// The misfit of lab runs against the calibration's data, as a residual vector r (objective
// sum r_i^2, a chi-square when the uncertainties are standard ones):
//   target:  r = sqrt(w) (s - d) / (u |d|), s the run's summary.json test.<quantity>;
//   curve:   per lab point (x_i, y_i), r_i = sqrt(w / n) (s(x_i) - y_i) / (u max|y|), s(x) the run's
//            series y linearly interpolated on its x (its rising envelope: rows where x exceeds
//            every earlier x, so a consolidation stage at x = 0 counts once); beyond the run's last
//            x the last value is taken (a run that ends early is penalised, not ignored).
// The series come from run.h5 (series/<column>); a missing quantity or column is an Error naming
// the run directory and what it has.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "calibration_file.h"

namespace calibrate {

struct TestMisfit {
  std::vector<double> residuals;  // the test's targets (file order), then its curves' points
  std::vector<double> simulated;  // per target: s; per curve: the mean of s(x_i) over the lab points
  std::vector<double> data;       // per target: d; per curve: the mean of y_i
  std::vector<double> misfit;     // per target: (s - d) / |d|; per curve: the RMS of (s(x_i) - y_i) / max|y|
  std::vector<std::string> labels;  // per entry: "youngs_Pa" or "curve deviatoric_stress_MPa"
  double run_wall_s = 0;            // the run's own wall time (its summary), also when it came from the store
  double run_particle_steps = 0;    // its particles x steps (the summary's): a cost that no machine changes
};

// The misfit of test `k`'s data against the completed run in `dir`.
TestMisfit test_misfit(const CalibrationFile& c, size_t k, const std::filesystem::path& dir);
// Number of residuals test k contributes.
size_t residual_count(const CalibrationFile& c, size_t k);

// A series y(x) (rising envelope) at x, linearly interpolated, the last value beyond the end, the
// first before the start.
double envelope_at(const std::vector<double>& xs, const std::vector<double>& ys, double x);

}  // namespace calibrate

// The one thin wrapper over NLopt used by calibration: minimise f(x) over box bounds with a named
// NLopt algorithm and stopping tolerances.  NLopt failures become calibrate::OptimizerError with
// the algorithm and NLopt's own message; a roundoff-limited or max-evaluations stop is a result,
// not an error, and is reported in Result::status.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace calibrate {

class OptimizerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MinimizeOptions {
  std::string algorithm = "LN_BOBYQA";  // any NLopt name, e.g. LN_NELDERMEAD, GN_DIRECT_L
  std::vector<double> lower, upper;     // box bounds (empty: unbounded)
  double xtol_rel = 1e-8;
  double ftol_rel = 0.0;
  int max_evaluations = 10000;
};

struct MinimizeResult {
  std::vector<double> x;
  double value = 0.0;
  int evaluations = 0;
  std::string status;  // NLopt result code name
};

// f(x) may throw; the exception is passed through unchanged.
MinimizeResult minimize(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                        const MinimizeOptions& options);

}  // namespace calibrate

// The one thin wrapper over NLopt used by calibration: minimise f(x) over box bounds with a named
// derivative-free NLopt algorithm and its stopping rules.
//   Algorithms: any NLopt name without gradients (LN_*, GN_*), or the short names bobyqa, sbplx,
//   cobyla, neldermead, praxis (local) and direct_l, crs2, esch, isres (global; they need finite
//   bounds).  Gradient-based ones (LD_*, GD_*) are refused: a lab run has no gradient.
//   Stochastic algorithms (CRS2, ESCH, ISRES) draw from NLopt's generator seeded with `seed`, so a
//   minimisation is repeatable.
// NLopt failures become calibrate::OptimizerError with the algorithm and NLopt's own message; a
// roundoff-limited, max-evaluations or stop-value end is a result, reported in Result::status.
// An exception thrown by f stops NLopt (force_stop) and is rethrown unchanged.
#pragma once
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace calibrate {

class OptimizerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The NLopt name of an algorithm ("bobyqa" -> "LN_BOBYQA"); throws OptimizerError listing the
// accepted names when it is unknown or needs gradients.
std::string nlopt_algorithm_name(const std::string& name);
// Whether it is a global algorithm (GN_*: needs finite bounds, ignores the start point).
bool is_global_algorithm(const std::string& nlopt_name);
// The accepted short names, for messages.
std::string known_algorithms();

struct MinimizeOptions {
  std::string algorithm = "LN_BOBYQA";  // a name nlopt_algorithm_name accepts
  std::vector<double> lower, upper;     // box bounds (empty: unbounded)
  std::vector<double> initial_step;     // per variable (empty: NLopt's choice)
  double xtol_rel = 1e-8;
  double xtol_abs = 0.0;                // on every variable
  double ftol_rel = 0.0;
  double ftol_abs = 0.0;
  double stop_value = -std::numeric_limits<double>::infinity();  // stop once f <= this
  int max_evaluations = 10000;
  unsigned long seed = 1;
};

struct MinimizeResult {
  std::vector<double> x;   // the best point NLopt reports
  double value = 0.0;
  int evaluations = 0;
  std::string status;  // NLopt result code name
};

// f(x) may throw; the exception is passed through unchanged.
MinimizeResult minimize(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                        const MinimizeOptions& options);

}  // namespace calibrate

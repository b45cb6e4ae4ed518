// NLopt smoke test: BOBYQA and Nelder-Mead find the minimum (1, 1) of the Rosenbrock function
// f = (1-x)^2 + 100 (y-x^2)^2 to 1e-5; an unknown algorithm name is a clear error.
#include <gtest/gtest.h>

#include "minimize.h"

namespace {
double rosenbrock(const std::vector<double>& x) {
  return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
}
}  // namespace

TEST(NloptSmoke, Rosenbrock) {
  for (const char* alg : {"LN_BOBYQA", "LN_NELDERMEAD"}) {
    calibrate::MinimizeOptions o;
    o.algorithm = alg;
    o.lower = {-2, -2};
    o.upper = {2, 2};
    o.xtol_rel = 1e-10;
    const auto r = calibrate::minimize(rosenbrock, {-1.2, 1.0}, o);
    EXPECT_NEAR(r.x[0], 1.0, 1e-5) << alg;
    EXPECT_NEAR(r.x[1], 1.0, 1e-5) << alg;
    EXPECT_GT(r.evaluations, 10) << alg;
  }
}

TEST(NloptSmoke, UnknownAlgorithm) {
  calibrate::MinimizeOptions o;
  o.algorithm = "LN_NO_SUCH";
  EXPECT_THROW(calibrate::minimize(rosenbrock, {0, 0}, o), calibrate::OptimizerError);
}

// SUNDIALS smoke test: CVODE (BDF + dense Newton) on y' = -k y, y(0) = 1 against y = exp(-k t)
// (weighted global error |err| / (rtol |y| + atol) < 100: CVODE controls the local error, the
// global one accumulates over ~100 steps; cf. SUNDIALS' check_ans), and a failing
// right-hand side surfacing as an error that names the call and the time.
#include <gtest/gtest.h>

#include <cmath>

#include "cvode.h"

TEST(CvodeSmoke, ExponentialDecay) {
  const double k = 3.0, rtol = 1e-8, atol = 1e-12;
  reservoir::Cvode solver([&](double, const double* y, double* ydot) { ydot[0] = -k * y[0]; return 0; }, {1.0}, 0.0, rtol,
                          atol);
  for (double t : {0.1, 0.5, 1.0, 2.0}) {
    const double y = solver.advance(t)[0];
    const double exact = std::exp(-k * t);
    EXPECT_LT(std::abs(y - exact) / (rtol * exact + atol), 100.0) << "t = " << t;
  }
  EXPECT_GT(solver.stats().steps, 0);
  EXPECT_GT(solver.stats().newton_iters, 0);
}

TEST(CvodeSmoke, FailingRhsIsAnError) {
  reservoir::Cvode solver([](double t, const double*, double* ydot) { ydot[0] = 1.0; return t > 0.5 ? -1 : 0; }, {0.0}, 0.0,
                          1e-6, 1e-9);
  try {
    solver.advance(1.0);
    FAIL() << "expected a SolverError";
  } catch (const reservoir::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("CVode failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at t ="), std::string::npos) << e.what();
  }
}

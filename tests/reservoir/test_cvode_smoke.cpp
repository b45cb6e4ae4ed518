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

// Banded Jacobian with a user function and root finding on the 1-D heat equation
// u_t = u_xx on (0, 1), u = 0 at both ends, u(x, 0) = sin(pi x): u = exp(-pi^2 t) sin(pi x) up to
// the O(h^2) discretisation (the semi-discrete decay rate is (4/h^2) sin^2(pi h/2)); the root of
// u(1/2) - 1/2 is at t = ln 2 / that rate.
TEST(CvodeSmoke, BandedJacobianAndRoot) {
  const int n = 49;
  const double h = 1.0 / (n + 1), pi = 3.14159265358979323846;
  std::vector<double> u0(n);
  for (int i = 0; i < n; ++i) u0[i] = std::sin(pi * (i + 1) * h);
  reservoir::CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = {1e-14};
  o.lower_bandwidth = o.upper_bandwidth = 1;
  auto rhs = [&](double, const double* u, double* du) {
    for (int i = 0; i < n; ++i) du[i] = ((i > 0 ? u[i - 1] : 0) - 2 * u[i] + (i + 1 < n ? u[i + 1] : 0)) / (h * h);
    return 0;
  };
  reservoir::Cvode solver(rhs, u0, 0.0, o);
  solver.set_band_jacobian([&](double, const double*, const reservoir::Cvode::BandSetter& set) {
    for (int i = 0; i < n; ++i) {
      set(i, i, -2 / (h * h));
      if (i > 0) set(i, i - 1, 1 / (h * h));
      if (i + 1 < n) set(i, i + 1, 1 / (h * h));
    }
    return 0;
  });
  solver.set_roots(1, [&](double, const double* u, double* g) { g[0] = u[n / 2] - 0.5; return 0; });
  const double rate = 4 / (h * h) * std::pow(std::sin(pi * h / 2), 2);
  solver.advance(1.0);
  ASSERT_TRUE(solver.root_found());
  EXPECT_NEAR(solver.time(), std::log(2.0) / rate, 1e-8);
  solver.reinit(solver.time(), std::vector<double>(u0.size(), 0.0));  // restart from zero: stays zero
  const auto& y = solver.advance(0.2);
  EXPECT_FALSE(solver.root_found());
  EXPECT_EQ(y[n / 2], 0.0);
  EXPECT_GT(solver.stats().jac_evals, 0);
  EXPECT_EQ(solver.stats().jac_rhs_evals, 0) << "the user Jacobian replaces difference quotients";
}

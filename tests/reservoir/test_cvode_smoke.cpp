// SUNDIALS smoke test: CVODE (BDF + dense Newton) on y' = -k y, y(0) = 1 against y = exp(-k t)
// (weighted global error |err| / (rtol |y| + atol) < 100: CVODE controls the local error, the
// global one accumulates over ~100 steps; cf. SUNDIALS' check_ans), and a failing
// right-hand side surfacing as an error that names the call and the time; the band LU of the
// Newton systems against SUNDIALS' own.
#include <gtest/gtest.h>

#include <sundials/sundials_band.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "band_lu.h"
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

// The band LU that solves CVODE's Newton systems (band_lu.h) against SUNDIALS' own band LU
// (SUNDlsMat_bandGBTRF/GBTRS, the algorithm SUNLinSol_Band runs) on the same storage, and by the
// residual |A x - b| computed from the matrix entries: random band matrices, including weak
// diagonals (row interchanges on most columns) and bandwidths clipped by a small n.
TEST(BandLu, AgreesWithSundialsBandSolverAndSolves) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  SUNContext ctx = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  struct Case {
    sunindextype n, mu, ml;
    double diagonal;
  };
  for (const Case c : {Case{2004, 2, 3, 10.0}, Case{2004, 2, 3, 0.01}, Case{50, 5, 1, 0.0}, Case{4, 3, 3, 0.5}, Case{1, 0, 0, 2.0}}) {
    SUNMatrix a = SUNBandMatrix(c.n, c.mu, c.ml, ctx), b = SUNBandMatrix(c.n, c.mu, c.ml, ctx);
    std::vector<std::vector<double>> dense(static_cast<size_t>(c.n), std::vector<double>(static_cast<size_t>(c.n), 0.0));
    for (sunindextype j = 0; j < c.n; ++j)
      for (sunindextype i = std::max<sunindextype>(0, j - c.mu); i <= std::min(c.n - 1, j + c.ml); ++i) {
        const double v = i == j ? c.diagonal + 0.1 * u(rng) : u(rng);
        SM_ELEMENT_B(a, i, j) = SM_ELEMENT_B(b, i, j) = v;
        dense[static_cast<size_t>(i)][static_cast<size_t>(j)] = v;
      }
    std::vector<double> rhs(static_cast<size_t>(c.n));
    for (double& r : rhs) r = u(rng);
    std::vector<std::int64_t> ours(static_cast<size_t>(c.n));
    std::vector<sunindextype> theirs(static_cast<size_t>(c.n));
    ASSERT_EQ(reservoir::band_lu_factor(SM_COLS_B(a), c.n, c.mu, c.ml, SM_SUBAND_B(a), ours.data()), 0) << "n " << c.n;
    ASSERT_EQ(SUNDlsMat_bandGBTRF(SM_COLS_B(b), c.n, c.mu, c.ml, SM_SUBAND_B(b), theirs.data()), 0);
    std::vector<double> x = rhs, y = rhs;
    reservoir::band_lu_solve(SM_COLS_B(a), c.n, c.ml, SM_SUBAND_B(a), ours.data(), x.data());
    SUNDlsMat_bandGBTRS(SM_COLS_B(b), c.n, SM_SUBAND_B(b), c.ml, theirs.data(), y.data());
    long interchanges = 0;
    double worst_residual = 0, worst_difference = 0, scale = 0;
    for (sunindextype i = 0; i < c.n; ++i) {
      const auto k = static_cast<size_t>(i);
      EXPECT_EQ(ours[k], theirs[k]) << "pivot of column " << i << ", n " << c.n;
      interchanges += ours[k] != i;
      double r = -rhs[k];
      for (size_t j = 0; j < dense.size(); ++j) r += dense[k][j] * x[j];
      worst_residual = std::max(worst_residual, std::abs(r));
      worst_difference = std::max(worst_difference, std::abs(x[k] - y[k]));
      scale = std::max(scale, std::abs(y[k]));
    }
    EXPECT_LT(worst_residual, 1e-12 * std::max(1.0, scale)) << "n " << c.n << " diagonal " << c.diagonal;
    EXPECT_LE(worst_difference, 1e-13 * scale) << "n " << c.n << " diagonal " << c.diagonal;
    if (c.diagonal < 0.1 && c.n > 10) {
      EXPECT_GT(interchanges, c.n / 4) << "the weak-diagonal case must pivot";
    }
    SUNMatDestroy(a);
    SUNMatDestroy(b);
  }
  // an exactly singular column: reported as its 1-based index
  SUNMatrix s = SUNBandMatrix(3, 1, 1, ctx);
  SM_ELEMENT_B(s, 0, 0) = 1;
  SM_ELEMENT_B(s, 2, 2) = 1;  // column 1 all zero
  std::vector<std::int64_t> p(3);
  EXPECT_EQ(reservoir::band_lu_factor(SM_COLS_B(s), 3, 1, 1, SM_SUBAND_B(s), p.data()), 2);
  SUNMatDestroy(s);
  SUNContext_Free(&ctx);
}

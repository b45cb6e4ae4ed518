// Constant-property depletion against exact solutions (reservoir/verification.h):
//  - linear, BHP at x = 0, closed at L: the Fourier/erfc series (Carslaw & Jaeger sec. 3.3), within 0.5%;
//  - radial, constant rate: Theis's line source, p_i - p = q mu/(4 pi k h) E1(r^2/(4 eta t)), within 0.5%;
//    injection at the same rate: p - p_i against the same, within 0.5%;
//  - the observed spatial order of the linear case, log2(e_N / e_2N), is 2 (finite-volume, centred
//    fluxes), checked in [1.8, 2.2] with CVODE tolerances far below the spatial error.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic.h"
#include "verification.h"

using namespace reservoir;

TEST(Analytic, ErfcAndFourierFormsAgree) {
  for (double tau : {0.01, 0.05, 0.1, 0.3, 1.0})
    for (double x : {1.0, 20.0, 50.0, 99.0})
      EXPECT_NEAR(analytic::linear_erfc(x, tau * 1e4, 100, 1, 1, 0), analytic::linear_fourier(x, tau * 1e4, 100, 1, 1, 0), 1e-12)
          << "tau " << tau << " x " << x;
  // E1 against tabulated values (Abramowitz & Stegun table 5.1): E1(0.5) = 0.5597735948, E1(2) = 0.04890051071.
  EXPECT_NEAR(analytic::exponential_integral_e1(0.5), 0.5597735948, 1e-10);
  EXPECT_NEAR(analytic::exponential_integral_e1(2.0), 0.04890051071, 1e-11);
}

TEST(Depletion, LinearMatchesSeriesSolution) {
  const auto r = verification::run_linear(100, 1e-8);
  RecordProperty("max_relative_error", std::to_string(r.error));
  std::printf("linear 1-D depletion, 100 cells: max |p - p_exact|/(p_i - p_w) = %.3e\n", r.error);
  EXPECT_LT(r.error, 0.005);
}

// Injection at the same rate: the pressure rises as Theis's drawdown with the sign reversed.
TEST(Depletion, RadialInjectionMatchesTheisReversed) {
  const auto r = verification::run_radial(200, 1e-8, true);
  std::printf("radial constant-rate injection, 200 cells: max |dp - dp_Theis|/dp_Theis = %.3e\n", r.error);
  EXPECT_LT(r.error, 5e-3);
}

TEST(Depletion, RadialConstantRateMatchesTheis) {
  const auto r = verification::run_radial(200, 1e-8);
  std::printf("radial constant rate, 200 cells: max |dp - dp_Theis|/dp_Theis = %.3e\n", r.error);
  EXPECT_LT(r.error, 0.005);
}

TEST(Depletion, SpatialConvergenceOrderIsTwo) {
  double previous = 0;
  for (int cells : {20, 40, 80, 160}) {
    const double e = verification::run_linear(cells, 1e-11).error;
    if (previous > 0) {
      const double order = std::log2(previous / e);
      std::printf("cells %d: error %.3e, observed order %.3f\n", cells, e, order);
      EXPECT_GT(order, 1.8) << cells;
      EXPECT_LT(order, 2.2) << cells;
    }
    previous = e;
  }
}

TEST(Depletion, JacobianChoicesAgree) {
  // The same linear case with the analytic banded, difference-quotient banded and dense Jacobians.
  const DepletionSetup s = verification::linear_case(40);
  std::vector<std::vector<double>> finals;
  for (auto j : {SolveOptions::Jacobian::analytic, SolveOptions::Jacobian::difference_quotient, SolveOptions::Jacobian::dense}) {
    Depletion model(s);
    SolveOptions o;
    o.rtol = 1e-9;
    o.jacobian = j;
    std::vector<double> p;
    model.run({5000.0}, o, [&](const Snapshot& snap) { p = snap.pressure_Pa; });
    finals.push_back(p);
  }
  for (size_t i = 0; i < finals[0].size(); ++i) {
    EXPECT_NEAR(finals[1][i], finals[0][i], 1e-6 * 1e7) << i;
    EXPECT_NEAR(finals[2][i], finals[0][i], 1e-6 * 1e7) << i;
  }
}

// Transport of injected brine (depletion.h): a step front in uniform flow.  The first-order upwind
// scheme spreads it as the advection-dispersion solution with D_num = v dx / 2 (Ogata & Banks):
// within 0.05 of it everywhere at 100 cells and 0.025 at 400, its L1 distance from plug flow within 10% of
// 2 sqrt(D_num t / pi) and falling as sqrt(dx), the c = 1/2 point within a cell of v t, and the
// tracer balanced to 1e-8.
TEST(Transport, StepFrontAgainstAdvectionDispersion) {
  const auto coarse = reservoir::verification::run_transport(100, 1e-7);
  const auto fine = reservoir::verification::run_transport(400, 1e-7);
  for (const auto* r : {&coarse, &fine}) {
    std::printf("plug L1 %.4f m (predicted %.4f), max |c - c_AD| %.4f, front %.3f m (plug %.3f), tracer balance %.2e\n",
                r->plug_l1_m, r->predicted_l1_m, r->dispersion_error, r->front_m, r->plug_front_m, r->tracer_balance_error);
    EXPECT_NEAR(r->plug_l1_m / r->predicted_l1_m, 1.0, 0.10);
    EXPECT_LT(r->dispersion_error, r == &coarse ? 0.05 : 0.025);
    EXPECT_LT(r->tracer_balance_error, 1e-8);
    EXPECT_NEAR(r->plug_front_m, 50.0, 0.01);
  }
  EXPECT_NEAR(coarse.front_m, coarse.plug_front_m, 1.0);
  EXPECT_NEAR(fine.front_m, fine.plug_front_m, 0.25);
  EXPECT_NEAR(coarse.plug_l1_m / fine.plug_l1_m, 2.0, 0.1);  // sqrt(dx)
  EXPECT_LT(fine.dispersion_error, coarse.dispersion_error);
}

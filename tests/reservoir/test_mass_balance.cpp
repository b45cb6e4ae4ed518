// Mass balance with tables active: produced mass = change in stored mass (+ boundary influx) to
// 1e-8 relative (the model keeps it to rounding, depletion.h), on the Ewing Bank closed-form table
// with a rate-to-pressure-limit switch, and on a linear reservoir fed by a constant-pressure outer
// boundary.  The stiff case (k falling 10x over 1 MPa of depletion, rtol 1e-10) completes and
// conserves mass.  SUNDIALS failures surface as SolverErrors naming the call, the code and the time.
#include <gtest/gtest.h>

#include <cmath>

#include "setups.h"

using namespace reservoir;
using reservoir::test::ewing_table_setup;

namespace {

double relative_imbalance(const Snapshot& o) {
  return std::abs(o.produced_kg - o.influx_kg - o.stored_change_kg) / std::max(std::abs(o.produced_kg), 1e-300);
}

std::vector<double> years(int n, double dt_yr) {
  std::vector<double> t;
  for (int k = 1; k <= n; ++k) t.push_back(k * dt_yr * 365.25 * 86400);
  return t;
}

// Runs to `times`, tracking the worst relative imbalance over the outputs after t = 0.
struct Tracked {
  double worst = 0;
  Snapshot first, last;
  SolveResult result;
};
Tracked run_tracked(Depletion& model, const std::vector<double>& times, const SolveOptions& o = SolveOptions{}) {
  Tracked t;
  t.result = model.run(times, o, [&](const Snapshot& snap) {
    if (snap.time_s == 0) t.first = snap;
    else t.worst = std::max(t.worst, relative_imbalance(snap));
    t.last = snap;
  });
  return t;
}

}  // namespace

TEST(MassBalance, RadialRateSwitchingToLimitWithTable) {
  DepletionSetup s = ewing_table_setup(Geometry::radial, 100);
  s.well.control = Well::Control::rate;
  s.well.rate_m3_per_s = 2000.0 / 86400;
  s.well.bhp_limit_Pa = 25e6;
  Depletion model(s);
  const auto [worst, first, last, result] = run_tracked(model, years(30, 1.0));
  std::printf("radial, table, rate -> BHP limit at %.3f yr: worst |produced - dstored|/produced = %.3e\n",
              model.switch_time() / (365.25 * 86400), worst);
  EXPECT_GT(model.switch_time(), 0) << "the well never reached its pressure limit";
  EXPECT_TRUE(last.on_pressure_limit);
  EXPECT_NEAR(last.bhp_Pa, 25e6, 1);
  EXPECT_LT(last.k_over_k0[0], 0.5) << "the table's permeability decline is active";
  EXPECT_LT(worst, 1e-8);
}

TEST(MassBalance, LinearWithConstantPressureBoundaryAndTable) {
  DepletionSetup s = ewing_table_setup(Geometry::linear, 80);
  s.well.control = Well::Control::bhp;
  s.well.bhp_Pa = 30e6;
  s.outer.constant_pressure = true;
  s.outer.pressure_Pa = 50e6;
  Depletion model(s);
  const auto [worst, first, last, result] = run_tracked(model, years(20, 1.0));
  std::printf("linear, table, constant-pressure boundary: influx %.4g kg of %.4g produced, worst imbalance %.3e\n",
              last.influx_kg, last.produced_kg, worst);
  EXPECT_GT(last.influx_kg, 0.5 * last.produced_kg) << "aquifer support should dominate late";
  EXPECT_LT(worst, 1e-8);
}

TEST(MassBalance, StiffPermeabilityCollapseCompletes) {
  // k = k_i exp(-gamma (s - s_i)) with gamma = ln(10) / 1 MPa: a 10x fall per MPa of depletion;
  // the well draws down 2 MPa, so k near the well falls 100x (setups.h).
  DepletionSetup s = reservoir::test::stress_sensitive_setup(Geometry::radial, 100);
  Depletion model(s);
  SolveOptions o;
  o.rtol = 1e-10;
  const auto [worst, first, last, r] = run_tracked(model, years(10, 1.0), o);
  std::printf("stiff: k/k0 at the well %.4g, %ld steps, %ld Newton iterations, imbalance %.3e\n", last.k_over_k0[0], r.stats.steps,
              r.stats.newton_iters, worst);
  EXPECT_LT(last.k_over_k0[0], 0.1);
  EXPECT_EQ(r.outputs, 10);
  EXPECT_LT(worst, 1e-8);
}

TEST(SolverFailure, TooMuchWorkNamesCallAndTime) {
  DepletionSetup s = ewing_table_setup(Geometry::radial, 50);
  s.well.bhp_Pa = 30e6;
  Depletion model(s);
  SolveOptions o;
  o.max_steps = 5;
  try {
    model.run(years(1, 1.0), o, nullptr);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("CVode failed"), std::string::npos) << m;
    EXPECT_NE(m.find("CV_TOO_MUCH_WORK"), std::string::npos) << m;
    EXPECT_NE(m.find("at t = "), std::string::npos) << m;
  }
  EXPECT_GT(model.last_result().stats.steps, 0) << "counters survive the failure";
}

TEST(SolverFailure, LeavingTheTableSaysWhichTable) {
  // BHP 20 MPa drives the effective stress to 56 MPa; a table that stops at 40 MPa cannot follow.
  upscale::TableData t = upscale::ewing_bank_closed_form_table();
  for (auto& [name, col] : t.columns) col.resize(15);  // 5 .. 40 MPa
  DepletionSetup s = ewing_table_setup(Geometry::radial, 40);
  s.rock = Rock::from_table(t, 26e6, std::nullopt, false);
  s.well.bhp_Pa = 20e6;
  Depletion model(s);
  try {
    model.run(years(5, 1.0), SolveOptions{}, nullptr);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("at t = "), std::string::npos) << m;
    EXPECT_NE(m.find("outside the axis range"), std::string::npos) << m;
    EXPECT_NE(m.find("porosity"), std::string::npos) << m;
  }
}

TEST(MassBalance, RateTooHighFromTheStartRunsOnTheLimit) {
  DepletionSetup s = ewing_table_setup(Geometry::radial, 50);
  s.well.control = Well::Control::rate;
  // 1 m^3/s against a limit 10 kPa below the initial pressure: the well cannot deliver it even at t = 0.
  s.well.rate_m3_per_s = 1.0;
  s.well.bhp_limit_Pa = 49.99e6;
  Depletion model(s);
  const auto [worst, first, last, result] = run_tracked(model, years(2, 1.0));
  EXPECT_EQ(model.switch_time(), 0.0);
  EXPECT_NEAR(first.bhp_Pa, 49.99e6, 1e-3);
  EXPECT_NEAR(last.bhp_Pa, 49.99e6, 1e-3);
  EXPECT_LT(last.well_rate_kg_per_s, 750 * 1.0);
  EXPECT_LT(worst, 1e-8);
}

// The analytic banded Jacobian of the depletion model against central finite differences of its
// right-hand side (relative step 1e-6 of the removed mass), entry by entry relative to the largest
// entry of its row, with tables and a constant-pressure boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "setups.h"

using namespace reservoir;

namespace {
void check_jacobian(Depletion& model, std::vector<double> u) {
  const size_t n = u.size();
  std::map<std::pair<long, long>, double> J;
  ASSERT_EQ(model.jacobian(u.data(), [&](long i, long j, double v) { J[{i, j}] = v; }), 0);
  // Central differences, column by column; compared row by row against the row's largest entry.
  std::vector<std::vector<double>> fd(n, std::vector<double>(n));
  std::vector<double> fp(n), fm(n);
  for (size_t j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(std::abs(u[j]), 1.0);  // columns of zero state: a step well above rounding
    std::vector<double> up = u, um = u;
    up[j] += h;
    um[j] -= h;
    ASSERT_EQ(model.rhs(0, up.data(), fp.data()), 0);
    ASSERT_EQ(model.rhs(0, um.data(), fm.data()), 0);
    for (size_t i = 0; i < n; ++i) fd[i][j] = (fp[i] - fm[i]) / (2 * h);
  }
  double worst = 0;
  for (size_t i = 0; i < n; ++i) {
    double scale = 0;
    for (size_t j = 0; j < n; ++j) scale = std::max(scale, std::abs(fd[i][j]));
    if (scale == 0) continue;
    for (size_t j = 0; j < n; ++j) {
      const auto it = J.find({static_cast<long>(i), static_cast<long>(j)});
      const double an = it == J.end() ? 0.0 : it->second;
      if (std::abs(an - fd[i][j]) / scale > 1e-5) std::printf("  J(%zu,%zu) analytic %.6e fd %.6e\n", i, j, an, fd[i][j]);
      worst = std::max(worst, std::abs(an - fd[i][j]) / scale);
    }
  }
  std::printf(" max |J - J_fd| / max|row| = %.3e\n", worst);
  EXPECT_LT(worst, 1e-5);
}

std::vector<double> random_state(size_t cells, double scale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(0.2, 1.0);
  std::vector<double> u(cells + 2, 0.0);
  for (size_t i = 0; i < cells; ++i) u[1 + i] = scale * d(rng);
  return u;
}
}  // namespace

TEST(Jacobian, TableRockBhpConstantPressureBoundary) {
  DepletionSetup s = reservoir::test::ewing_table_setup(Geometry::radial, 12);
  s.grid.outer = 300;
  s.grid.thickness = 20;
  s.well.bhp_Pa = 30e6;
  s.outer.constant_pressure = true;
  s.outer.pressure_Pa = 50e6;
  Depletion model(s);
  // Removed mass of a few kg/m^3: pressures between about 35 and 48 MPa, across the crushing knee.
  check_jacobian(model, random_state(12, 20.0));
}

TEST(Jacobian, LinearClosedFormStressSensitive) {
  DepletionSetup s = reservoir::test::stress_sensitive_setup(Geometry::linear, 10);
  Depletion model(s);
  check_jacobian(model, random_state(10, 2.0));
}

// An injection well on BHP control above the reservoir pressure (Peaceman well on a linear grid):
// the well term of an injecting connection.
TEST(Jacobian, InjectionAboveTheReservoirPressure) {
  DepletionSetup s = reservoir::test::ewing_table_setup(Geometry::linear, 10);
  s.grid.outer = 200;
  s.grid.width = 20;
  s.well.model = WellModel::peaceman;
  s.well.radius_m = 0.1;
  s.well.bhp_Pa = 55e6;  // above every cell's pressure (35-48 MPa)
  Depletion model(s);
  check_jacobian(model, random_state(10, 20.0));
}

// Load-path memory: cells on the elastic unloading branch (anchored at 45 MPa, above their state)
// beside cells on the loading branch (their largest past stress 20 MPa, below it).
TEST(Jacobian, LoadPathMemoryUnloadingAndLoadingCells) {
  DepletionSetup s = reservoir::test::ewing_table_setup(Geometry::radial, 12);
  s.grid.outer = 300;
  s.well.bhp_Pa = 30e6;
  s.rock.set_unloading_elastic(2e9);
  Depletion model(s);
  std::vector<double> s_max(12);
  std::vector<char> unloading(12);
  for (size_t i = 0; i < 12; ++i) {
    s_max[i] = i % 2 ? 45e6 : 20e6;
    unloading[i] = i % 2;
  }
  model.set_branches(s_max, unloading);
  check_jacobian(model, random_state(12, 20.0));
}

// Transport: the tracer's upwind fluxes, the well's (producing: c_0 out; injecting: c_inj in), the
// outflow at a constant-pressure boundary.  State [u_P, W_P, (u_i, w_i)..., u_I, W_I] (depletion.h;
// the exposure is a quadrature).
TEST(Jacobian, TransportOfInjectedBrine) {
  for (const double bhp : {30e6, 55e6}) {
    DepletionSetup s = reservoir::test::ewing_table_setup(Geometry::linear, 8);
    s.grid.outer = 200;
    s.grid.width = 20;
    s.well.model = WellModel::peaceman;
    s.well.radius_m = 0.1;
    s.well.bhp_Pa = bhp;
    s.outer.constant_pressure = true;
    s.outer.pressure_Pa = 50e6;
    s.transport = true;
    Depletion model(s);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> d(0.2, 1.0);
    std::vector<double> u(2 + 2 * 8 + 2, 0.0);
    for (size_t i = 0; i < 8; ++i) {
      u[2 + 2 * i] = 20.0 * d(rng);        // removed mass, kg/m^3
      u[3 + 2 * i] = 250.0 * d(rng) * 0.9;  // tracer, kg/m^3 (c up to ~0.8)
    }
    check_jacobian(model, u);
  }
}

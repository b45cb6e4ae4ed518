// Table interpolation: exact at nodes, linear between them, monotone for monotone data, and an
// error outside the axis range unless extrapolation is asked for.
#include <gtest/gtest.h>

#include <cmath>

#include "table.h"

TEST(Table1D, ExactAtNodesLinearBetween) {
  upscale::Table1D t("porosity", {1e6, 2e6, 4e6}, {0.40, 0.38, 0.35});
  EXPECT_DOUBLE_EQ(t(1e6), 0.40);
  EXPECT_DOUBLE_EQ(t(2e6), 0.38);
  EXPECT_DOUBLE_EQ(t(4e6), 0.35);
  EXPECT_NEAR(t(3e6), 0.365, 1e-15);
  double prev = t(1e6);
  for (double x = 1e6; x <= 4e6; x += 1e4) {
    EXPECT_LE(t(x), prev + 1e-15);
    prev = t(x);
  }
}

TEST(Table1D, OutOfRangeIsAnError) {
  upscale::Table1D t("porosity", {1e6, 2e6}, {0.4, 0.38});
  try {
    t(3e6);
    FAIL();
  } catch (const upscale::TableError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the axis range"), std::string::npos);
  }
  upscale::Table1D x("porosity", {1e6, 2e6}, {0.4, 0.38}, true);
  EXPECT_NEAR(x(3e6), 0.36, 1e-15);
}

TEST(Table1D, RejectsBadAxes) {
  EXPECT_THROW(upscale::Table1D("a", {1, 1}, {0, 0}), upscale::TableError);
  EXPECT_THROW(upscale::Table1D("a", {1, 2}, {0}), upscale::TableError);
}

TEST(Table1D, MonotoneCubicNoOvershootExactAtNodes) {
  // A step-like data set: linear-spline-safe, where an ordinary cubic spline overshoots.
  const std::vector<double> x{0, 1, 2, 3, 4, 5}, v{1, 1, 1, 0, 0, 0};
  upscale::Table1D t("step", x, v, false, upscale::Interpolation::monotone_cubic);
  for (size_t k = 0; k < x.size(); ++k) EXPECT_DOUBLE_EQ(t(x[k]), v[k]);
  double prev = t(0);
  for (double s = 0; s <= 5; s += 1e-3) {
    EXPECT_LE(t(s), prev + 1e-15) << s;
    EXPECT_GE(t(s), -1e-15) << s;
    EXPECT_LE(t(s), 1 + 1e-15) << s;
    prev = t(s);
  }
}

TEST(Table1D, LogValuesAndDerivative) {
  upscale::Table1D t("k", {0, 1, 2}, {1e-12, 1e-13, 1e-14}, false, upscale::Interpolation::linear, true);
  EXPECT_DOUBLE_EQ(t(1), 1e-13);
  EXPECT_NEAR(t(0.5), std::sqrt(1e-12 * 1e-13), 1e-27);  // geometric mean: linear in ln k
  EXPECT_NEAR(t.derivative(0.5), std::log(0.1) * t(0.5), 1e-12 * std::abs(t.derivative(0.5)));
  EXPECT_THROW(upscale::Table1D("k", {0, 1}, {1e-12, 0}, false, upscale::Interpolation::linear, true), upscale::TableError);
}

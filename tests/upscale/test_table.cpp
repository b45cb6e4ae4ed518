// Table interpolation: exact at nodes, linear between them, monotone for monotone data, and an
// error outside the axis range unless extrapolation is asked for.
#include <gtest/gtest.h>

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

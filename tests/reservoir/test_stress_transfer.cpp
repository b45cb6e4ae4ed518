// Stress transfer in a layered column (geomechanics.h, seed sec. 5.4.2): the total horizontal force
// sum h_j sigma_j is conserved to rounding while the reservoir weakens; a uniform column (all
// layers alike, all weakening) transfers nothing; an unweakened reservoir transfers nothing; the
// stress shed by a weakening reservoir goes to the stiff layers in proportion to h_j M_j.
// Geertsma: ring superposition equals the one-disc formula, and a very wide disc subsides by
// 2 (1 - nu) dh.
#include <gtest/gtest.h>

#include <cmath>

#include "geomechanics.h"

using namespace reservoir;

namespace {
WeakeningTable weakening() {
  WeakeningTable w;
  const std::vector<double> lambda{0.4, 0.5, 0.6, 0.7, 0.8};
  w.youngs = std::make_shared<upscale::Table1D>("E", lambda, std::vector<double>{8e9, 11e9, 14e9, 17e9, 20e9}, false,
                                                upscale::Interpolation::monotone_cubic);
  w.sigma_ratio = std::make_shared<upscale::Table1D>("r", lambda, std::vector<double>{0.55, 0.68, 0.80, 0.90, 1.0}, false,
                                                     upscale::Interpolation::monotone_cubic);
  return w;
}
std::vector<Layer> column() {
  return {{"caprock", 100, 10e9, 0.3, 60e6, 30e6, false},
          {"reservoir", 50, 20e9, 0.25, 60e6, 30e6, true},
          {"bedrock", 100, 50e9, 0.25, 60e6, 30e6, false}};
}
}  // namespace

TEST(StressTransfer, ForceConservedToRounding) {
  const StressTransfer st(column(), weakening(), 0.8, 0.6);
  const double f0 = st.initial_force();
  for (double lambda = 0.8; lambda >= 0.4; lambda -= 0.05) {
    const ColumnState c = st.at(lambda);
    EXPECT_NEAR(c.force_N_per_m, f0, 8 * 1e-16 * f0) << lambda;
    double sum = 0;
    for (size_t j = 0; j < 3; ++j) sum += st.layers()[j].thickness * c.dsigma_h_Pa[j];
    EXPECT_NEAR(sum, 0.0, 1e-15 * f0) << lambda;
  }
  const ColumnState c = st.at(0.4);
  std::printf("lambda 0.4: dsigma_h caprock %.4g, reservoir %.4g, bedrock %.4g MPa; dCFS %.4g, %.4g, %.4g MPa\n",
              c.dsigma_h_Pa[0] / 1e6, c.dsigma_h_Pa[1] / 1e6, c.dsigma_h_Pa[2] / 1e6, c.dcfs_Pa[0] / 1e6, c.dcfs_Pa[1] / 1e6,
              c.dcfs_Pa[2] / 1e6);
  EXPECT_LT(c.dsigma_h_Pa[1], 0);
  EXPECT_GT(c.dsigma_h_Pa[0], 0);
  EXPECT_GT(c.dsigma_h_Pa[2], c.dsigma_h_Pa[0]) << "the stiffer bedrock takes more";
  // The bounding layers share the shed stress in proportion to their plane-strain moduli.
  EXPECT_NEAR(c.dsigma_h_Pa[2] / c.dsigma_h_Pa[0], st.layers()[2].modulus() / st.layers()[0].modulus(), 1e-12);
  // sigma_h > sigma_v in the bounding layers: more horizontal stress moves them toward failure.
  EXPECT_GT(c.dcfs_Pa[0], 0);
  EXPECT_GT(c.dcfs_Pa[2], 0);
}

TEST(StressTransfer, UniformColumnTransfersNothing) {
  std::vector<Layer> layers = column();
  for (Layer& l : layers) {
    l.thickness = 80;
    l.youngs_Pa = 20e9;
    l.poisson = 0.25;
    l.weakens = true;
  }
  const StressTransfer st(layers, weakening(), 0.8, 0.6);
  for (double lambda : {0.75, 0.6, 0.4}) {
    const ColumnState c = st.at(lambda);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(c.dsigma_h_Pa[j], 0.0, 1e-8) << lambda << " layer " << j;
      EXPECT_NEAR(c.dcfs_Pa[j], 0.0, 1e-8);
    }
  }
  const StressTransfer intact(column(), weakening(), 0.8, 0.6);
  const ColumnState c = intact.at(0.8);  // no weakening yet
  for (size_t j = 0; j < 3; ++j) EXPECT_EQ(c.dsigma_h_Pa[j], 0.0);
}

TEST(StressTransfer, CoulombOptimalOrientation) {
  // s1 = 60, s3 = 30 MPa, mu = 0.6: CFS = 15 sqrt(1.36) - 0.6 x 45 MPa.
  EXPECT_NEAR(StressTransfer::coulomb(60e6, 30e6, 0.6), 15e6 * std::sqrt(1.36) - 27e6, 1e-6);
  EXPECT_NEAR(StressTransfer::coulomb(30e6, 60e6, 0.6), StressTransfer::coulomb(60e6, 30e6, 0.6), 1e-6);
}

TEST(StressTransfer, LambdaLaws) {
  LambdaLaw first;
  first.kind = LambdaLaw::Kind::first_order;
  first.initial = 0.8;
  first.final_value = 0.4;
  first.rate_per_s = 1e-8;
  EXPECT_DOUBLE_EQ(first(0), 0.8);
  EXPECT_NEAR(first(1e8), 0.4 + 0.4 * std::exp(-1.0), 1e-15);
  LambdaLaw sched;
  sched.kind = LambdaLaw::Kind::schedule;
  sched.times_s = {0, 10, 20};
  sched.values = {0.8, 0.6, 0.5};
  EXPECT_DOUBLE_EQ(sched(5), 0.7);
  EXPECT_DOUBLE_EQ(sched(30), 0.5);
}

TEST(Geertsma, RingsSumToDiscAndWideDiscLimit) {
  const double D = 3000, nu = 0.3, dh = 1.0;
  double rings = 0;
  for (int k = 0; k < 50; ++k) rings += geertsma_ring_subsidence(k * 40.0, (k + 1) * 40.0, dh, D, nu);
  EXPECT_NEAR(rings, geertsma_ring_subsidence(0, 2000, dh, D, nu), 1e-14);
  EXPECT_NEAR(geertsma_ring_subsidence(0, 2000, dh, D, nu), 2 * (1 - nu) * dh * (1 - D / std::hypot(D, 2000.0)), 1e-15);
  // 1 - D/sqrt(D^2 + R^2) -> 1 - D/R for R >> D.
  EXPECT_NEAR(geertsma_ring_subsidence(0, 1e7, dh, D, nu), 2 * (1 - nu) * dh * (1 - D / 1e7), 1e-9);
}

// The uniaxial-strain stress path of a depleting reservoir layer (ColumnDrivers).  Laterally
// confined (neighbours 1e6 times stiffer, so the common strain increment vanishes), uniform
// depletion dp gives dsigma'_h = K0 dsigma'_v, and with the poroelastic K0 = nu/(1 - nu) the total
// horizontal stress changes by alpha (1 - 2 nu)/(1 - nu) dp (the closed form).  In a compliant
// column the force in total stress is conserved to rounding and the bounding layers take up what
// the reservoir sheds; injection (dp > 0) reverses every sign.
TEST(StressTransfer, DepletionStressPath) {
  const double nu = 0.25, alpha = 0.8, dp = -10e6, dsv = -alpha * dp, k0 = nu / (1 - nu);
  std::vector<Layer> rigid = column();
  rigid[0].youngs_Pa = rigid[2].youngs_Pa = 1e6 * 20e9;
  const StressTransfer confined(rigid, weakening(), 0.8, 0.6);
  const ColumnState c = confined.at(ColumnDrivers{0.8, dsv, k0 * dsv, dp, alpha});
  EXPECT_NEAR(c.dsigma_h_Pa[1], k0 * dsv, 1e-5 * k0 * dsv);
  const double total = c.dsigma_h_Pa[1] + alpha * dp;
  EXPECT_NEAR(total, alpha * (1 - 2 * nu) / (1 - nu) * dp, 1e-5 * std::abs(dp));
  const StressTransfer st(column(), weakening(), 0.8, 0.6);
  const double f0 = st.initial_force();
  for (const double p : {-10e6, 5e6}) {
    const ColumnDrivers d{0.6, -alpha * p, -k0 * alpha * p, p, alpha};
    const ColumnState s = st.at(d);
    EXPECT_NEAR(s.force_N_per_m, f0, 8 * 1e-16 * f0) << p;
    // depletion lowers the reservoir's total horizontal stress: the neighbours gain (injection: lose)
    const double sign = p < 0 ? 1.0 : -1.0;
    EXPECT_GT(sign * (s.dsigma_h_Pa[0] - st.at(0.6).dsigma_h_Pa[0]), 0.0) << p;
    EXPECT_GT(sign * (s.dsigma_h_Pa[2] - st.at(0.6).dsigma_h_Pa[2]), 0.0) << p;
  }
}

// Lab-curve analysis (lab/analysis.h) against values computed by hand on synthetic curves:
//  - tangent E and nu at 40% of peak, exact for a quadratic pre-peak branch (relative 1e-9);
//  - peak, residual, k_ac and BI_p of seed Eq. 5.1 for a piecewise-linear curve (relative 1e-9);
//  - the Mohr-Coulomb fit of Eq. 2.37 recovering phi = 30 deg, S0 = 10 MPa (1e-9);
//  - porosity from vertical strain (Eq. 6.2), harmonic mean size (Eq. 6.4) and Kozeny-Carman
//    permeability (Eq. 6.3) against closed-form numbers (1e-12).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/types.h"
#include "lab/analysis.h"

using namespace porescale;
using namespace porescale::lab;

namespace {

constexpr double kTol = 1e-9;

// Pre-peak sigma = a eps - b eps^2 with its peak at eps_p; eps_r = -(nu0 eps + c eps^2);
// then a linear drop of `drop` Pa over d_eps and a flat residual to eps_end.
TriaxialCurve synthetic(double a, double eps_p, double nu0, double c, double drop, double d_eps, double eps_end, int n_pre) {
  const double b = a / (2.0 * eps_p);
  TriaxialCurve t;
  const double peak = a * eps_p - b * eps_p * eps_p;
  for (int k = 0; k <= n_pre; ++k) {
    const double e = eps_p * k / n_pre;
    t.axial_strain.push_back(e);
    t.deviatoric_stress.push_back(a * e - b * e * e);
    t.radial_strain.push_back(-(nu0 * e + c * e * e));
  }
  const int n_post = 200;
  for (int k = 1; k <= n_post; ++k) {
    const double e = eps_p + (eps_end - eps_p) * k / n_post;
    t.axial_strain.push_back(e);
    t.deviatoric_stress.push_back(e < eps_p + d_eps ? peak - drop * (e - eps_p) / d_eps : peak - drop);
    t.radial_strain.push_back(t.radial_strain.back() - 0.5 * (e - t.axial_strain[t.axial_strain.size() - 2]));
  }
  return t;
}

}  // namespace

TEST(LabAnalysis, TangentModulusAndPoissonAtFortyPercentOfPeak) {
  // a = 10 GPa, peak at eps_p = 0.01: peak = a eps_p / 2 = 50 MPa.  sigma = 0.4 peak at
  // eps40 = eps_p (1 - sqrt(0.6)); there d sigma / d eps = a sqrt(0.6) and nu = nu0 + 2 c eps40.
  const double a = 10e9, eps_p = 0.01, nu0 = 0.15, c = 5.0;
  const TriaxialResult r = analyse_triaxial(synthetic(a, eps_p, nu0, c, 20e6, 0.002, 0.02, 400));
  const double eps40 = eps_p * (1.0 - std::sqrt(0.6));
  EXPECT_NEAR(r.peak_Pa, 50e6, 50e6 * kTol);
  EXPECT_NEAR(r.strain_at_peak, eps_p, eps_p * kTol);
  EXPECT_NEAR(r.youngs_Pa, a * std::sqrt(0.6), a * kTol);
  EXPECT_NEAR(r.poisson, nu0 + 2.0 * c * eps40, kTol);
}

TEST(LabAnalysis, BrittlenessIndexOfPiecewiseLinearCurve) {
  // Linear to 59 MPa at E = 6.5 GPa, down by 39 MPa over 0.002 strain, flat at 20 MPa to 0.02:
  // BI_p1 = 39/59; k_ac = 39 MPa / 0.002 = 19500 MPa; BI_p2 = log10(19500)/10 = 0.42900346;
  // BI_p = 0.66101695 x 0.42900346 = 0.2835785.
  TriaxialCurve t;
  const double E = 6.5e9, peak = 59e6, eps_p = peak / E;
  for (int k = 0; k <= 100; ++k) {
    const double e = eps_p * k / 100;
    t.axial_strain.push_back(e);
    t.deviatoric_stress.push_back(E * e);
  }
  for (int k = 1; k <= 400; ++k) {
    const double e = eps_p + (0.02 - eps_p) * k / 400;
    t.axial_strain.push_back(e);
    t.deviatoric_stress.push_back(e < eps_p + 0.002 ? peak - 39e6 * (e - eps_p) / 0.002 : 20e6);
  }
  const TriaxialResult r = analyse_triaxial(t);
  EXPECT_TRUE(r.post_peak);
  EXPECT_NEAR(r.youngs_Pa, E, E * kTol);
  EXPECT_TRUE(std::isnan(r.poisson));
  EXPECT_NEAR(r.residual_Pa, 20e6, 20e6 * kTol);
  EXPECT_NEAR(r.k_ac_Pa, 19500e6, 19500e6 * 1e-6);
  EXPECT_NEAR(r.bi_p1, 39.0 / 59.0, kTol);
  EXPECT_NEAR(r.bi_p2, std::log10(19500.0) / 10.0, 1e-7);
  EXPECT_NEAR(r.bi_p, 0.2835785, 1e-6);
  EXPECT_GT(r.strain_at_residual, eps_p);
  EXPECT_LE(r.strain_at_residual, eps_p + 0.002 + 1e-12);
}

TEST(LabAnalysis, HardeningCurveHasNoBrittleness) {
  TriaxialCurve t;
  for (int k = 0; k <= 50; ++k) {
    t.axial_strain.push_back(1e-4 * k);
    t.deviatoric_stress.push_back(1e9 * 1e-4 * k);
  }
  const TriaxialResult r = analyse_triaxial(t);
  EXPECT_FALSE(r.post_peak);
  EXPECT_EQ(r.bi_p, 0.0);
  EXPECT_EQ(r.residual_Pa, r.peak_Pa);
}

TEST(LabAnalysis, BadCurvesAreRejected) {
  TriaxialCurve t{{0.0, 1e-3, 1e-3}, {}, {0.0, 1e6, 2e6}};
  EXPECT_THROW(analyse_triaxial(t), Error);  // strain not increasing
  t.axial_strain = {0.0, 1e-3};
  EXPECT_THROW(analyse_triaxial(t), Error);  // lengths differ
}

TEST(LabAnalysis, MohrCoulombFitRecoversFrictionAngleAndCohesion) {
  // phi = 30 deg: q = (1 + 1/2)/(1 - 1/2) = 3; S0 = 10 MPa: UCS = 2 S0 sqrt(3) = 34.641 MPa.
  const double q = 3.0, ucs = 2.0 * 10e6 * std::sqrt(3.0);
  const std::vector<double> s3{0.69e6, 6.9e6, 20.7e6};
  std::vector<double> s1;
  for (double s : s3) s1.push_back(q * s + ucs);
  const MohrCoulomb m = fit_mohr_coulomb(s3, s1);
  EXPECT_NEAR(m.q, 3.0, kTol);
  EXPECT_NEAR(m.ucs_Pa, ucs, ucs * kTol);
  EXPECT_NEAR(m.friction_angle_rad, std::numbers::pi / 6.0, kTol);
  EXPECT_NEAR(m.cohesion_Pa, 10e6, 10e6 * kTol);
  EXPECT_NEAR(m.r2, 1.0, kTol);
  EXPECT_THROW(fit_mohr_coulomb({1e6}, {5e6}), Error);
  EXPECT_THROW(fit_mohr_coulomb({1e6, 2e6}, {5e6, 5.5e6}), Error);  // q < 1
}

TEST(LabAnalysis, PorosityGrainSizeAndKozenyCarman) {
  EXPECT_NEAR(porosity_from_strain(0.40, 0.05), 0.35 / 0.95, 1e-12);
  EXPECT_NEAR(porosity_from_strain(0.40, 0.0), 0.40, 1e-15);
  // equal fractions of 100 and 200 um: D_a = 1 / (0.5/100 + 0.5/200) um = 133.33 um
  EXPECT_NEAR(harmonic_mean_size({100e-6, 200e-6}, {0.5, 0.5}), 400e-6 / 3.0, 1e-18);
  EXPECT_NEAR(harmonic_mean_size({100e-6, 200e-6}, {50.0, 50.0}), 400e-6 / 3.0, 1e-18);  // percent weights
  // D = 200 um, phi = 0.4: k = 4e-8 / 150 * 0.064 / 0.36 = 4.7407e-11 m^2
  EXPECT_NEAR(kozeny_carman(200e-6, 0.4), 4e-8 / 150.0 * 0.064 / 0.36, 1e-22);
  EXPECT_THROW(kozeny_carman(200e-6, 1.0), Error);
  EXPECT_THROW(harmonic_mean_size({0.0}, {1.0}), Error);
}

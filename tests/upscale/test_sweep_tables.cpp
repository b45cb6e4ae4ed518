// Table assembly of `upscale run` (upscale/sweep/sweep_tables.h) from synthetic summaries: rows
// equal the inputs exactly with one replicate; replicate means and sample standard deviations
// against numbers computed by hand; axes that are not strictly increasing, and replicates that
// disagree on the axis, are refused; the Mohr-Coulomb fit against a hand-made line.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "expect_uniaxial_rows.h"
#include "sweep/sweep_tables.h"

using nlohmann::json;
using namespace upscale::sweep;

namespace {

json load_point(double target, double porosity, double eps, double k, double k_ratio, double K0, double D, int tensile, int shear) {
  return {{"sigma_target_Pa", target}, {"porosity_eq62_1", porosity}, {"eps_zz_1", eps},          {"permeability_m2", k},
          {"k_over_k0_1", k_ratio},    {"K0_1", K0},                   {"D_a_m", D},                {"broken_tensile_1", tensile},
          {"broken_shear_1", shear}};
}

PointSummary point(size_t index, json test, std::vector<size_t> value = {}, long replicate = 0) {
  return {index, std::move(value), replicate, "sha" + std::to_string(index), std::move(test)};
}

// Two replicates of an oedometer with three load points and one unload point.
std::vector<PointSummary> oedometer_replicates() {
  json a = {{"kind", "uniaxial_strain"},
            {"load_points", {load_point(5e5, 0.40, 0.0, 2e-12, 1.0, 1.0, 1e-4, 0, 0), load_point(5e6, 0.38, 0.02, 1.5e-12, 0.75, 0.5, 1e-4, 3, 1),
                             load_point(1e7, 0.36, 0.04, 1e-12, 0.5, 0.4, 9e-5, 10, 2)}},
            {"unload_points", {load_point(5e6, 0.37, 0.03, 1.2e-12, 0.6, 0.7, 9e-5, 10, 2)}}};
  json b = {{"kind", "uniaxial_strain"},
            {"load_points", {load_point(5e5, 0.42, 0.0, 4e-12, 1.0, 0.8, 1e-4, 0, 0), load_point(5e6, 0.40, 0.04, 3e-12, 0.75, 0.3, 1e-4, 5, 1),
                             load_point(1e7, 0.37, 0.06, 2e-12, 0.5, 0.2, 8e-5, 12, 4)}},
            {"unload_points", {load_point(5e6, 0.39, 0.05, 2.2e-12, 0.55, 0.9, 8e-5, 12, 4)}}};
  return {point(0, a, {}, 0), point(1, b, {}, 1)};
}

}  // namespace

TEST(SweepTables, MeanAndSampleStd) {
  const MeanStd one = mean_std({0.37});
  EXPECT_EQ(one.mean, 0.37);
  EXPECT_EQ(one.std, 0.0);
  // 2, 4, 9: mean 5, squares 9 + 1 + 16 = 26, s = sqrt(26 / 2) = sqrt(13)
  const MeanStd three = mean_std({2.0, 4.0, 9.0});
  EXPECT_EQ(three.mean, 5.0);
  EXPECT_DOUBLE_EQ(three.std, std::sqrt(13.0));
  EXPECT_THROW(mean_std({}), upscale::TableError);
}

TEST(SweepTables, UniaxialStrainOneReplicateRowsEqualTheInputs) {
  const auto reps = oedometer_replicates();
  const upscale::TableData t = uniaxial_strain_table("u", {reps[0]}, false);
  ASSERT_EQ(t.column_order[0], "effective_stress_Pa");
  const json& lp = reps[0].test["load_points"];
  ASSERT_EQ(lp.size(), 3u);
  expect_rows_equal_load_points(t, lp);
  for (size_t r = 0; r < 3; ++r) {
    EXPECT_EQ(t.column("pv_multiplier")[r], lp[r]["porosity_eq62_1"].get<double>() / 0.40);
    EXPECT_EQ(t.column("trans_multiplier")[r], lp[r]["permeability_m2"].get<double>() / 2e-12);
  }
  EXPECT_EQ(t.attributes.at("replicates"), "1");
  EXPECT_EQ(t.attributes.at("reference_effective_stress_Pa"), "500000");
}

TEST(SweepTables, UniaxialStrainReplicateMeanAndStd) {
  const upscale::TableData t = uniaxial_strain_table("u", oedometer_replicates(), false);
  // row 1: porosity 0.38, 0.40 -> mean 0.39, s = |0.40 - 0.38| / sqrt 2
  EXPECT_NEAR(t.column("porosity")[1], 0.39, 1e-16);
  EXPECT_NEAR(t.column("porosity_std")[1], 0.02 / std::sqrt(2.0), 1e-16);
  // row 2: broken bonds 12 and 16 -> mean 14, s = 4 / sqrt 2 = 2 sqrt 2
  EXPECT_EQ(t.column("broken_bonds")[2], 14.0);
  EXPECT_DOUBLE_EQ(t.column("broken_bonds_std")[2], 2.0 * std::sqrt(2.0));
  // row 2: K0 0.4, 0.2 -> 0.3, s = 0.2 / sqrt 2
  EXPECT_NEAR(t.column("k0_ratio")[2], 0.3, 1e-16);
  EXPECT_NEAR(t.column("k0_ratio_std")[2], 0.2 / std::sqrt(2.0), 1e-16);
  // multipliers from the mean columns: phi0 = 0.41, k0 = 3e-12
  EXPECT_NEAR(t.column("pv_multiplier")[2], 0.365 / 0.41, 1e-15);
  EXPECT_NEAR(t.column("trans_multiplier")[2], 1.5e-12 / 3e-12, 1e-15);
  EXPECT_FALSE(t.has("pv_multiplier_std"));
  EXPECT_EQ(t.attributes.at("replicates"), "2");
  // unloading: one row, multipliers against the loading's first row
  const upscale::TableData u = uniaxial_strain_table("u_unloading", oedometer_replicates(), true);
  ASSERT_EQ(u.column("porosity").size(), 1u);
  EXPECT_EQ(u.column("effective_stress_Pa")[0], 5e6);
  EXPECT_NEAR(u.column("pv_multiplier")[0], 0.38 / 0.41, 1e-15);
}

TEST(SweepTables, NonIncreasingAxisAndDisagreeingReplicatesAreRefused) {
  auto reps = oedometer_replicates();
  reps[0].test["load_points"][2]["sigma_target_Pa"] = 5e6;  // a repeated stress
  try {
    (void)uniaxial_strain_table("u", {reps[0]}, false);
    FAIL() << "a repeated axis value was accepted";
  } catch (const upscale::TableError& e) {
    EXPECT_NE(std::string(e.what()).find("not strictly increasing"), std::string::npos) << e.what();
  }
  try {
    (void)uniaxial_strain_table("u", reps, false);
    FAIL() << "replicates with different targets were accepted";
  } catch (const upscale::TableError& e) {
    EXPECT_NE(std::string(e.what()).find("replicates"), std::string::npos) << e.what();
  }
  json d = {{"points", {{{"lambda_1", 0.5}, {"eps_zz_1", 0.0}, {"sigma_xx_over_sigma_xx0_1", 1.0}},
                        {{"lambda_1", 0.6}, {"eps_zz_1", 0.1}, {"sigma_xx_over_sigma_xx0_1", 0.9}}}}};
  EXPECT_THROW((void)stressed_dissolution_table("d", {point(0, d)}), upscale::TableError);  // lambda must fall in the test
}

TEST(SweepTables, StressedDissolutionWritesLambdaIncreasing) {
  json d = {{"points", {{{"lambda_1", 0.8}, {"eps_zz_1", 0.0}, {"sigma_xx_over_sigma_xx0_1", 1.0}},
                        {{"lambda_1", 0.6}, {"eps_zz_1", 0.001}, {"sigma_xx_over_sigma_xx0_1", 0.9}},
                        {{"lambda_1", 0.4}, {"eps_zz_1", 0.003}, {"sigma_xx_over_sigma_xx0_1", 0.8}}}}};
  const upscale::TableData t = stressed_dissolution_table("d", {point(0, d)});
  EXPECT_EQ(t.column_order[0], "lambda");
  EXPECT_EQ(t.column("lambda"), (std::vector<double>{0.4, 0.6, 0.8}));
  EXPECT_EQ(t.column("strain_zz"), (std::vector<double>{0.003, 0.001, 0.0}));
  EXPECT_EQ(t.column("sigma_xx_over_initial"), (std::vector<double>{0.8, 0.9, 1.0}));
}

TEST(SweepTables, MohrCoulombFitOfAHandMadeLine) {
  // sigma_1 = 10 MPa + 3 sigma_3: q = 3, sin phi = (q - 1)/(q + 1) = 1/2, phi = 30 deg,
  // c = UCS / (2 sqrt q) = 10 MPa / (2 sqrt 3) = 2.886751345948129 MPa
  const MohrCoulombFit f = fit_mohr_coulomb({0.0, 1e6, 2e6}, {10e6, 13e6, 16e6});
  EXPECT_NEAR(f.q, 3.0, 1e-12);
  EXPECT_NEAR(f.ucs_Pa, 10e6, 1e-6);
  EXPECT_NEAR(f.friction_angle_deg, 30.0, 1e-9);
  EXPECT_NEAR(f.cohesion_Pa, 2.886751345948129e6, 1e-3);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_THROW((void)fit_mohr_coulomb({1e6, 1e6}, {5e6, 6e6}), upscale::TableError);
}

TEST(SweepTables, TriaxialStrengthRowsProvenanceAndFit) {
  auto tri = [](double s3, double q) {
    return json{{"confining_stress_Pa", s3}, {"peak_Pa", q},       {"residual_Pa", 0.2 * q}, {"youngs_Pa", 5e9},
                {"poisson", 0.2},            {"strain_at_peak", 0.006}, {"BI_p", 0.3}};
  };
  // axis 0: bonds strength (a table each), axis 1: confinement given decreasing in the sweep
  SweepInfo info;
  info.name = "tri";
  info.text = "[sweep]\nscene = \"t.toml\"\n";
  info.porelab_version = "0.1.0";
  info.commit = "abc";
  info.created = "2000-01-01T00:00:00Z";
  info.axis_keys = {"bonds.tensile_strength", "test.confining_stress"};
  info.axis_values = {{"\"20 MPa\""}, {"\"2 MPa\"", "\"1 MPa\"", "0"}};
  // sigma_1 = peak + sigma_3 = 10 MPa + 3 sigma_3 -> peak = 10 MPa + 2 sigma_3
  std::vector<PointSummary> pts = {point(0, tri(2e6, 14e6), {0, 0}), point(1, tri(1e6, 12e6), {0, 1}), point(2, tri(0, 10e6), {0, 2})};
  const auto tables = build_tables(info, "triaxial_strength", pts);
  ASSERT_EQ(tables.size(), 1u);
  const upscale::TableData& t = tables[0];
  EXPECT_EQ(t.name, "triaxial_strength_bonds.tensile_strength_20_MPa");
  EXPECT_EQ(t.column("sigma3_Pa"), (std::vector<double>{0, 1e6, 2e6}));
  EXPECT_EQ(t.column("peak_Pa"), (std::vector<double>{10e6, 12e6, 14e6}));
  EXPECT_NEAR(std::stod(t.attributes.at("friction_angle_deg")), 30.0, 1e-9);
  EXPECT_NEAR(std::stod(t.attributes.at("cohesion_Pa")), 2.886751345948129e6, 1e-3);
  EXPECT_EQ(t.attributes.at("kind"), "triaxial_strength");
  EXPECT_EQ(t.attributes.at("axis"), "sigma3_Pa");
  EXPECT_EQ(t.attributes.at("provenance"), "porescale sweep tri: 3 points, 1 replicates");
  EXPECT_EQ(t.attributes.at("point_sha256"), "sha0,sha1,sha2");
  EXPECT_EQ(t.attributes.at("sweep"), json(info.text).dump());
  EXPECT_EQ(t.attributes.at("commit"), "abc");
  EXPECT_EQ(t.attributes.at("sweep_values"), "bonds.tensile_strength = \"20 MPa\"");
  for (const char* a : {"porelab_version", "created", "replicates", "stress_convention"}) EXPECT_TRUE(t.attributes.count(a)) << a;
}

// lambda 0.8 / 0.4 (given decreasing) x sigma_3 0 / 1 MPa, two replicates of the 0.4 level at
// 1 MPa: rows in increasing (lambda, sigma_3), means and std by hand, ratios against lambda 0.8
// at the same confinement, each level's own Mohr-Coulomb line.
TEST(SweepTables, DissolutionWeakeningRowsRatiosAndFitPerLevel) {
  auto tri = [](double s3, double q, double e) {
    return json{{"confining_stress_Pa", s3}, {"peak_Pa", q},          {"residual_Pa", 0.5 * q}, {"youngs_Pa", e},
                {"poisson", 0.25},           {"strain_at_peak", 0.01}, {"BI_p", 0.5}};
  };
  SweepInfo info;
  info.name = "weak";
  info.axis_keys = {"bonds.lambda", "test.confining_stress"};
  info.axis_values = {{"0.8", "0.4"}, {"0", "\"1 MPa\""}};
  info.axis_si = {{0.8, 0.4}, {0, 1e6}};
  // lambda 0.8: sigma_1 = 30 MPa + 3 sigma_3 (phi 30 deg); lambda 0.4: peaks 10 MPa and the mean of
  // 11 and 13 MPa at 1 MPa (sigma_1 = 10 + 3 sigma_3 again, ucs 10 MPa)
  std::vector<PointSummary> pts = {point(0, tri(0, 30e6, 8e9), {0, 0}),     point(1, tri(1e6, 32e6, 8e9), {0, 1}),
                                   point(2, tri(1e6, 11e6, 5e9), {1, 1}, 0), point(3, tri(1e6, 13e6, 7e9), {1, 1}, 1),
                                   point(4, tri(0, 10e6, 4e9), {1, 0})};  // 1 MPa first: rows still in increasing sigma_3
  const auto tables = build_tables(info, "dissolution_weakening", pts);
  ASSERT_EQ(tables.size(), 1u);
  const upscale::TableData& t = tables[0];
  EXPECT_EQ(t.name, "dissolution_weakening");
  EXPECT_EQ(t.column_order[0], "lambda");
  EXPECT_EQ(t.column_order[1], "sigma3_Pa");
  EXPECT_EQ(t.attributes.at("axes"), "lambda,sigma3_Pa");
  EXPECT_EQ(t.column("lambda"), (std::vector<double>{0.4, 0.4, 0.8, 0.8}));
  EXPECT_EQ(t.column("sigma3_Pa"), (std::vector<double>{0, 1e6, 0, 1e6}));
  EXPECT_EQ(t.column("peak_Pa"), (std::vector<double>{10e6, 12e6, 30e6, 32e6}));
  EXPECT_NEAR(t.column("peak_Pa_std")[1], std::sqrt(2.0) * 1e6, 1e-3);  // sample std of 11 and 13 MPa
  EXPECT_EQ(t.column("youngs_Pa")[1], 6e9);
  EXPECT_EQ(t.column("peak_over_intact"), (std::vector<double>{10.0 / 30.0, 12.0 / 32.0, 1.0, 1.0}));
  EXPECT_EQ(t.column("youngs_over_intact")[1], 6e9 / 8e9);
  EXPECT_EQ(t.column("residual_over_intact")[0], 5e6 / 15e6);
  EXPECT_NEAR(t.column("friction_angle_deg")[0], 30.0, 1e-9);
  EXPECT_NEAR(t.column("ucs_Pa")[1], 10e6, 1e-3);
  EXPECT_NEAR(t.column("ucs_Pa")[2], 30e6, 1e-3);
  EXPECT_EQ(t.column("cohesion_Pa")[2], t.column("cohesion_Pa")[3]);
  EXPECT_EQ(t.attributes.at("replicates"), "1,2,1,1");  // one count per row where they differ
  EXPECT_EQ(t.attributes.at("kind"), "dissolution_weakening");
  // a level without the intact level's confinement cannot give its ratios
  std::vector<PointSummary> partial = {point(0, tri(0, 30e6, 8e9), {0, 0}), point(1, tri(1e6, 12e6, 5e9), {1, 1})};
  EXPECT_THROW(build_tables(info, "dissolution_weakening", partial), upscale::TableError);
  // without a dissolution axis
  SweepInfo plain = info;
  plain.axis_keys = {"bonds.tensile_strength", "test.confining_stress"};
  EXPECT_THROW(build_tables(plain, "dissolution_weakening", pts), upscale::TableError);
}

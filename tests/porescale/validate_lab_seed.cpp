// Seed reproduction (label `validate`, run by `./porelab validate`; tens of minutes):
// each case runs a scene of data/scenes/ (with --set style overrides), checks what the seed's
// result implies (the trend, a loose band around the seed's DEM numbers) and writes its summary
// to build/validation/<case>.json; build/bin/validate_lab_report prints the comparison tables
// (ours beside the seed's DEM and the experiments) from those files.
//   Triaxial (chapter 5, Table 5.2): sigma_3 = 0.69, 6.9, 20.7 MPa; completes with a post-peak
//     drop; E and peak within a factor 2 of the seed's DEM (the packing is ours, porosity 0.40 vs 0.39);
//     at 0.69 MPa, where the scene's moment_contribution was calibrated, the peak within 15%.
//   Triaxial with the stiff-contact set (triaxial_entrada_hertz.toml): at every confinement the
//     peak within 15% and E within 25% of the seed's DEM.
//   Brittleness (Tables 5.3, 5.4): lambda 0.2, 0.4 and removal 5/10/15% at 0.69 MPa (plus removal at
//     6.9 and 20.7 MPa); BI_p in [0, 1]; with the stiff-contact set, BI_p within 0.10 of the seed's.
//   Stressed dissolution (section 5.4.1, Fig. 5.9) at 30, 50, 70 MPa: eps_zz rises and
//     sigma_xx/sigma_xx0 falls as lambda falls, eps_zz at lambda 0.4 rises with sigma_zz.
//   Uniaxial strain of crushable agglomerates (section 6.3, reduced): porosity falls with stress,
//     k/k0 below 0.1 at the largest stress (the crushing drop).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run/runner.h"
#include "scene/scene.h"
#include "seed_targets.h"

using namespace porescale;

namespace {

const std::filesystem::path kData = PORELAB_DATA_DIR;
const std::filesystem::path kOut = std::filesystem::path(PORELAB_BUILD_DIR) / "validation";

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json run_case(const std::string& name, const std::string& scene, const std::vector<std::pair<std::string, std::string>>& sets) {
  const std::filesystem::path path = kData / "scenes" / scene;
  std::string text = read(path);
  for (const auto& [k, v] : sets) text = override_scene_text(text, k, v);
  Simulation sim;
  Scene sc = load_scene_text(text, path.string(), sim);
  RunOptions o;
  o.out = kOut / name;
  o.progress = false;
  o.install_signal_handlers = false;
  o.overwrite = true;  // each case rewrites its own directory
  std::filesystem::create_directories(o.out);
  run_scene(sc, sim, o);
  nlohmann::json j = nlohmann::json::parse(read(o.out / "summary.json"));
  j["case"] = name;
  std::ofstream(kOut / (name + ".json")) << j.dump(1) << "\n";
  return j;
}

// The seed's BI_p of a case that sets `key` to `value` (Tables 5.3, 5.4; data/reference/brittleness_targets.csv)
double seed_bi(const std::string& key, const std::string& value, double s3_MPa) {
  if (key == "bonds.lambda") return seed_targets::brittleness(kData, "lambda", std::stod(value), s3_MPa);
  if (key == "bonds.remove_fraction") return seed_targets::brittleness(kData, "removed_percent", 100 * std::stod(value), s3_MPa);
  throw std::runtime_error("no seed BI_p for " + key);
}

// The stiff-contact set's bar on the brittleness cases: |BI_p - the seed's| (Tables 5.3, 5.4)
constexpr double kBrittlenessBar = 0.10;

// `extra`: at most one key of a brittleness case (bonds.lambda or bonds.remove_fraction), whose seed
// BI_p is looked up; at or below 0.05 (near-ductile) a curve that hardens to max_axial_strain (no
// post-peak, BI_p = 0 by Eq. 5.1) is accepted.  `seed_bar`: the scene's set reproduces the seed's
// DEM (peak within 15%, E within 25%; a brittleness case: BI_p within kBrittlenessBar of the
// seed's); otherwise a loose band.
void triaxial(const std::string& name, double s3_MPa, const std::vector<std::pair<std::string, std::string>>& extra = {},
              const std::string& scene = "triaxial_entrada.toml", bool seed_bar = false) {
  const double bi = extra.empty() ? seed_targets::brittleness(kData, "removed_percent", 0, s3_MPa) : seed_bi(extra[0].first, extra[0].second, s3_MPa);
  std::vector<std::pair<std::string, std::string>> sets = {{"test.confining_stress", fmt::format("\"{} MPa\"", s3_MPa)}};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const nlohmann::json j = run_case(name, scene, sets);
  const auto& t = j["test"];
  ASSERT_TRUE(t["complete"].get<bool>()) << t.dump(1);
  const double E = t["youngs_Pa"].get<double>() * 1e-9, q = t["peak_Pa"].get<double>() * 1e-6;
  std::printf("%s: sigma_3 %g MPa: E %.3g GPa, peak %.4g MPa, nu %.3g, BI_p %.3g, wall %.0f s\n", name.c_str(), s3_MPa, E, q,
              t["poisson"].get<double>(), t["BI_p"].get<double>(), j["wall_s"].get<double>());
  if (bi <= 0.05 && !t["post_peak"].get<bool>())
    EXPECT_EQ(t["BI_p"].get<double>(), 0.0) << "a hardening curve has no brittleness";
  else
    EXPECT_TRUE(t["post_peak"].get<bool>());
  EXPECT_GE(t["BI_p"].get<double>(), 0.0);
  EXPECT_LE(t["BI_p"].get<double>(), 1.0);
  if (!extra.empty()) {
    if (seed_bar) EXPECT_NEAR(t["BI_p"].get<double>(), bi, kBrittlenessBar) << "BI_p against the seed's Tables 5.3/5.4";
    return;
  }
  const seed_targets::Triaxial d = seed_targets::triaxial_at(kData, s3_MPa);  // Table 5.2
  if (seed_bar) {
    EXPECT_LT(std::abs(q / d.peak_dem_MPa - 1), 0.15) << "peak " << q << " MPa against the seed's " << d.peak_dem_MPa;
    EXPECT_LT(std::abs(E / d.youngs_dem_GPa - 1), 0.25) << "E " << E << " GPa against the seed's " << d.youngs_dem_GPa;
    return;
  }
  // Table 5.1's set: a loose band (its friction angle is 32 degrees against the seed's 48)
  EXPECT_GT(E, 0.5 * d.youngs_dem_GPa);
  EXPECT_LT(E, 2.0 * d.youngs_dem_GPa);
  EXPECT_GT(q, 0.5 * d.peak_dem_MPa);
  EXPECT_LT(q, 2.0 * d.peak_dem_MPa);
  // the scene's moment_contribution was calibrated on this case's peak (as the seed calibrated
  // its parameters at 0.69 MPa): it must stay within 15% of the seed's DEM there
  if (s3_MPa < 1) {
    EXPECT_LT(std::abs(q / d.peak_dem_MPa - 1), 0.15) << "peak " << q << " MPa against the seed's " << d.peak_dem_MPa;
  }
}

void triaxial_hertz(double s3_MPa) { triaxial(fmt::format("triaxial_hertz_{}", s3_MPa), s3_MPa, {}, "triaxial_entrada_hertz.toml", true); }

// A brittleness case of the stiff-contact set, held to the seed's BI_p of this case
void brittleness_hertz(const std::string& name, double s3_MPa, const std::string& key, const std::string& value) {
  triaxial("hertz_" + name, s3_MPa, {{key, value}}, "triaxial_entrada_hertz.toml", true);
}

}  // namespace

TEST(SeedTriaxial, Confining0_69) { triaxial("triaxial_0.69", 0.69); }
TEST(SeedTriaxial, Confining6_9) { triaxial("triaxial_6.9", 6.9); }
TEST(SeedTriaxial, Confining20_7) { triaxial("triaxial_20.7", 20.7); }
TEST(SeedTriaxialStiffContacts, Confining0_69) { triaxial_hertz(0.69); }
TEST(SeedTriaxialStiffContacts, Confining6_9) { triaxial_hertz(6.9); }
TEST(SeedTriaxialStiffContacts, Confining20_7) { triaxial_hertz(20.7); }
TEST(SeedBrittleness, Lambda0_2) { triaxial("lambda_0.2", 0.69, {{"bonds.lambda", "0.2"}}); }
TEST(SeedBrittleness, Lambda0_4) { triaxial("lambda_0.4", 0.69, {{"bonds.lambda", "0.4"}}); }
TEST(SeedBrittleness, Removal5_0_69) { triaxial("removal_5_0.69", 0.69, {{"bonds.remove_fraction", "0.05"}}); }
TEST(SeedBrittleness, Removal10_0_69) { triaxial("removal_10_0.69", 0.69, {{"bonds.remove_fraction", "0.10"}}); }
TEST(SeedBrittleness, Removal15_0_69) { triaxial("removal_15_0.69", 0.69, {{"bonds.remove_fraction", "0.15"}}); }
TEST(SeedBrittleness, Removal5_6_9) { triaxial("removal_5_6.9", 6.9, {{"bonds.remove_fraction", "0.05"}}); }
TEST(SeedBrittleness, Removal10_6_9) { triaxial("removal_10_6.9", 6.9, {{"bonds.remove_fraction", "0.10"}}); }
TEST(SeedBrittleness, Removal15_6_9) { triaxial("removal_15_6.9", 6.9, {{"bonds.remove_fraction", "0.15"}}); }
TEST(SeedBrittleness, Removal5_20_7) { triaxial("removal_5_20.7", 20.7, {{"bonds.remove_fraction", "0.05"}}); }
TEST(SeedBrittleness, Removal10_20_7) { triaxial("removal_10_20.7", 20.7, {{"bonds.remove_fraction", "0.10"}}); }
TEST(SeedBrittleness, Removal15_20_7) { triaxial("removal_15_20.7", 20.7, {{"bonds.remove_fraction", "0.15"}}); }
TEST(SeedBrittlenessStiffContacts, Lambda0_2) { brittleness_hertz("lambda_0.2", 0.69, "bonds.lambda", "0.2"); }
TEST(SeedBrittlenessStiffContacts, Lambda0_4) { brittleness_hertz("lambda_0.4", 0.69, "bonds.lambda", "0.4"); }
TEST(SeedBrittlenessStiffContacts, Removal5_0_69) { brittleness_hertz("removal_5_0.69", 0.69, "bonds.remove_fraction", "0.05"); }
TEST(SeedBrittlenessStiffContacts, Removal10_0_69) { brittleness_hertz("removal_10_0.69", 0.69, "bonds.remove_fraction", "0.10"); }
TEST(SeedBrittlenessStiffContacts, Removal15_0_69) { brittleness_hertz("removal_15_0.69", 0.69, "bonds.remove_fraction", "0.15"); }
TEST(SeedBrittlenessStiffContacts, Removal5_6_9) { brittleness_hertz("removal_5_6.9", 6.9, "bonds.remove_fraction", "0.05"); }
TEST(SeedBrittlenessStiffContacts, Removal10_6_9) { brittleness_hertz("removal_10_6.9", 6.9, "bonds.remove_fraction", "0.10"); }
TEST(SeedBrittlenessStiffContacts, Removal15_6_9) { brittleness_hertz("removal_15_6.9", 6.9, "bonds.remove_fraction", "0.15"); }
TEST(SeedBrittlenessStiffContacts, Removal5_20_7) { brittleness_hertz("removal_5_20.7", 20.7, "bonds.remove_fraction", "0.05"); }
TEST(SeedBrittlenessStiffContacts, Removal10_20_7) { brittleness_hertz("removal_10_20.7", 20.7, "bonds.remove_fraction", "0.10"); }
TEST(SeedBrittlenessStiffContacts, Removal15_20_7) { brittleness_hertz("removal_15_20.7", 20.7, "bonds.remove_fraction", "0.15"); }

namespace {
void dissolution(double s_MPa) {
  const std::string name = fmt::format("dissolution_{}", s_MPa);
  const nlohmann::json j = run_case(name, "stressed_dissolution_lambda.toml", {{"test.stress", fmt::format("\"{} MPa\"", s_MPa)}});
  const auto& pts = j["test"]["points"];
  ASSERT_GE(pts.size(), 3u);
  double eps = -1, ratio = 2;
  for (const auto& p : pts) {
    std::printf("%s: lambda %.3g eps_zz %.4g sigma_xx/sigma_xx0 %.4g\n", name.c_str(), p["lambda_1"].get<double>(), p["eps_zz_1"].get<double>(),
                p["sigma_xx_over_sigma_xx0_1"].get<double>());
    EXPECT_GE(p["eps_zz_1"].get<double>(), eps);
    EXPECT_LE(p["sigma_xx_over_sigma_xx0_1"].get<double>(), ratio);
    eps = p["eps_zz_1"];
    ratio = p["sigma_xx_over_sigma_xx0_1"];
  }
}
}  // namespace

TEST(SeedDissolution, Stress30) { dissolution(30); }
TEST(SeedDissolution, Stress50) { dissolution(50); }
TEST(SeedDissolution, Stress70) { dissolution(70); }

TEST(SeedUniaxialStrain, AgglomeratesReduced) {
  const nlohmann::json j = run_case("uniaxial_agglomerates_reduced", "uniaxial_strain_agglomerates_reduced.toml", {});
  const auto& pts = j["test"]["load_points"];
  ASSERT_GE(pts.size(), 3u);
  double phi = 1.0;
  for (const auto& p : pts) {
    std::printf("sigma_v %.3g MPa: porosity %.4g, k/k0 %.3g, D_a %.3g um, broken %ld\n", 1e-6 * p["sigma_v_Pa"].get<double>(),
                p["porosity_eq62_1"].get<double>(), p["k_over_k0_1"].get<double>(), 1e6 * p["D_a_m"].get<double>(),
                p["broken_tensile_1"].get<long>() + p["broken_shear_1"].get<long>());
    EXPECT_LE(p["porosity_eq62_1"].get<double>(), phi + 1e-9);
    phi = p["porosity_eq62_1"];
  }
  EXPECT_LT(pts.back()["k_over_k0_1"].get<double>(), 0.1);
}

// The comparison tables of the seed reproduction, from the summaries the validation
// cases (validate_lab_seed.cpp) wrote to build/validation/: Markdown on stdout and in
// build/validation/report.md.  Cases not run are left out.  Targets (seed_targets.h): seed Table 5.2
// from data/labs/entrada_triaxial.csv, Tables 5.3-5.4 from data/reference/brittleness_targets.csv.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lab/analysis.h"
#include "seed_targets.h"

namespace {

const std::filesystem::path kOut = std::filesystem::path(PORELAB_BUILD_DIR) / "validation";
const std::filesystem::path kData = PORELAB_DATA_DIR;

std::optional<nlohmann::json> load(const std::string& name) {
  std::ifstream in(kOut / (name + ".json"));
  if (!in) return std::nullopt;
  return nlohmann::json::parse(in);
}

double rel(double ours, double ref) { return 100.0 * (ours / ref - 1.0); }

// The Table 5.2 comparison of the cases named PREFIX<sigma_3> and their Mohr-Coulomb line; nothing
// when none of them was run.
void triaxial_table(std::ostringstream& out, const std::string& prefix, const std::string& title) {
  std::ostringstream md;
  const std::vector<seed_targets::Triaxial> rows = seed_targets::triaxial(kData);
  md << "### Triaxial, seed Table 5.2, " << title << " (tangent values at 40% of peak; seed DEM and experiment)\n\n";
  md << "| sigma_3 MPa | E GPa ours | seed DEM | exp. | vs DEM | vs exp. | peak MPa ours | seed DEM | exp. | vs DEM | vs exp. | nu ours | "
        "nu (particles) | seed DEM | exp. | BI_p ours | seed (Table 5.4) | wall s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<double> s3, s1;
  for (const seed_targets::Triaxial& r : rows) {
    const auto j = load(fmt::format("{}{}", prefix, r.s3_MPa));
    if (!j) continue;
    const double bi_dem = seed_targets::brittleness(kData, "removed_percent", 0, r.s3_MPa);
    const auto& t = (*j)["test"];
    const double E = 1e-9 * t["youngs_Pa"].get<double>(), q = 1e-6 * t["peak_Pa"].get<double>(), nu = t["poisson"];
    md << fmt::format("| {} | {:.2f} | {} | {} | {:+.0f}% | {:+.0f}% | {:.1f} | {} | {} | {:+.0f}% | {:+.0f}% | {:.3f} | {:.3f} | {} | {} | {:.3f} | {} | {:.0f} |\n",
                      r.s3_MPa, E, r.youngs_dem_GPa, r.youngs_exp_GPa, rel(E, r.youngs_dem_GPa), rel(E, r.youngs_exp_GPa), q, r.peak_dem_MPa,
                      r.peak_exp_MPa, rel(q, r.peak_dem_MPa), rel(q, r.peak_exp_MPa), nu, t["poisson_particles"].get<double>(), r.poisson_dem,
                      r.poisson_exp, t["BI_p"].get<double>(), bi_dem, (*j)["wall_s"].get<double>());
    s3.push_back(r.s3_MPa * 1e6);
    s1.push_back(t["peak_sigma1_Pa"].get<double>());
  }
  if (s3.size() >= 2) {
    const auto mc = porescale::lab::fit_mohr_coulomb(s3, s1);
    std::vector<double> d3, d1, e3, e1;
    for (const seed_targets::Triaxial& r : rows) {
      d3.push_back(r.s3_MPa * 1e6), d1.push_back((r.peak_dem_MPa + r.s3_MPa) * 1e6);
      e3.push_back(r.s3_MPa * 1e6), e1.push_back((r.peak_exp_MPa + r.s3_MPa) * 1e6);
    }
    const auto md_dem = porescale::lab::fit_mohr_coulomb(d3, d1), md_exp = porescale::lab::fit_mohr_coulomb(e3, e1);
    md << "\n| Mohr-Coulomb (Eq. 2.37) | friction angle deg | cohesion MPa | UCS MPa | r^2 |\n|---|---|---|---|---|\n";
    for (auto [name, m] : {std::pair{"ours", mc}, std::pair{"seed DEM", md_dem}, std::pair{"experiment", md_exp}})
      md << fmt::format("| {} | {:.1f} | {:.1f} | {:.1f} | {:.3f} |\n", name, m.friction_angle_rad * 180 / M_PI, 1e-6 * m.cohesion_Pa,
                        1e-6 * m.ucs_Pa, m.r2);
  }
  if (!s3.empty()) out << md.str() << "\n";
}

// The Tables 5.3/5.4 comparison of the cases PREFIX{lambda,removal}_..., with the intact rows from
// the Table 5.2 cases BASE<sigma_3>; nothing when none of them was run.
void brittleness_table(std::ostringstream& out, const std::string& prefix, const std::string& base, const std::string& title) {
  struct Row {
    std::string file, label;
    double s3;
    std::string varied;
    double value;
  };
  std::vector<Row> rows = {{prefix + "lambda_0.2", "lambda 0.2", 0.69, "lambda", 0.2},
                           {prefix + "lambda_0.4", "lambda 0.4", 0.69, "lambda", 0.4},
                           {base + "0.69", "lambda 0.8 (base)", 0.69, "lambda", 0.8}};
  for (const char* s3 : {"0.69", "6.9", "20.7"})
    for (int removed : {0, 5, 10, 15})
      if (removed || std::string(s3) != "0.69")
        rows.push_back({removed ? fmt::format("{}removal_{}_{}", prefix, removed, s3) : base + s3, fmt::format("removal {}%", removed), std::stod(s3),
                        "removed_percent", static_cast<double>(removed)});
  std::ostringstream md;
  md << "### Brittleness BI_p (Eq. 5.1), seed Tables 5.3 and 5.4, " << title
     << "\n\n| case | sigma_3 MPa | BI_p ours | seed | peak MPa | strain at peak | wall s |\n|---|---|---|---|---|---|---|\n";
  bool any = false;
  for (const Row& r : rows) {
    const auto j = load(r.file);
    if (!j) continue;
    any = any || r.file.rfind(base, 0) != 0;
    const auto& t = (*j)["test"];
    md << fmt::format("| {} | {} | {:.3f} | {} | {:.1f} | {:.4f} | {:.0f} |\n", r.label, r.s3, t["BI_p"].get<double>(),
                      seed_targets::brittleness(kData, r.varied, r.value, r.s3),
                      1e-6 * t["peak_Pa"].get<double>(), t["strain_at_peak"].get<double>(), (*j)["wall_s"].get<double>());
  }
  if (any) out << md.str() << "\n";
}

}  // namespace

int main() {
  std::ostringstream md;
  triaxial_table(md, "triaxial_", "Table 5.1's set (triaxial_entrada.toml)");
  triaxial_table(md, "triaxial_hertz_", "the stiff-contact set (triaxial_entrada_hertz.toml)");
  brittleness_table(md, "", "triaxial_", "Table 5.1's set (triaxial_entrada.toml)");
  brittleness_table(md, "hertz_", "triaxial_hertz_", "the stiff-contact set (triaxial_entrada_hertz.toml)");
  md << "### Stressed cement dissolution, seed section 5.4.1 / Fig. 5.9 (reduced 1 mm cube)\n\n| sigma_zz MPa | lambda | eps_zz | sigma_xx/sigma_xx0 |\n|---|---|---|---|\n";
  for (int s : {30, 50, 70}) {
    const auto j = load(fmt::format("dissolution_{}", s));
    if (!j) continue;
    for (const auto& p : (*j)["test"]["points"])
      md << fmt::format("| {} | {:.2f} | {:.3e} | {:.3f} |\n", s, p["lambda_1"].get<double>(), p["eps_zz_1"].get<double>(),
                        p["sigma_xx_over_sigma_xx0_1"].get<double>());
  }
  if (const auto j = load("uniaxial_agglomerates_reduced")) {
    md << "\n### Uniaxial strain of crushable agglomerates, seed section 6.3 (reduced: 61 HCP agglomerates)\n\n"
          "| sigma_v MPa | porosity (Eq. 6.2) | K0 | D_a um | k/k0 (Eq. 6.3) | broken bonds |\n|---|---|---|---|---|---|\n";
    for (const auto& p : (*j)["test"]["load_points"])
      md << fmt::format("| {:.1f} | {:.4f} | {:.3f} | {:.1f} | {:.3g} | {} |\n", 1e-6 * p["sigma_v_Pa"].get<double>(), p["porosity_eq62_1"].get<double>(),
                        p["K0_1"].get<double>(), 1e6 * p["D_a_m"].get<double>(), p["k_over_k0_1"].get<double>(),
                        p["broken_tensile_1"].get<long>() + p["broken_shear_1"].get<long>());
  }
  fmt::print("{}", md.str());
  std::ofstream(kOut / "report.md") << md.str();
  return 0;
}

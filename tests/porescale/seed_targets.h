// The seed's targets of the lab validation, read from the project's data files, so that the cases
// (validate_lab_seed.cpp) and the report (validate_lab_report.cpp) compare against one source:
//   data/labs/entrada_triaxial.csv           seed Table 5.2: E, peak, nu per sigma_3 (experiment, seed DEM)
//   data/reference/brittleness_targets.csv   seed Tables 5.3, 5.4: BI_p per varied parameter, value, sigma_3
// A comma-separated file: '#' lines, a header, rows.  A missing file, column or row throws naming it.
#pragma once
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace seed_targets {

using Row = std::map<std::string, std::string>;

inline std::vector<Row> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path.string() + "'");
  std::vector<std::string> header;
  std::vector<Row> rows;
  auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  };
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line);
    if (header.empty()) {
      header = f;
      continue;
    }
    if (f.size() != header.size()) throw std::runtime_error("'" + path.string() + "': a row of " + std::to_string(f.size()) + " fields: " + line);
    Row r;
    for (size_t k = 0; k < f.size(); ++k) r[header[k]] = f[k];
    rows.push_back(r);
  }
  return rows;
}

inline const std::string& field(const Row& r, const std::string& column, const std::filesystem::path& path) {
  const auto it = r.find(column);
  if (it == r.end()) throw std::runtime_error("'" + path.string() + "' has no column '" + column + "'");
  return it->second;
}

inline double number(const Row& r, const std::string& column, const std::filesystem::path& path) { return std::stod(field(r, column, path)); }

inline bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

// seed Table 5.2 at one confinement
struct Triaxial {
  double s3_MPa, youngs_exp_GPa, youngs_dem_GPa, peak_exp_MPa, peak_dem_MPa, poisson_exp, poisson_dem;
};

inline std::vector<Triaxial> triaxial(const std::filesystem::path& data) {
  const auto path = data / "labs" / "entrada_triaxial.csv";
  std::vector<Triaxial> out;
  for (const Row& r : read_csv(path))
    out.push_back({number(r, "confining_stress_MPa", path), number(r, "youngs_exp_GPa", path), number(r, "youngs_dem_GPa", path),
                   number(r, "peak_exp_MPa", path), number(r, "peak_dem_MPa", path), number(r, "poisson_exp_1", path),
                   number(r, "poisson_dem_1", path)});
  return out;
}

inline Triaxial triaxial_at(const std::filesystem::path& data, double s3_MPa) {
  for (const Triaxial& t : triaxial(data))
    if (same(t.s3_MPa, s3_MPa)) return t;
  throw std::runtime_error("entrada_triaxial.csv has no row at sigma_3 = " + std::to_string(s3_MPa) + " MPa");
}

// the seed's BI_p with `varied` (lambda, removed_percent, E_b_GPa, ...) at `value`, at sigma_3
inline double brittleness(const std::filesystem::path& data, const std::string& varied, double value, double s3_MPa) {
  const auto path = data / "reference" / "brittleness_targets.csv";
  for (const Row& r : read_csv(path))
    if (field(r, "varied", path) == varied && same(number(r, "value", path), value) && same(number(r, "confining_MPa", path), s3_MPa))
      return number(r, "BI_p", path);
  throw std::runtime_error("'" + path.string() + "' has no row " + varied + " = " + std::to_string(value) + " at " + std::to_string(s3_MPa) + " MPa");
}

}  // namespace seed_targets

#include "lab_data.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "porelab/series.h"
#include "porelab/text_file.h"
#include "porelab/types.h"

namespace calibrate {

using porelab::Error;

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

bool column_unit(const std::string& unit, double& factor, porelab::Dimension& dimension) {
  if (unit == "1") {
    factor = 1;
    dimension = porelab::dim::none;
    return true;
  }
  if (unit == "percent") {
    factor = 0.01;
    dimension = porelab::dim::none;
    return true;
  }
  std::string expr = unit;
  for (size_t at; (at = expr.find("_per_")) != std::string::npos;) expr.replace(at, 5, "/");
  try {
    const porelab::Quantity q = porelab::parse_quantity("1 " + expr);
    factor = q.value;
    dimension = q.dimension;
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

const LabColumn& LabTable::column(const std::string& name) const {
  for (const auto& c : columns)
    if (c.name == name) return c;
  std::string names;
  for (const auto& c : columns) names += (names.empty() ? "" : ", ") + c.name;
  throw Error(fmt::format("{}: no column '{}' (columns: {})", path.string(), name, names));
}

bool LabTable::has(const std::string& name) const {
  for (const auto& c : columns)
    if (c.name == name) return true;
  return false;
}

LabTable read_lab_csv(const std::filesystem::path& path) {
  LabTable t;
  t.path = path;
  const std::string text = porelab::read_text_file(path, "lab data file");
  std::istringstream in(text);
  std::string line;
  size_t n = 0;
  std::vector<double> factor;
  while (std::getline(in, line)) {
    ++n;
    const std::string s = trim(line);
    if (s.empty()) continue;
    if (s[0] == '#') {
      t.notes.push_back(trim(s.substr(1)));
      continue;
    }
    const std::vector<std::string> cells = split(s);
    if (t.columns.empty()) {
      t.header_line = n;
      for (const auto& name : cells) {
        LabColumn c;
        c.name = name;
        double f = 1;
        const size_t us = name.rfind('_');
        if (name.empty() || us == std::string::npos || us == 0 || us + 1 == name.size())
          throw Error(fmt::format("{}:{}: column '{}' has no unit: a header names each column with its unit after the last '_' "
                                  "(e.g. peak_MPa, axial_strain_1, axial_strain_percent)",
                                  path.string(), n, name));
        // the unit with its "_per_" parts ("density_kg_per_m3" -> "kg/m3"), as series columns are named
        c.unit = porelab::series_unit(name);
        std::string suffix = c.unit;
        for (size_t at; (at = suffix.find('/')) != std::string::npos;) suffix.replace(at, 1, "_per_");
        c.quantity = name.size() > suffix.size() + 1 ? name.substr(0, name.size() - suffix.size() - 1) : name.substr(0, us);
        if (!column_unit(c.unit, f, c.dimension))
          throw Error(fmt::format("{}:{}: column '{}': '{}' is not a unit (write e.g. _Pa, _MPa, _1, _percent, _mm, _kN, _kg_per_m3)",
                                  path.string(), n, name, c.unit));
        for (const auto& other : t.columns)
          if (other.name == name) throw Error(fmt::format("{}:{}: column '{}' is given twice", path.string(), n, name));
        factor.push_back(f);
        t.columns.push_back(std::move(c));
      }
      continue;
    }
    if (cells.size() != t.columns.size())
      throw Error(fmt::format("{}:{}: {} values in the row, {} columns in the header", path.string(), n, cells.size(), t.columns.size()));
    for (size_t k = 0; k < cells.size(); ++k) {
      double v = 0;
      const char* b = cells[k].data();
      const char* e = b + cells[k].size();
      const auto [p, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || p != e || !std::isfinite(v))
        throw Error(fmt::format("{}:{}: column '{}': '{}' is not a finite number", path.string(), n, t.columns[k].name, cells[k]));
      t.columns[k].si.push_back(v * factor[k]);
    }
    t.row_lines.push_back(n);
  }
  if (t.columns.empty()) throw Error(fmt::format("{}: no header (a line of column names with units, e.g. axial_strain_1,deviatoric_stress_MPa)", path.string()));
  if (t.rows() == 0) throw Error(fmt::format("{}: no data rows after the header (line {})", path.string(), t.header_line));
  return t;
}

}  // namespace calibrate

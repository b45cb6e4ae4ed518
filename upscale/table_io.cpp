#include "table_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "porelab/h5.h"
#include "porelab/output_dir.h"
#include "porelab/resources.h"

namespace upscale {

std::string TableData::kind() const {
  auto it = attributes.find("kind");
  return it == attributes.end() ? std::string() : it->second;
}

const std::vector<double>& TableData::column(const std::string& c) const {
  auto it = columns.find(c);
  if (it == columns.end()) {
    std::string list;
    for (const auto& n : column_order) list += (list.empty() ? "" : ", ") + n;
    throw TableError(source + ": no column '" + c + "' (columns: " + list + ")");
  }
  return it->second;
}

namespace {

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string fmt_line(const std::filesystem::path& path, size_t line, const std::string& what) {
  return path.string() + ":" + std::to_string(line) + ": row " + what;
}

TableData read_csv(const std::filesystem::path& path) {
  porelab::require_file_size(path.string(), 256.0 * 1048576.0, "table file");
  std::ifstream in(path);
  if (!in) throw TableError(path.string() + ": cannot open table file");
  TableData t;
  t.name = path.stem().string();
  t.source = path.string();
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    line = trim(line);
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto eq = line.find('=');
      if (eq != std::string::npos) t.attributes[trim(line.substr(1, eq - 1))] = trim(line.substr(eq + 1));
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(trim(c));
    if (t.column_order.empty()) {
      t.column_order = cells;
      for (const auto& c : cells) t.columns[c];
      continue;
    }
    if (cells.size() != t.column_order.size())
      throw TableError(fmt_line(path, line_no, "has " + std::to_string(cells.size()) + " values, header names " +
                                                   std::to_string(t.column_order.size()) + " columns"));
    for (size_t k = 0; k < cells.size(); ++k) {
      char* end = nullptr;
      const double v = std::strtod(cells[k].c_str(), &end);
      if (cells[k].empty() || *end != '\0')
        throw TableError(fmt_line(path, line_no, "column '" + t.column_order[k] + "' value '" + cells[k] + "' is not a number"));
      if (!std::isfinite(v))
        throw TableError(fmt_line(path, line_no, "column '" + t.column_order[k] + "' value '" + cells[k] + "' is not finite"));
      t.columns[t.column_order[k]].push_back(v);
    }
  }
  if (t.column_order.empty()) throw TableError(path.string() + ": no header row");
  return t;
}

}  // namespace

namespace {

TableData read_h5(const std::filesystem::path& path, const std::string& name) {
  const porelab::h5::File f = porelab::h5::File::open(path);
  if (!f.exists("tables")) throw TableError(path.string() + ": no group /tables (docs/tables.md)");
  const porelab::h5::Group tables = f.group("tables");
  std::string n = name;
  if (n.empty()) {
    const auto children = tables.children();
    if (children.size() != 1)
      throw TableError(path.string() + ": holds " + std::to_string(children.size()) + " tables; name one");
    n = children[0];
  }
  if (!tables.exists(n)) throw TableError(path.string() + ": no table /tables/" + n);
  const porelab::h5::Group g = tables.group(n);
  g.verify_seal("table");
  TableData t;
  t.name = n;
  t.source = path.string() + ":/tables/" + n;
  for (const char* a : {"kind", "provenance", "stress_convention", "axis", "version"})
    if (g.has_attribute(a)) t.attributes[a] = g.string_attribute(a);
  std::vector<std::string> names = g.children();
  if (g.has_attribute("axis")) {
    // The axis first, then the values in stored (name) order.
    const std::string axis = g.string_attribute("axis");
    auto it = std::find(names.begin(), names.end(), axis);
    if (it != names.end()) std::rotate(names.begin(), it, it + 1);
  }
  for (const auto& c : names) {
    t.column_order.push_back(c);
    t.columns[c] = g.read<double>(c);
  }
  return t;
}

}  // namespace

TableData read_table(const std::filesystem::path& path, const std::string& name) {
  const std::string ext = path.extension().string();
  if (ext == ".csv") return read_csv(path);
  if (ext == ".h5" || ext == ".hdf5") return read_h5(path, name);
  throw TableError(path.string() + ": table files are .csv or .h5");
}

void write_table_csv(const TableData& t, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw TableError(path.string() + ": cannot write");
  for (const auto& [k, v] : t.attributes) out << "# " << k << " = " << v << "\n";
  for (size_t c = 0; c < t.column_order.size(); ++c) out << (c ? "," : "") << t.column_order[c];
  out << "\n";
  out.precision(17);
  const size_t rows = t.column_order.empty() ? 0 : t.column(t.column_order[0]).size();
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < t.column_order.size(); ++c) out << (c ? "," : "") << t.column(t.column_order[c])[r];
    out << "\n";
  }
  out.flush();
  if (!out) throw TableError(path.string() + ": cannot write: " + (errno ? std::strerror(errno) : "write failed"));
}

void write_table_h5(const TableData& t, const std::filesystem::path& path) { write_tables_h5({t}, path); }

void write_tables_h5(const std::vector<TableData>& tables, const std::filesystem::path& path) {
  for (size_t a = 0; a < tables.size(); ++a)
    for (size_t b = a + 1; b < tables.size(); ++b)
      if (tables[a].name == tables[b].name) throw TableError(path.string() + ": two tables named '" + tables[a].name + "'");
  porelab::TempPath tmp(path);
  porelab::h5::File f = porelab::h5::File::create(tmp.path());
  porelab::h5::Group group = f.create_group("tables");
  for (const TableData& t : tables) {
    porelab::h5::Group g = group.create_group(t.name);
    for (const auto& [k, v] : t.attributes) g.set_attribute(k, v);
    if (!t.column_order.empty()) g.set_attribute("axis", t.column_order[0]);
    for (const auto& c : t.column_order) g.write(c, t.column(c));
    g.seal();
  }
  f.close();
  tmp.commit();
}

void write_rocktab(const TableData& t, double vertical_stress_Pa, double biot, double initial_effective_stress_Pa,
                   const std::filesystem::path& path) {
  const auto& s = t.column("effective_stress_Pa");
  std::vector<double> pv, tm;
  if (t.has("pv_multiplier") && t.has("trans_multiplier")) {
    pv = t.column("pv_multiplier");
    tm = t.column("trans_multiplier");
  } else {
    const Table1D phi("porosity", s, t.column("porosity"), false, Interpolation::monotone_cubic);
    const Table1D k("permeability_m2", s, t.column("permeability_m2"), false, Interpolation::monotone_cubic, true);
    const double phi0 = phi(initial_effective_stress_Pa), k0 = k(initial_effective_stress_Pa);
    for (size_t r = 0; r < s.size(); ++r) {
      pv.push_back(t.column("porosity")[r] / phi0);
      tm.push_back(t.column("permeability_m2")[r] / k0);
    }
  }
  std::ofstream out(path);
  if (!out) throw TableError(path.string() + ": cannot write");
  out << "-- ROCKTAB from porelab table '" << t.name << "' (" << t.source << ")\n"
      << "-- pore pressure p = (sigma_v - sigma'_v)/alpha, sigma_v = " << vertical_stress_Pa << " Pa, alpha = " << biot
      << "\n-- columns: pressure (barsa, METRIC), pore-volume multiplier, transmissibility multiplier\n-- (table rows whose effective stress exceeds sigma_v, i.e. p <= 0, are left out)\nROCKTAB\n";
  out.precision(10);
  // Increasing pressure = decreasing effective stress.
  for (size_t r = s.size(); r-- > 0;) {
    const double p = (vertical_stress_Pa - s[r]) / biot;
    if (p <= 0) continue;  // effective stress above sigma_v: no pore pressure maps there
    out << "  " << p / 1e5 << "  " << pv[r] << "  " << tm[r] << "\n";
  }
  out << "/\n";
  out.flush();
  if (!out) throw TableError(path.string() + ": cannot write: " + (errno ? std::strerror(errno) : "write failed"));
}

TableData read_rocktab(const std::filesystem::path& path, double vertical_stress_Pa, double biot, double porosity_ref,
                       double permeability_ref_m2) {
  porelab::require_file_size(path.string(), 64.0 * 1048576.0, "ROCKTAB file");
  std::ifstream in(path);
  if (!in) throw TableError(path.string() + ": cannot open ROCKTAB file");
  std::vector<std::array<double, 3>> rows;
  bool in_table = false;
  size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (const auto c = line.find("--"); c != std::string::npos) line.resize(c);
    line = trim(line);
    if (line.empty()) continue;
    if (!in_table) {
      in_table = line == "ROCKTAB";
      continue;
    }
    if (line[0] == '/') break;
    std::istringstream ss(line);
    std::array<double, 3> r{};
    if (!(ss >> r[0] >> r[1] >> r[2]))
      throw TableError(fmt_line(path, line_no, "needs pressure, pore-volume and transmissibility multipliers"));
    rows.push_back(r);
    if (line.back() == '/') break;
  }
  if (rows.size() < 2) throw TableError(path.string() + ": no ROCKTAB table with at least 2 rows");
  TableData t;
  t.name = path.stem().string();
  t.source = path.string();
  t.attributes["kind"] = "uniaxial_strain";
  t.attributes["provenance"] = "ROCKTAB " + path.string();
  t.column_order = {"effective_stress_Pa", "porosity", "permeability_m2", "pv_multiplier", "trans_multiplier"};
  for (size_t k = rows.size(); k-- > 0;) {  // decreasing pressure = increasing effective stress
    t.columns["effective_stress_Pa"].push_back(vertical_stress_Pa - biot * rows[k][0] * 1e5);
    t.columns["porosity"].push_back(porosity_ref * rows[k][1]);
    t.columns["permeability_m2"].push_back(permeability_ref_m2 * rows[k][2]);
    t.columns["pv_multiplier"].push_back(rows[k][1]);
    t.columns["trans_multiplier"].push_back(rows[k][2]);
  }
  return t;
}

}  // namespace upscale

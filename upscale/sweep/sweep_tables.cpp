#include "sweep/sweep_tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

namespace upscale::sweep {

namespace {

using nlohmann::json;

std::string point_name(const PointSummary& p) { return fmt::format("point {:04d}", p.index); }

// A finite number at obj[key]; `where` names it for the message.
double number(const json& obj, const char* key, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key) || !obj[key].is_number())
    throw TableError(fmt::format("{}: summary test has no number '{}'", where, key));
  const double x = obj[key].get<double>();
  if (!std::isfinite(x)) throw TableError(fmt::format("{}: summary test '{}' is not finite", where, key));
  return x;
}

const json& records(const PointSummary& p, const char* key) {
  if (!p.test.contains(key) || !p.test[key].is_array() || p.test[key].empty())
    throw TableError(fmt::format("{}: summary test has no '{}' (did the test finish?)", point_name(p), key));
  return p.test[key];
}

bool agree(double a, double b, double rel) { return a == b || std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)); }

// A column read from each record: value(record, where).
struct Column {
  std::string name;
  std::function<double(const json&, const std::string&)> value;
};

Column from(const std::string& name, const char* key) {
  return {name, [key](const json& r, const std::string& where) { return number(r, key, where); }};
}

// Rows from per-replicate record lists of equal length: the axis (checked to agree across
// replicates within `axis_tolerance`, first replicate's value kept), then each column's mean and,
// after all means, the _std columns.
TableData table_from_records(const std::string& name, const std::vector<PointSummary>& reps,
                             const std::vector<std::vector<const json*>>& recs, const Column& axis, double axis_tolerance,
                             const std::vector<Column>& columns) {
  TableData t;
  t.name = name;
  t.source = name;
  const size_t rows = recs[0].size();
  for (size_t k = 1; k < recs.size(); ++k)
    if (recs[k].size() != rows)
      throw TableError(fmt::format("table '{}': {} has {} rows but {} has {} (replicates must record the same points)", name,
                                   point_name(reps[k]), recs[k].size(), point_name(reps[0]), rows));
  t.column_order.push_back(axis.name);
  for (const auto& c : columns) t.column_order.push_back(c.name);
  for (const auto& c : columns) t.column_order.push_back(c.name + "_std");
  for (const auto& c : t.column_order) t.columns[c];
  for (size_t r = 0; r < rows; ++r) {
    const std::string where0 = fmt::format("{} row {}", point_name(reps[0]), r);
    const double x = axis.value(*recs[0][r], where0);
    for (size_t k = 1; k < recs.size(); ++k) {
      const double xk = axis.value(*recs[k][r], fmt::format("{} row {}", point_name(reps[k]), r));
      if (!agree(x, xk, axis_tolerance))
        throw TableError(fmt::format("table '{}': the replicates' {} differ at row {}: {} in {}, {} in {} (replicates must record the same points)",
                                     name, axis.name, r, x, point_name(reps[0]), xk, point_name(reps[k])));
    }
    t.columns[axis.name].push_back(x);
    for (const auto& c : columns) {
      std::vector<double> v;
      for (size_t k = 0; k < recs.size(); ++k) v.push_back(c.value(*recs[k][r], fmt::format("{} row {}", point_name(reps[k]), r)));
      const MeanStd m = mean_std(v);
      t.columns[c.name].push_back(m.mean);
      t.columns[c.name + "_std"].push_back(m.std);
    }
  }
  t.attributes["replicates"] = std::to_string(reps.size());
  return t;
}

std::string g17(double x) { return fmt::format("{}", x); }  // shortest text that reads back exactly

// The part of a table name from an axis key or value: letters, digits, '.', '+', '-'; the rest '_'.
std::string name_part(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
    if (keep) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

}  // namespace

MeanStd mean_std(const std::vector<double>& v) {
  if (v.empty()) throw TableError("mean of no values");
  double sum = 0.0;
  for (const double x : v) sum += x;
  MeanStd m;
  m.mean = sum / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (const double x : v) ss += (x - m.mean) * (x - m.mean);
    m.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return m;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& s3, const std::vector<double>& s1) {
  if (s3.size() != s1.size() || s3.size() < 2) throw TableError("Mohr-Coulomb fit: needs >= 2 (sigma_3, sigma_1) pairs");
  const double n = static_cast<double>(s3.size());
  double mx = 0, my = 0;
  for (size_t k = 0; k < s3.size(); ++k) {
    mx += s3[k] / n;
    my += s1[k] / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t k = 0; k < s3.size(); ++k) {
    sxx += (s3[k] - mx) * (s3[k] - mx);
    sxy += (s3[k] - mx) * (s1[k] - my);
    syy += (s1[k] - my) * (s1[k] - my);
  }
  if (sxx <= 0) throw TableError("Mohr-Coulomb fit: needs >= 2 distinct confinements");
  MohrCoulombFit f;
  f.q = sxy / sxx;
  f.ucs_Pa = my - f.q * mx;
  f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  if (f.q <= 0) throw TableError(fmt::format("Mohr-Coulomb fit: slope q = {:.6g} <= 0 (peak strength falls with confinement)", f.q));
  f.friction_angle_deg = std::asin((f.q - 1) / (f.q + 1)) * 180.0 / std::numbers::pi;
  f.cohesion_Pa = f.ucs_Pa / (2.0 * std::sqrt(f.q));
  return f;
}

void check_increasing_axis(const TableData& t) {
  if (t.column_order.empty()) throw TableError(fmt::format("table '{}' has no columns", t.name));
  const std::string& axis = t.column_order[0];
  const auto& x = t.column(axis);
  for (size_t r = 1; r < x.size(); ++r)
    if (!(x[r] > x[r - 1]))
      throw TableError(fmt::format("table '{}': axis {} is not strictly increasing: row {} = {} after row {} = {} (docs/tables.md needs strictly "
                                   "increasing, unique axis values)",
                                   t.name, axis, r, x[r], r - 1, x[r - 1]));
}

TableData uniaxial_strain_table(const std::string& name, const std::vector<PointSummary>& reps, bool unloading) {
  if (reps.empty()) throw TableError(fmt::format("table '{}': no finished point", name));
  std::vector<std::vector<const json*>> recs;
  for (const auto& p : reps) {
    std::vector<const json*> r;
    for (const auto& rec : records(p, unloading ? "unload_points" : "load_points")) r.push_back(&rec);
    if (unloading) std::reverse(r.begin(), r.end());  // unloading lowers the stress: rows in increasing stress
    recs.push_back(std::move(r));
  }
  // rock porosity with cement (seed Eq. 4.3), where the summaries record it
  bool cement = true;
  for (const auto& r : recs) cement = cement && !r.empty() && r[0]->contains("porosity_with_cement_1");
  std::vector<Column> columns = {
      from("porosity", "porosity_eq62_1"),
      from("strain_zz", "eps_zz_1"),
      from("permeability_m2", "permeability_m2"),
      from("k_over_k0", "k_over_k0_1"),
      from("k0_ratio", "K0_1"),
      from("grain_size_m", "D_a_m"),
      {"broken_bonds", [](const json& r, const std::string& w) { return number(r, "broken_tensile_1", w) + number(r, "broken_shear_1", w); }},
  };
  if (cement) columns.insert(columns.begin() + 1, from("porosity_with_cement", "porosity_with_cement_1"));
  // the axis: the stress each point is recorded for (identical across replicates, whose time steps
  // differ), or, in summaries without it, the servo target
  const bool nominal = std::all_of(recs.begin(), recs.end(), [](const auto& r) {
    return std::all_of(r.begin(), r.end(), [](const json* x) { return x->contains("sigma_nominal_Pa") && (*x)["sigma_nominal_Pa"].is_number(); });
  });
  TableData t = table_from_records(name, reps, recs, from("effective_stress_Pa", nominal ? "sigma_nominal_Pa" : "sigma_target_Pa"), 0.0, columns);
  // Multipliers against the loading's first row (the seated state), from the mean columns.
  double phi0 = 0, k0 = 0, s0 = 0;
  {
    std::vector<double> phi, k;
    for (const auto& p : reps) {
      const json& first = records(p, "load_points")[0];
      phi.push_back(number(first, "porosity_eq62_1", point_name(p) + " load point 0"));
      k.push_back(number(first, "permeability_m2", point_name(p) + " load point 0"));
      s0 = t.column("effective_stress_Pa")[0];
    }
    phi0 = mean_std(phi).mean;
    k0 = mean_std(k).mean;
  }
  if (!(phi0 > 0) || !(k0 > 0)) throw TableError(fmt::format("table '{}': the reference porosity and permeability must be > 0", name));
  const auto std_begin = t.column_order.begin() + 1 + static_cast<long>(columns.size());
  t.column_order.insert(std_begin, {"pv_multiplier", "trans_multiplier"});
  for (const double phi : t.columns["porosity"]) t.columns["pv_multiplier"].push_back(phi / phi0);
  for (const double k : t.columns["permeability_m2"]) t.columns["trans_multiplier"].push_back(k / k0);
  t.attributes["reference_effective_stress_Pa"] = g17(s0);
  t.attributes["porosity_source"] = "DEM, seed Eq. 6.2: phi = (phi_0 - eps_zz) / (1 - eps_zz)";
  if (cement)
    t.attributes["porosity_with_cement_source"] = reps[0].test.value("porosity_with_cement_mapping", "seed Eq. 4.3 (lab/uniaxial_strain.h)");
  t.attributes["permeability_m2_source"] =
      "Kozeny-Carman, seed Eq. 6.3: k = D_a^2 phi^3 / (150 (1 - phi)^2), D_a seed Eq. 6.4 (grain_size_m), phi = porosity";
  check_increasing_axis(t);
  return t;
}

TableData stressed_dissolution_table(const std::string& name, const std::vector<PointSummary>& reps) {
  if (reps.empty()) throw TableError(fmt::format("table '{}': no finished point", name));
  const json& first = records(reps[0], "points")[0];
  const bool lambda = first.contains("lambda_1");
  std::vector<std::vector<const json*>> recs;
  for (const auto& p : reps) {
    std::vector<const json*> r;
    for (const auto& rec : records(p, "points")) r.push_back(&rec);
    if (lambda) std::reverse(r.begin(), r.end());  // the test lowers lambda: rows in increasing lambda
    recs.push_back(std::move(r));
  }
  const Column axis = lambda ? from("lambda", "lambda_1") : from("removed_fraction", "V_diss_1");
  TableData t = table_from_records(name, reps, recs, axis, 1e-9,
                                   {from("strain_zz", "eps_zz_1"), from("sigma_xx_over_initial", "sigma_xx_over_sigma_xx0_1")});
  check_increasing_axis(t);
  return t;
}

TableData triaxial_strength_table(const std::string& name, const std::vector<std::vector<PointSummary>>& rows_in) {
  if (rows_in.empty()) throw TableError(fmt::format("table '{}': no finished point", name));
  const std::vector<Column> columns = {from("peak_Pa", "peak_Pa"),           from("residual_Pa", "residual_Pa"),
                                       from("youngs_Pa", "youngs_Pa"),       from("poisson", "poisson"),
                                       from("strain_at_peak", "strain_at_peak"), from("BI_p", "BI_p")};
  TableData t;
  t.name = name;
  t.source = name;
  t.column_order.push_back("sigma3_Pa");
  for (const auto& c : columns) t.column_order.push_back(c.name);
  for (const auto& c : columns) t.column_order.push_back(c.name + "_std");
  for (const auto& c : t.column_order) t.columns[c];
  // rows in increasing confinement
  std::vector<std::pair<double, const std::vector<PointSummary>*>> rows;
  for (const auto& reps : rows_in) {
    if (reps.empty()) continue;
    const double s3 = number(reps[0].test, "confining_stress_Pa", point_name(reps[0]));
    for (const auto& p : reps)
      if (number(p.test, "confining_stress_Pa", point_name(p)) != s3)
        throw TableError(fmt::format("table '{}': the replicates' confining stresses differ: {} in {}, {} in {}", name, s3,
                                     point_name(reps[0]), number(p.test, "confining_stress_Pa", point_name(p)), point_name(p)));
    rows.push_back({s3, &reps});
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string counts;
  for (const auto& [s3, reps] : rows) {
    t.columns["sigma3_Pa"].push_back(s3);
    for (const auto& c : columns) {
      std::vector<double> v;
      for (const auto& p : *reps) v.push_back(c.value(p.test, point_name(p)));
      const MeanStd m = mean_std(v);
      t.columns[c.name].push_back(m.mean);
      t.columns[c.name + "_std"].push_back(m.std);
    }
    counts += (counts.empty() ? "" : ",") + std::to_string(reps->size());
  }
  check_increasing_axis(t);
  // one count when every row has the same number of replicates, else one per row
  bool uniform = true;
  for (const auto& [s3, reps] : rows) uniform = uniform && reps->size() == rows[0].second->size();
  t.attributes["replicates"] = uniform ? std::to_string(rows[0].second->size()) : counts;
  if (rows.size() >= 2) {
    std::vector<double> s1;
    for (size_t r = 0; r < rows.size(); ++r) s1.push_back(t.columns["peak_Pa"][r] + t.columns["sigma3_Pa"][r]);
    const MohrCoulombFit f = fit_mohr_coulomb(t.columns["sigma3_Pa"], s1);
    t.attributes["ucs_Pa"] = g17(f.ucs_Pa);
    t.attributes["cohesion_Pa"] = g17(f.cohesion_Pa);
    t.attributes["friction_angle_deg"] = g17(f.friction_angle_deg);
    t.attributes["mohr_coulomb_r2"] = g17(f.r2);
    t.attributes["mohr_coulomb"] = "least-squares line sigma_1 = ucs_Pa + q sigma_3 through the mean peaks (sigma_1 = peak_Pa + sigma3_Pa), "
                                   "q = (1 + sin phi)/(1 - sin phi), cohesion = ucs / (2 sqrt q)";
  } else {
    t.attributes["mohr_coulomb"] = "no fit: fewer than 2 confinements";
  }
  return t;
}

namespace {

// The points grouped by key(point), groups and their keys in order of first appearance.
template <class F>
auto group_by(const std::vector<PointSummary>& pts, F key) {
  using Key = decltype(key(pts[0]));
  std::pair<std::vector<Key>, std::vector<std::vector<PointSummary>>> out;
  auto& [keys, groups] = out;
  for (const auto& p : pts) {
    const Key k = key(p);
    auto it = std::find(keys.begin(), keys.end(), k);
    if (it == keys.end()) {
      keys.push_back(k);
      groups.emplace_back();
      it = keys.end() - 1;
    }
    groups[static_cast<size_t>(it - keys.begin())].push_back(p);
  }
  return out;
}

// The points split by their value on axis `a` (in point order); all in one group for a < 0.
std::vector<std::vector<PointSummary>> by_value(const std::vector<PointSummary>& pts, long a) {
  return group_by(pts, [a](const PointSummary& p) { return a >= 0 ? p.value[static_cast<size_t>(a)] : size_t{0}; }).second;
}

const char* dissolution_axis_name(const std::string& key) {
  return key == "bonds.lambda" ? "lambda" : key == "bonds.remove_fraction" ? "removed_fraction" : nullptr;
}

}  // namespace

TableData dissolution_weakening_table(const std::string& name, const std::string& axis, const std::vector<DissolutionLevel>& levels_in) {
  if (axis != "lambda" && axis != "removed_fraction")
    throw TableError(fmt::format("table '{}': dissolution axis '{}' (lambda or removed_fraction)", name, axis));
  std::vector<DissolutionLevel> levels;
  for (const auto& l : levels_in)
    if (!l.rows.empty()) levels.push_back(l);
  if (levels.empty()) throw TableError(fmt::format("table '{}': no finished point", name));
  std::stable_sort(levels.begin(), levels.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
  for (size_t k = 1; k < levels.size(); ++k)
    if (!(levels[k].value > levels[k - 1].value))
      throw TableError(fmt::format("table '{}': {} = {} appears twice (the axis must have unique values)", name, axis, levels[k].value));
  // each level's rows over sigma_3 (means, _std, Mohr-Coulomb line), one table per level
  std::vector<TableData> per;
  bool fit = true;
  for (const auto& l : levels) {
    per.push_back(triaxial_strength_table(name, l.rows));
    fit = fit && per.back().attributes.count("friction_angle_deg");
  }
  // the least dissolved level: the largest lambda, or the smallest removed fraction
  const TableData& intact = axis == "lambda" ? per.back() : per.front();
  const double intact_value = axis == "lambda" ? levels.back().value : levels.front().value;
  const std::vector<std::string> strength = {"peak_Pa", "residual_Pa", "youngs_Pa", "poisson", "strain_at_peak", "BI_p"};
  TableData t;
  t.name = name;
  t.source = name;
  t.column_order = {axis, "sigma3_Pa"};
  for (const auto& c : strength) t.column_order.push_back(c);
  for (const char* c : {"peak_over_intact", "residual_over_intact", "youngs_over_intact"}) t.column_order.push_back(c);
  if (fit)
    for (const char* c : {"ucs_Pa", "cohesion_Pa", "friction_angle_deg"}) t.column_order.push_back(c);
  for (const auto& c : strength) t.column_order.push_back(c + "_std");
  for (const auto& c : t.column_order) t.columns[c];
  std::vector<size_t> counts;
  for (size_t k = 0; k < levels.size(); ++k) {
    const TableData& l = per[k];
    const auto& s3 = l.column("sigma3_Pa");
    for (size_t r = 0; r < s3.size(); ++r) {
      // the intact row at the same confinement
      const auto& is3 = intact.column("sigma3_Pa");
      const auto at = std::find(is3.begin(), is3.end(), s3[r]);
      if (at == is3.end())
        throw TableError(fmt::format("table '{}': {} = {} has sigma_3 = {} Pa, which the least dissolved level ({} = {}) lacks (the ratios need it)",
                                     name, axis, levels[k].value, s3[r], axis, intact_value));
      const size_t ir = static_cast<size_t>(at - is3.begin());
      t.columns[axis].push_back(levels[k].value);
      t.columns["sigma3_Pa"].push_back(s3[r]);
      for (const auto& c : strength) {
        t.columns[c].push_back(l.column(c)[r]);
        t.columns[c + "_std"].push_back(l.column(c + "_std")[r]);
      }
      t.columns["peak_over_intact"].push_back(l.column("peak_Pa")[r] / intact.column("peak_Pa")[ir]);
      t.columns["residual_over_intact"].push_back(l.column("residual_Pa")[r] / intact.column("residual_Pa")[ir]);
      t.columns["youngs_over_intact"].push_back(l.column("youngs_Pa")[r] / intact.column("youngs_Pa")[ir]);
      if (fit)
        for (const char* c : {"ucs_Pa", "cohesion_Pa", "friction_angle_deg"}) t.columns[c].push_back(std::stod(l.attributes.at(c)));
    }
    // the replicate count of each row, in the rows' order (increasing sigma_3)
    std::vector<std::pair<double, size_t>> sized;
    for (const auto& reps : levels[k].rows) sized.emplace_back(number(reps[0].test, "confining_stress_Pa", point_name(reps[0])), reps.size());
    std::stable_sort(sized.begin(), sized.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& z : sized) counts.push_back(z.second);
  }
  // one count when every row has the same number of replicates, else one per row
  std::string listed;
  for (const size_t c : counts) listed += (listed.empty() ? "" : ",") + std::to_string(c);
  const bool uniform = std::all_of(counts.begin(), counts.end(), [&](size_t c) { return c == counts[0]; });
  t.attributes["replicates"] = uniform ? std::to_string(counts[0]) : listed;
  t.attributes["axes"] = axis + ",sigma3_Pa";
  t.attributes["intact"] = fmt::format("{} = {} (the least dissolved level): the *_over_intact columns divide by its row at the same sigma3_Pa", axis,
                                       g17(intact_value));
  t.attributes["mohr_coulomb"] =
      fit ? "per dissolution level: least-squares line sigma_1 = ucs_Pa + q sigma_3 through that level's mean peaks, q = (1 + sin phi)/(1 - sin phi), "
            "cohesion = ucs / (2 sqrt q) (the same on every row of the level)"
          : "no fit: a dissolution level has fewer than 2 confinements";
  return t;
}

std::vector<TableData> build_tables(const SweepInfo& sweep, const std::string& kind, const std::vector<PointSummary>& finished) {
  // The table's own axes among the sweep axes (triaxial_strength: test.confining_stress;
  // dissolution_weakening: that and its dissolution axis, bonds.lambda or bonds.remove_fraction).
  long own = -1, level = -1;
  if (kind == "triaxial_strength" || kind == "dissolution_weakening")
    for (size_t a = 0; a < sweep.axis_keys.size(); ++a) {
      if (sweep.axis_keys[a] == "test.confining_stress") own = static_cast<long>(a);
      if (kind == "dissolution_weakening" && dissolution_axis_name(sweep.axis_keys[a])) level = static_cast<long>(a);
    }
  if (kind == "dissolution_weakening" && level < 0)
    throw TableError("dissolution_weakening needs a sweep axis on bonds.lambda or bonds.remove_fraction");
  // Group the points by the values of the other axes (in point order).
  const auto [keys, groups] = group_by(finished, [&](const PointSummary& p) {
    std::vector<size_t> key;
    for (size_t a = 0; a < p.value.size(); ++a)
      if (static_cast<long>(a) != own && static_cast<long>(a) != level) key.push_back(p.value[a]);
    return key;
  });
  std::vector<TableData> out;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::string suffix, values;
    for (size_t a = 0, k = 0; a < sweep.axis_keys.size(); ++a) {
      if (static_cast<long>(a) == own || static_cast<long>(a) == level) continue;
      const std::string& v = sweep.axis_values[a][keys[g][k++]];
      suffix += "_" + name_part(sweep.axis_keys[a]) + "_" + name_part(v);
      values += fmt::format("{}{} = {}", values.empty() ? "" : "; ", sweep.axis_keys[a], v);
    }
    std::vector<TableData> made;
    const auto& pts = groups[g];
    if (kind == "uniaxial_strain") {
      made.push_back(uniaxial_strain_table(kind + suffix, pts, false));
      bool unloads = true;
      for (const auto& p : pts) unloads = unloads && p.test.contains("unload_points") && !p.test["unload_points"].empty();
      if (unloads) made.push_back(uniaxial_strain_table(kind + "_unloading" + suffix, pts, true));
    } else if (kind == "stressed_dissolution") {
      made.push_back(stressed_dissolution_table(kind + suffix, pts));
    } else if (kind == "triaxial_strength") {
      made.push_back(triaxial_strength_table(kind + suffix, by_value(pts, own)));
    } else if (kind == "dissolution_weakening") {
      std::vector<DissolutionLevel> levels;
      for (auto& at_level : by_value(pts, level)) {
        const size_t v = at_level[0].value[static_cast<size_t>(level)];
        const double x = sweep.axis_si.at(static_cast<size_t>(level)).at(v);
        if (!std::isfinite(x))
          throw TableError(fmt::format("dissolution_weakening: {} = {} is not a number", sweep.axis_keys[static_cast<size_t>(level)],
                                       sweep.axis_values[static_cast<size_t>(level)][v]));
        levels.push_back({x, by_value(at_level, own)});
      }
      made.push_back(dissolution_weakening_table(kind + suffix, dissolution_axis_name(sweep.axis_keys[static_cast<size_t>(level)]), levels));
    } else {
      throw TableError(fmt::format("unknown table kind '{}'", kind));
    }
    for (auto& t : made) {
      std::string hashes;
      for (const auto& p : pts) hashes += (hashes.empty() ? "" : ",") + p.scene_sha256;
      t.attributes["kind"] = kind;
      t.attributes["axis"] = t.column_order[0];
      t.attributes["provenance"] = fmt::format("porescale sweep {}: {} points, {} replicates", sweep.name, pts.size(), sweep.replicates);
      t.attributes["sweep"] = json(sweep.text).dump();
      t.attributes["point_sha256"] = hashes;
      t.attributes["porelab_version"] = sweep.porelab_version;
      t.attributes["version"] = sweep.porelab_version;
      t.attributes["commit"] = sweep.commit;
      t.attributes["created"] = sweep.created;
      t.attributes["stress_convention"] = "compression positive" + std::string(kind == "uniaxial_strain" ? "; effective_stress_Pa is the vertical effective stress" : "");
      if (!values.empty()) t.attributes["sweep_values"] = values;
      t.source = t.name;
      out.push_back(std::move(t));
    }
  }
  // names unique (distinct values can share a name part: "2 MPa" and "2_MPa")
  for (size_t a = 0; a < out.size(); ++a)
    for (size_t b = a + 1; b < out.size(); ++b)
      if (out[a].name == out[b].name) out[b].name += fmt::format("_{}", b);
  return out;
}

}  // namespace upscale::sweep

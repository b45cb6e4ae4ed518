#include "calibration_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <toml.hpp>

#include "lab_data.h"
#include "minimize.h"
#include "porelab/series.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"
#include "porelab/types.h"
#include "scene/scene.h"

namespace calibrate {

using porelab::Error;
using porelab::TomlTable;
namespace fs = std::filesystem;

double Parameter::to_unit(double x) const {
  return log ? std::log(x / lower) / std::log(upper / lower) : (x - lower) / (upper - lower);
}

double Parameter::from_unit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  return log ? lower * std::pow(upper / lower, u) : lower + u * (upper - lower);
}

std::string toml_number(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::vector<double> CalibrationFile::starts() const {
  std::vector<double> x;
  for (const auto& p : parameters) x.push_back(p.start);
  return x;
}

std::string CalibrationFile::scene_text(size_t test, size_t level, const std::vector<double>& x) const {
  std::string text = tests[test].level_text.at(level);
  if (level < fidelities.size())
    for (const auto& s : fidelities[level].set) text = porescale::override_scene_text(text, s.key, s.toml);
  for (size_t j = 0; j < parameters.size(); ++j) text = porescale::override_scene_text(text, parameters[j].key, toml_number(x[j]));
  return text;
}

namespace {

// The report's unit suffix of a dimension ("Pa", "1", "kg_per_m3").
std::string unit_suffix(const porelab::Dimension& d) {
  if (d == porelab::dim::none) return "1";
  std::string u = porelab::si_unit(d);
  std::string out;
  for (char c : u) {
    if (c == '/') out += "_per_";
    else if (c == '^' || c == ' ') continue;
    else out += c;
  }
  return out;
}

// A bound or start: a quantity string (any dimension) or a plain SI number (dimensionless).
double any_quantity(const TomlTable& t, const std::string& key, porelab::Dimension& d) {
  const toml::value* v = t.raw(key);
  if (!v) t.fail(key, "required (a number, or a quantity with its unit such as \"4 GPa\")");
  if (v->is_integer()) {
    d = porelab::dim::none;
    return static_cast<double>(v->as_integer());
  }
  if (v->is_floating()) {
    d = porelab::dim::none;
    if (!std::isfinite(v->as_floating())) t.fail(key, "must be finite");
    return v->as_floating();
  }
  if (!v->is_string()) t.fail(key, "expected a number or a quantity string such as \"4 GPa\"");
  try {
    const porelab::Quantity q = porelab::parse_quantity(v->as_string().str);
    d = q.dimension;
    return q.value;
  } catch (const std::invalid_argument& e) {
    t.fail(key, e.what());
  }
}

// The "section.key" = value entries of an inline table (or a [set] section), in file order.
std::vector<SceneSet> scene_sets(const TomlTable& owner, const std::string& key, const toml::value& table) {
  std::vector<SceneSet> out;
  if (!table.is_table()) owner.fail(key, "expected a table of \"section.key\" = value");
  for (const auto& k : porelab::keys_in_file_order(table)) {
    const toml::value& v = table.as_table().at(k);
    if (k.find('.') == std::string::npos || k.front() == '.' || k.back() == '.')
      owner.fail(key, fmt::format("'{}' is not a scene key \"section.key\"", k));
    if (k == "run.seed" && !v.is_integer()) owner.fail(key, "run.seed must be an integer");
    out.push_back({k, porelab::toml_value_text(v), v.location().line()});
  }
  return out;
}

double positive(const TomlTable& t, const std::string& key, double fallback) {
  const double v = t.quantity(key, porelab::dim::none, fallback);
  t.require(v > 0 && std::isfinite(v), key, "must be > 0");
  return v;
}

// The dimension a summary quantity's name carries in its suffix (none without a unit suffix).
porelab::Dimension quantity_dimension(const std::string& quantity) {
  double f = 1;
  porelab::Dimension d = porelab::dim::none;
  try {
    if (column_unit(porelab::series_unit(quantity), f, d) && f == 1) return d;
  } catch (const Error&) {
  }
  return porelab::dim::none;
}

// A lab file named by `file`; its errors as the key's.
LabTable lab_file(const TomlTable& t, const fs::path& f) {
  try {
    return read_lab_csv(f);
  } catch (const Error& e) {
    t.fail("file", e.what());
  }
}

// A test's scene text from `scene`: the file with [set], then the test's own set; errors as the
// key's of `where` (the test, or the level that names the scene).
std::string base_text(const CalibrationFile& c, const Test& test, const fs::path& scene, const TomlTable& where, const std::string& key,
                      const TomlTable& top) {
  std::string text;
  try {
    text = porelab::read_text_file(scene, "scene");
  } catch (const Error& e) {
    where.fail(key, e.what());
  }
  auto apply = [&](const SceneSet& s, const TomlTable& at, const std::string& at_key) {
    try {
      text = porescale::override_scene_text(text, s.key, s.toml);
    } catch (const Error& e) {
      at.fail(at_key, fmt::format("cannot set '{}' in the scene '{}' (test '{}'): {}", s.key, scene.string(), test.name, e.what()));
    }
  };
  for (const auto& s : c.fixed) apply(s, top, "set");
  for (const auto& s : test.set) apply(s, where, key == "scene" ? "set" : key);
  return text;
}

}  // namespace

CalibrationFile read_calibration(const fs::path& path) {
  CalibrationFile c;
  c.path = path;
  const std::string file = path.string();
  c.text = porelab::read_text_file(path, "calibration file");
  const toml::value root = porelab::parse_toml(c.text, file);
  const TomlTable top(root, file, "");
  const TomlTable cal = top.table("calibration");
  const std::vector<TomlTable> params = top.tables("parameter"), tests = top.tables("test"), targets = top.tables("target"),
                               curves = top.tables("curve"), fidelities = top.tables("fidelity");
  const toml::value* set_v = top.raw("set");
  top.finish();
  auto rel = [&](const std::string& p) { return (fs::path(p).is_absolute() ? fs::path(p) : path.parent_path() / p).lexically_normal(); };

  // [calibration]
  c.name = cal.string("name", path.stem().string());
  const std::string base_scene = cal.string("scene", "");
  CalibrationOptions& o = c.options;
  try {
    o.algorithm = nlopt_algorithm_name(cal.string("algorithm", "bobyqa"));
  } catch (const OptimizerError& e) {
    cal.fail("algorithm", e.what());
  }
  o.starts = cal.integer_in("starts", 1, 1, 1000, "local runs of a multi-start");
  o.seed = cal.integer_in("seed", 1, 0, 1L << 40);
  o.max_evaluations = cal.integer_in("max_evaluations", 60, 1, 1000000);
  o.xtol = positive(cal, "xtol", 1e-3);
  cal.require(o.xtol < 1, "xtol", "a fraction of each parameter's range: must be < 1");
  o.initial_step = positive(cal, "initial_step", 0.1);
  cal.require(o.initial_step <= 0.5, "initial_step", "a fraction of each parameter's range: must be <= 0.5");
  o.ftol_abs = cal.quantity("ftol_abs", porelab::dim::none, 0.0);
  cal.require(o.ftol_abs >= 0, "ftol_abs", "must be >= 0");
  o.stop_objective = cal.quantity("stop_objective", porelab::dim::none, 0.0);
  cal.require(o.stop_objective >= 0, "stop_objective", "must be >= 0 (the objective is a sum of squares)");
  o.jacobian_step = positive(cal, "jacobian_step", 0.05);
  cal.require(o.jacobian_step <= 0.5, "jacobian_step", "a relative change: must be <= 0.5");
  o.refine = cal.string("refine", "local");
  if (o.refine != "local" && o.refine != "space_mapping") cal.fail("refine", "expected \"local\" or \"space_mapping\"");
  if (o.refine == "space_mapping" && fidelities.empty())
    cal.fail("refine", "space_mapping corrects a coarse model by the full one: give a [[fidelity]] level");
  o.jobs = cal.integer_in("jobs", 1, 1, 256, "lab runs at once");
  o.threads = cal.integer_in("threads", 0, 0, 1024, "engine threads per run (0: cores / jobs)");
  cal.finish();
  if (is_global_algorithm(o.algorithm) && o.starts > 1)
    cal.fail("starts", fmt::format("{} is a global algorithm (it does not start from a point); give starts = 1", o.algorithm));

  // [set]
  if (set_v) c.fixed = scene_sets(top, "set", *set_v);

  // [[parameter]]
  if (params.empty()) throw Error(fmt::format("{}: no [[parameter]] (give at least one free scene key)", file));
  for (const auto& t : params) {
    Parameter p;
    p.key = t.string("key");
    p.line = t.raw("key")->location().line();
    if (p.key.find('.') == std::string::npos) t.fail("key", "expected a scene key \"section.key\"");
    if (p.key == "run.seed" || p.key == "test.kind") t.fail("key", "cannot be a free parameter");
    porelab::Dimension dl, du, ds;
    p.lower = any_quantity(t, "lower", dl);
    p.upper = any_quantity(t, "upper", du);
    if (!(dl == du)) t.fail("upper", fmt::format("has dimension {}, lower has {}", du.str(), dl.str()));
    if (!(p.lower < p.upper)) t.fail("upper", fmt::format("must be above lower ({} SI); the bounds are inverted or equal", p.lower));
    const std::string scale = t.string("scale", "linear");
    if (scale != "linear" && scale != "log") t.fail("scale", "expected \"linear\" or \"log\"");
    p.log = scale == "log";
    if (p.log && !(p.lower > 0)) t.fail("lower", "a log scale needs lower > 0");
    if (t.has("start")) {
      p.start = any_quantity(t, "start", ds);
      if (!(ds == dl)) t.fail("start", fmt::format("has dimension {}, the bounds have {}", ds.str(), dl.str()));
      if (p.start < p.lower || p.start > p.upper) t.fail("start", "must lie within [lower, upper]");
    } else {
      p.start = p.log ? std::sqrt(p.lower * p.upper) : 0.5 * (p.lower + p.upper);
    }
    t.finish();
    p.dimension = dl;
    p.unit = unit_suffix(dl);
    p.column = p.key;
    std::replace(p.column.begin(), p.column.end(), '.', '_');
    p.column += "_" + p.unit;
    for (const auto& q : c.parameters)
      if (q.key == p.key) t.fail("key", fmt::format("is a parameter twice (also at line {})", q.line));
    for (const auto& f : c.fixed)
      if (f.key == p.key) t.fail("key", fmt::format("is also fixed in [set] (line {})", f.line));
    c.parameters.push_back(std::move(p));
  }

  // [[test]]
  if (tests.empty()) throw Error(fmt::format("{}: no [[test]] (give at least one lab run)", file));
  for (const auto& t : tests) {
    Test test;
    test.name = t.string("name");
    test.line = t.raw("name")->location().line();
    for (const auto& other : c.tests)
      if (other.name == test.name) t.fail("name", fmt::format("is the name of another test (line {})", other.line));
    const std::string scene = t.string("scene", base_scene);
    if (scene.empty()) t.fail("scene", "no scene: give [calibration] scene or this test's scene");
    test.scene_path = rel(scene);
    const std::string role = t.string("role", "fit");
    if (role != "fit" && role != "predict") t.fail("role", "expected \"fit\" or \"predict\"");
    test.predict = role == "predict";
    if (const toml::value* s = t.raw("set")) test.set = scene_sets(t, "set", *s);
    t.finish();
    test.text = base_text(c, test, test.scene_path, t, "scene", top);
    for (const auto& p : c.parameters) {
      try {
        (void)porescale::override_scene_text(test.text, p.key, toml_number(p.start));
      } catch (const Error& e) {
        throw Error(fmt::format("{}:{}: [[parameter]] key '{}': cannot set it in the scene '{}' of test '{}': {}", file, p.line, p.key,
                                test.scene_path.string(), test.name, e.what()));
      }
    }
    c.tests.push_back(std::move(test));
  }
  auto test_index = [&](const TomlTable& t) {
    const std::string name = t.string("test");
    std::string names;
    for (size_t k = 0; k < c.tests.size(); ++k) {
      if (c.tests[k].name == name) return k;
      names += (names.empty() ? "'" : ", '") + c.tests[k].name + "'";
    }
    t.fail("test", "names no [[test]] (tests: " + names + ")");
  };

  // [[target]]
  for (const auto& t : targets) {
    Target g;
    g.test = test_index(t);
    g.line = t.raw("test")->location().line();
    g.quantity = t.string("quantity");
    g.dimension = quantity_dimension(g.quantity);
    g.uncertainty = positive(t, "uncertainty", 0.05);
    g.weight = positive(t, "weight", 1.0);
    if (t.has("value")) {
      if (t.has("file")) t.fail("file", "give value or file, not both");
      g.value = t.quantity("value", g.dimension);
      g.source = "value";
    } else {
      if (!t.has("file")) t.fail("value", "required (or file, column and row)");
      const fs::path f = rel(t.string("file"));
      const LabTable lab = lab_file(t, f);
      const std::string column = t.string("column");
      if (!lab.has(column)) t.fail("column", fmt::format("'{}' has no such column", f.string()));
      const LabColumn& col = lab.column(column);
      if (!(col.dimension == g.dimension))
        t.fail("column", fmt::format("'{}' has dimension {}, the quantity '{}' has {}", column, col.dimension.str(), g.quantity, g.dimension.str()));
      const toml::value* row = t.raw("row");
      size_t match = lab.rows();
      if (!row) {
        if (lab.rows() != 1) t.fail("row", fmt::format("required: '{}' has {} rows (row = {{ column = value }} picks one)", f.string(), lab.rows()));
        match = 0;
      } else {
        if (!row->is_table() || row->as_table().size() != 1) t.fail("row", "expected one { column = value } (the row whose value matches)");
        const auto& [rc, rv] = *row->as_table().begin();
        if (!lab.has(rc)) t.fail("row", fmt::format("'{}' has no column '{}'", f.string(), rc));
        const LabColumn& key = lab.column(rc);
        double want = 0;
        if (rv.is_string()) {
          try {
            want = porelab::parse_quantity(rv.as_string().str, key.dimension);
          } catch (const std::invalid_argument& e) {
            t.fail("row", e.what());
          }
        } else if (rv.is_integer() || rv.is_floating()) {
          double factor = 1;
          porelab::Dimension d;
          column_unit(key.unit, factor, d);
          want = (rv.is_integer() ? static_cast<double>(rv.as_integer()) : rv.as_floating()) * factor;  // in the column's unit
        } else {
          t.fail("row", "the value must be a number (in the column's unit) or a quantity string");
        }
        for (size_t r = 0; r < lab.rows(); ++r)
          if (std::abs(key.si[r] - want) <= 1e-9 * std::max(std::abs(want), 1e-300)) {
            if (match != lab.rows()) t.fail("row", fmt::format("matches two rows of '{}' (lines {} and {})", f.string(), lab.row_lines[match], lab.row_lines[r]));
            match = r;
          }
        if (match == lab.rows()) t.fail("row", fmt::format("matches no row of '{}'", f.string()));
      }
      g.value = col.si[match];
      g.source = fmt::format("{} line {} column {}", f.string(), lab.row_lines[match], column);
    }
    if (!(g.value != 0)) t.fail("value", "a target of 0 has no relative uncertainty; give a non-zero value");
    t.finish();
    c.targets.push_back(std::move(g));
  }

  // [[curve]]
  for (const auto& t : curves) {
    Curve cv;
    cv.test = test_index(t);
    cv.line = t.raw("test")->location().line();
    const fs::path f = rel(t.string("file"));
    const LabTable lab = lab_file(t, f);
    cv.source = f.string();
    cv.lab_x = t.string("x");
    cv.lab_y = t.string("y");
    for (const char* k : {"x", "y"})
      if (!lab.has(t.string(k))) t.fail(k, fmt::format("'{}' has no such column", f.string()));
    const LabColumn &cx = lab.column(cv.lab_x), &cy = lab.column(cv.lab_y);
    cv.series_x = t.string("series_x", cx.quantity + "_" + unit_suffix(cx.dimension));
    cv.series_y = t.string("series_y", cy.quantity + "_" + unit_suffix(cy.dimension));
    if (!(quantity_dimension(cv.series_x) == cx.dimension)) t.fail("series_x", fmt::format("its unit does not match the lab column '{}'", cv.lab_x));
    if (!(quantity_dimension(cv.series_y) == cy.dimension)) t.fail("series_y", fmt::format("its unit does not match the lab column '{}'", cv.lab_y));
    cv.x = cx.si;
    cv.y = cy.si;
    if (lab.rows() < 2) t.fail("file", "a curve needs at least two rows");
    for (size_t r = 1; r < cv.x.size(); ++r)
      if (!(cv.x[r] > cv.x[r - 1])) t.fail("x", fmt::format("the lab abscissa must increase (line {} of '{}')", lab.row_lines[r], f.string()));
    double ymax = 0;
    for (double y : cv.y) ymax = std::max(ymax, std::abs(y));
    if (!(ymax > 0)) t.fail("y", "the lab curve is zero everywhere");
    cv.uncertainty = positive(t, "uncertainty", 0.05);
    cv.weight = positive(t, "weight", 1.0);
    t.finish();
    c.curves.push_back(std::move(cv));
  }

  // every fit test has data, and some test is fitted
  bool any_fit = false;
  for (size_t k = 0; k < c.tests.size(); ++k) {
    const bool data = std::any_of(c.targets.begin(), c.targets.end(), [&](const Target& g) { return g.test == k; }) ||
                      std::any_of(c.curves.begin(), c.curves.end(), [&](const Curve& cv) { return cv.test == k; });
    if (!data)
      throw Error(fmt::format("{}:{}: [[test]] '{}' has no [[target]] or [[curve]] (nothing to {} it against)", file, c.tests[k].line, c.tests[k].name,
                              c.tests[k].predict ? "predict" : "fit"));
    any_fit = any_fit || !c.tests[k].predict;
  }
  if (!any_fit) throw Error(fmt::format("{}: every [[test]] has role \"predict\"; at least one must be fitted", file));

  // [[fidelity]]
  for (const auto& t : fidelities) {
    Fidelity fl;
    fl.name = t.string("name");
    fl.line = t.raw("name")->location().line();
    if (fl.name == "full") t.fail("name", "\"full\" is the level of the tests as given (the last one); name the coarse level otherwise");
    for (const auto& other : c.fidelities)
      if (other.name == fl.name) t.fail("name", fmt::format("is the name of another level (line {})", other.line));
    if (t.has("scene")) fl.scene_path = rel(t.string("scene"));
    const toml::value* s = t.raw("set");
    if (!s && fl.scene_path.empty()) t.fail("set", "required (or scene): what makes this level coarse");
    if (s) fl.set = scene_sets(t, "set", *s);
    fl.max_evaluations = t.integer_in("max_evaluations", 1, 1000000);
    fl.initial_step = positive(t, "initial_step", c.options.initial_step);
    t.require(fl.initial_step <= 0.5, "initial_step", "a fraction of each parameter's range: must be <= 0.5");
    t.finish();
    for (auto& test : c.tests) {
      test.level_path.push_back(fl.scene_path.empty() ? test.scene_path : fl.scene_path);
      test.level_text.push_back(fl.scene_path.empty() ? test.text : base_text(c, test, fl.scene_path, t, "scene", top));
    }
    for (const auto& ss : fl.set) {
      for (const auto& p : c.parameters)
        if (p.key == ss.key) t.fail("set", fmt::format("'{}' is a free parameter", ss.key));
      for (const auto& test : c.tests) {
        try {
          (void)porescale::override_scene_text(test.level_text.back(), ss.key, ss.toml);
        } catch (const Error& e) {
          t.fail("set", fmt::format("cannot set '{}' in the scene of test '{}': {}", ss.key, test.name, e.what()));
        }
      }
    }
    c.fidelities.push_back(std::move(fl));
  }
  for (auto& test : c.tests) {  // the full level
    test.level_path.push_back(test.scene_path);
    test.level_text.push_back(test.text);
  }
  return c;
}

void check_scenes(const CalibrationFile& c) {
  const std::string file = c.path.string();
  // every test at every level with the parameters at their starts; then each parameter at each
  // bound (the others at their start) in the first test's full-level scene (a key's range does not
  // depend on the test or the level, and the full scenes are the ones a range refers to)
  struct Case {
    size_t test, level;
    std::vector<double> x;
    size_t parameter;  // the one at a bound (parameters.size(): none)
    const char* bound;
  };
  std::vector<Case> cases;
  for (size_t k = 0; k < c.tests.size(); ++k)
    for (size_t level = 0; level < c.levels(); ++level)
      if (!c.tests[k].predict || level + 1 == c.levels()) cases.push_back({k, level, c.starts(), c.parameters.size(), "start"});
  for (size_t j = 0; j < c.parameters.size(); ++j)
    for (const bool upper : {false, true}) {
      std::vector<double> x = c.starts();
      x[j] = upper ? c.parameters[j].upper : c.parameters[j].lower;
      cases.push_back({0, c.levels() - 1, x, j, upper ? "upper" : "lower"});
    }
  for (const Case& cs : cases) {
    const std::string text = c.scene_text(cs.test, cs.level, cs.x);
    try {
      porescale::Simulation sim;
      (void)porescale::load_scene_text(text, c.scene_path(cs.test, cs.level).string(), sim);
    } catch (const std::exception& e) {
      const std::string what = e.what();
      const std::string at = fmt::format("test '{}'{}", c.tests[cs.test].name, c.fidelities.empty() ? "" : ", level " + c.level_name(cs.level));
      auto about = [&](const std::string& key) {
        const size_t dot = key.find('.');
        return what.find("[" + key.substr(0, dot)) != std::string::npos && what.find("key '" + key.substr(dot + 1) + "'") != std::string::npos;
      };
      if (cs.parameter < c.parameters.size() && about(c.parameters[cs.parameter].key))
        throw Error(fmt::format("{}:{}: [[parameter]] key '{}' {} = {}: the scene refuses it ({}): {}", file, c.parameters[cs.parameter].line,
                                c.parameters[cs.parameter].key, cs.bound, toml_number(cs.x[cs.parameter]), at, what));
      for (const auto& p : c.parameters)
        if (about(p.key))
          throw Error(fmt::format("{}:{}: [[parameter]] key '{}' start = {}: the scene refuses it ({}): {}", file, p.line, p.key,
                                  toml_number(p.start), at, what));
      throw Error(fmt::format("{}: the scene of {} refuses it: {}", file, at, what));
    }
  }
}

}  // namespace calibrate

#include "sweep/sweep_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <toml.hpp>

#include "porelab/sha256.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"
#include "porelab/types.h"
#include "porelab/units.h"
#include "scene/scene.h"

namespace upscale::sweep {

using porelab::Error;

namespace {

nlohmann::json to_json(const toml::value& v) {
  if (v.is_string()) return v.as_string().str;
  if (v.is_integer()) return static_cast<int64_t>(v.as_integer());
  if (v.is_floating()) return v.as_floating();
  if (v.is_boolean()) return v.as_boolean();
  if (v.is_array()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v.as_array()) a.push_back(to_json(e));
    return a;
  }
  return porelab::toml_value_text(v);  // tables, dates: their text
}

// A number in SI from a plain number (taken as SI, as the scene does) or a quantity string;
// `dimension` receives the string's dimension (untouched for a plain number).
std::optional<double> si_value(const toml::value& v, std::optional<porelab::Dimension>& dimension, bool& mixed) {
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (v.is_floating()) return v.as_floating();
  if (!v.is_string()) return std::nullopt;
  try {
    const porelab::Quantity q = porelab::parse_quantity(v.as_string().str);
    if (dimension && !(*dimension == q.dimension)) mixed = true;
    dimension = q.dimension;
    return q.value;
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

const toml::value* find(const toml::value& table, const std::string& key) {
  if (!table.is_table()) return nullptr;
  const auto& t = table.as_table();
  auto it = t.find(key);
  return it == t.end() ? nullptr : &it->second;
}

}  // namespace

std::string Sweep::describe(const Point& p) const {
  std::string s;
  for (size_t a = 0; a < axes.size(); ++a) s += fmt::format("{}{} = {}", s.empty() ? "" : ", ", axes[a].key, axes[a].values[p.value[a]].toml);
  if (replicates > 1) s += fmt::format("{}replicate {}", s.empty() ? "" : ", ", p.replicate);
  return s.empty() ? "the base scene" : s;
}

Sweep read_sweep(const std::filesystem::path& path) {
  Sweep s;
  s.path = path;
  const std::string file = path.string();
  s.text = porelab::read_text_file(path, "sweep file");
  const toml::value root = porelab::parse_toml(s.text, file);
  const porelab::TomlTable top(root, file, "");
  const porelab::TomlTable sweep = top.table("sweep");
  const std::optional<porelab::TomlTable> axes_table = top.optional_table("axes");
  const std::optional<porelab::TomlTable> set_table = top.optional_table("set");
  top.finish();
  const toml::value& sweep_v = root.as_table().at("sweep");

  s.name = sweep.string("name", path.stem().string());
  const std::string scene = sweep.string("scene");
  s.replicates = sweep.integer_in("replicates", 1, 1, kMaxReplicates, "packing seeds per point");
  const toml::value* tables_v = sweep.has("tables") ? find(sweep_v, "tables") : nullptr;
  sweep.finish();

  // The base scene, with the [set] overrides.
  s.scene_path = std::filesystem::path(scene).is_absolute() ? std::filesystem::path(scene) : path.parent_path() / scene;
  std::string base;
  try {
    base = porelab::read_text_file(s.scene_path, "base scene");
  } catch (const Error& e) {
    sweep.fail("scene", e.what());
  }
  if (set_table) {
    const toml::value& set_v = root.as_table().at("set");
    for (const auto& key : porelab::keys_in_file_order(set_v)) {
      set_table->has(key);
      const toml::value& v = set_v.as_table().at(key);
      if (key == "run.seed" && !v.is_integer()) set_table->fail(key, "expected an integer (the seed of replicate 0)");
      FixedValue f{key, porelab::toml_value_text(v), v.location().line()};
      try {
        base = porescale::override_scene_text(base, key, f.toml);
      } catch (const Error& e) {
        set_table->fail(key, fmt::format("cannot set it in the base scene '{}': {}", s.scene_path.string(), e.what()));
      }
      s.set.push_back(std::move(f));
    }
    set_table->finish();
  }
  const toml::value base_v = [&] {
    try {
      return porelab::parse_toml(base, s.scene_path.string());
    } catch (const Error& e) {
      sweep.fail("scene", e.what());
    }
  }();
  const toml::value* test = find(base_v, "test");
  if (!test || !test->is_table())
    sweep.fail("scene", fmt::format("the base scene '{}' has no [test] section (a sweep runs lab tests)", s.scene_path.string()));
  const toml::value* kind = find(*test, "kind");
  if (!kind || !kind->is_string()) sweep.fail("scene", fmt::format("the base scene '{}' has no [test] kind", s.scene_path.string()));
  s.test_kind = kind->as_string().str;
  const toml::value* run = find(base_v, "run");
  if (!run || !run->is_table())
    sweep.fail("scene", fmt::format("the base scene '{}' has no [run] section (the replicates' seeds are set there)", s.scene_path.string()));
  int64_t base_seed = 0;
  if (const toml::value* seed = find(*run, "seed")) {
    if (!seed->is_integer() || seed->as_integer() < 0)
      sweep.fail("scene", fmt::format("the base scene '{}' has a [run] seed that is not an integer >= 0", s.scene_path.string()));
    base_seed = seed->as_integer();
  }

  // Tables.
  std::string known;
  for (const auto& k : kTableKinds) known += fmt::format("{}{} (test kind {})", known.empty() ? "" : ", ", k.table, k.test_kind);
  if (tables_v) {
    if (!tables_v->is_array() || tables_v->as_array().empty()) sweep.fail("tables", "expected a non-empty array of table kinds: " + known);
    for (const auto& t : tables_v->as_array()) {
      if (!t.is_string()) sweep.fail("tables", "expected an array of strings (table kinds: " + known + ")");
      s.tables.push_back(t.as_string().str);
    }
  } else {
    for (const auto& k : kTableKinds)
      if (s.test_kind == k.test_kind) s.tables.push_back(k.table);
    if (s.tables.empty())
      sweep.fail("scene", fmt::format("the base scene's test kind '{}' makes no table (table kinds: {})", s.test_kind, known));
  }
  for (size_t k = 0; k < s.tables.size(); ++k) {
    const auto* kind_of = std::find_if(std::begin(kTableKinds), std::end(kTableKinds), [&](const TableKind& t) { return s.tables[k] == t.table; });
    if (kind_of == std::end(kTableKinds)) sweep.fail("tables", fmt::format("unknown table kind '{}' (known: {})", s.tables[k], known));
    if (s.test_kind != kind_of->test_kind)
      sweep.fail("tables", fmt::format("table '{}' needs a base test of kind '{}'; the base scene '{}' is a '{}' test", s.tables[k],
                                       kind_of->test_kind, s.scene_path.string(), s.test_kind));
    if (std::find(s.tables.begin(), s.tables.begin() + static_cast<long>(k), s.tables[k]) != s.tables.begin() + static_cast<long>(k))
      sweep.fail("tables", fmt::format("table '{}' is named twice", s.tables[k]));
  }

  // Axes.
  if (axes_table) {
    const toml::value& axes_v = root.as_table().at("axes");
    for (const auto& key : porelab::keys_in_file_order(axes_v)) {
      axes_table->has(key);
      const toml::value& v = axes_v.as_table().at(key);
      if (key == "run.seed") axes_table->fail(key, "the seed is not an axis: give [sweep] replicates (seeds [run] seed + 0, 1, ...)");
      if (key == "test.kind") axes_table->fail(key, "the test kind cannot vary in a sweep (one sweep file per kind)");
      if (!v.is_array()) axes_table->fail(key, "expected an array of values (in order)");
      if (v.as_array().empty()) axes_table->fail(key, "the axis is empty (give at least one value)");
      Axis axis{key, v.location().line(), {}};
      std::optional<porelab::Dimension> dimension;
      bool numeric = true, mixed = false;
      for (const auto& e : v.as_array()) {
        AxisValue av{porelab::toml_value_text(e), to_json(e), si_value(e, dimension, mixed)};
        numeric = numeric && av.si.has_value();
        axis.values.push_back(std::move(av));
      }
      const auto& vals = axis.values;
      for (size_t a = 0; a < vals.size(); ++a)
        for (size_t b = a + 1; b < vals.size(); ++b) {
          const bool same = (numeric && !mixed) ? *vals[a].si == *vals[b].si : vals[a].toml == vals[b].toml;
          if (same) axes_table->fail(key, fmt::format("values {} and {} ({} and {}) are the same point", a + 1, b + 1, vals[a].toml, vals[b].toml));
        }
      if (numeric && !mixed && vals.size() > 2) {
        const bool up = *vals[1].si > *vals[0].si;
        for (size_t a = 1; a < vals.size(); ++a)
          if ((*vals[a].si > *vals[a - 1].si) != up)
            axes_table->fail(key, fmt::format("numeric values must be strictly increasing or strictly decreasing; value {} ({}) breaks the order",
                                              a + 1, vals[a].toml));
      }
      try {
        (void)porescale::override_scene_text(base, key, vals[0].toml);
      } catch (const Error& e) {
        axes_table->fail(key, fmt::format("cannot set it in the base scene '{}': {}", s.scene_path.string(), e.what()));
      }
      s.axes.push_back(std::move(axis));
    }
    axes_table->finish();
  }
  if (std::find(s.tables.begin(), s.tables.end(), "dissolution_weakening") != s.tables.end()) {
    const auto dissolving = std::find_if(s.axes.begin(), s.axes.end(), [](const Axis& a) { return a.key == "bonds.lambda" || a.key == "bonds.remove_fraction"; });
    if (dissolving == s.axes.end())
      sweep.fail("tables", "table 'dissolution_weakening' needs an [axes] entry on \"bonds.lambda\" or \"bonds.remove_fraction\" (its dissolution axis)");
    if (std::count_if(s.axes.begin(), s.axes.end(), [](const Axis& a) { return a.key == "bonds.lambda" || a.key == "bonds.remove_fraction"; }) > 1)
      axes_table->fail("bonds.remove_fraction", "dissolution_weakening takes one dissolution axis: bonds.lambda or bonds.remove_fraction, not both");
    for (const auto& v : dissolving->values)
      if (!v.si) axes_table->fail(dissolving->key, fmt::format("dissolution_weakening needs numbers on this axis; {} is not one", v.toml));
  }

  // Points: the product of the axes (last fastest), then the replicates.
  size_t combinations = 1;
  for (const auto& a : s.axes) {
    combinations *= a.values.size();
    if (combinations * static_cast<size_t>(s.replicates) > kMaxPoints)
      throw Error(fmt::format("{}: the sweep has more than {} points (axes x replicates)", file, kMaxPoints));
  }
  std::vector<size_t> value(s.axes.size(), 0);
  for (size_t c = 0; c < combinations; ++c) {
    size_t rest = c;
    for (size_t a = s.axes.size(); a-- > 0;) {
      value[a] = rest % s.axes[a].values.size();
      rest /= s.axes[a].values.size();
    }
    std::string text = base;
    for (size_t a = 0; a < s.axes.size(); ++a) text = porescale::override_scene_text(text, s.axes[a].key, s.axes[a].values[value[a]].toml);
    for (long r = 0; r < s.replicates; ++r) {
      Point p;
      p.index = s.points.size();
      p.value = value;
      p.replicate = r;
      p.seed = base_seed + r;
      p.scene_text = porescale::override_scene_text(text, "run.seed", std::to_string(p.seed));
      p.scene_sha256 = porelab::sha256_hex(p.scene_text);
      s.points.push_back(std::move(p));
    }
  }
  return s;
}

void check_points_load(const Sweep& s) {
  for (size_t c = 0; c < s.combinations(); ++c) {
    const Point& p = s.points[c * static_cast<size_t>(s.replicates)];
    try {
      porescale::Simulation sim;
      (void)porescale::load_scene_text(p.scene_text, s.scene_path.string(), sim);
    } catch (const std::exception& e) {
      const std::string what = e.what();
      auto about = [&](const std::string& key) {
        const size_t dot = key.find('.');
        return what.find("[" + key.substr(0, dot)) != std::string::npos && what.find("key '" + key.substr(dot + 1) + "'") != std::string::npos;
      };
      for (size_t a = 0; a < s.axes.size(); ++a)
        if (about(s.axes[a].key))
          throw Error(fmt::format("{}:{}: [axes] key '{}' value {} (point {:04d}): the scene refuses it: {}", s.path.string(), s.axes[a].line,
                                  s.axes[a].key, s.axes[a].values[p.value[a]].toml, p.index, what));
      for (const auto& f : s.set)
        if (about(f.key))
          throw Error(fmt::format("{}:{}: [set] key '{}' = {}: the scene refuses it: {}", s.path.string(), f.line, f.key, f.toml, what));
      throw Error(fmt::format("{}: point {:04d} ({}): the scene refuses it: {}", s.path.string(), p.index, s.describe(p), what));
    }
  }
}

}  // namespace upscale::sweep

#include "field.h"

#include <algorithm>
#include <limits>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "depletion.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"

namespace reservoir {

using porelab::TomlTable;
namespace dim = porelab::dim;

std::vector<double> Field::output_times() const {
  std::vector<double> t;
  const long n = static_cast<long>(std::ceil(end_s / output_interval_s - 1e-9));
  for (long k = 1; k <= n; ++k) t.push_back(std::min(end_s, static_cast<double>(k) * output_interval_s));
  return t;
}

namespace {

std::filesystem::path relative_to(const std::string& field_path, const std::string& p) {
  const std::filesystem::path q(p);
  return q.is_absolute() ? q : std::filesystem::path(field_path).parent_path() / q;
}

double positive(const TomlTable& t, const std::string& key, const porelab::Dimension& d) {
  const double x = t.quantity(key, d);
  t.require(x > 0, key, "must be > 0");
  return x;
}
double nonnegative(const TomlTable& t, const std::string& key, const porelab::Dimension& d, double fallback) {
  const double x = t.quantity(key, d, fallback);
  t.require(x >= 0, key, "must be >= 0");
  return x;
}
double fraction(const TomlTable& t, const std::string& key, double lo, double hi) {
  const double x = t.quantity(key, dim::none);
  t.require(x > lo && x < hi, key, "must lie in (" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
  return x;
}

upscale::TableData read_table_key(const TomlTable& t, const std::string& key, const std::string& field_path,
                                  const std::string& name_key) {
  const std::string file = t.string(key);
  const std::string name = t.string(name_key, "");
  try {
    return upscale::read_table(relative_to(field_path, file), name);
  } catch (const std::exception& e) {
    t.fail(key, e.what());
  }
}

// One well period ([well] itself, or a [[well.period]]): control = "rate" (rate > 0 produces,
// < 0 injects; bhp_limit, the minimum BHP, for production, bhp_max for injection), "bhp" (above
// the initial pressure it injects) or "shut"; `end` (required but on the last period).
WellPeriod read_well_period(const TomlTable& w, double p_i, bool needs_end) {
  WellPeriod q;
  w.require(needs_end || !w.has("end"), "end", "the last (or only) period runs to the [schedule] end");
  q.end_s = needs_end ? positive(w, "end", dim::time) : std::numeric_limits<double>::infinity();
  const std::string control = w.string("control");
  w.require(control == "bhp" || control == "rate" || control == "shut", "control", "expected \"bhp\", \"rate\" or \"shut\"");
  if (control == "bhp") {
    q.control = WellPeriod::Control::bhp;
    q.bhp_Pa = positive(w, "bhp", dim::pressure);
  } else if (control == "rate") {
    q.control = WellPeriod::Control::rate;
    q.rate_m3_per_s = w.quantity("rate", dim::volume_rate);
    w.require(q.rate_m3_per_s != 0, "rate", "must not be 0 (> 0 produces, < 0 injects; control = \"shut\" for none)");
    if (q.rate_m3_per_s > 0) {
      q.limit_Pa = positive(w, "bhp_limit", dim::pressure);
      w.require(q.limit_Pa < p_i, "bhp_limit", "must be below the initial pressure");
      w.require(!w.has("bhp_max"), "bhp_max", "only an injection (rate < 0) takes a maximum BHP");
    } else {
      q.limit_Pa = positive(w, "bhp_max", dim::pressure);
      w.require(q.limit_Pa > p_i, "bhp_max", "must be above the initial pressure (e.g. a fraction of the fracture pressure)");
      w.require(!w.has("bhp_limit"), "bhp_limit", "an injection (rate < 0) takes bhp_max, its upper pressure limit");
    }
  } else {
    q.control = WellPeriod::Control::shut;
  }
  return q;
}

// [rock] unloading: how a cell unloads and reloads below its largest past effective stress
// (reservoir/rock.h).  Default: "table" where the [rock] table's HDF5 file holds a
// uniaxial_strain_unloading table; else a schedule that can unload (several periods, or
// injection) must say, and a single production period needs none (pressure then only falls).
void read_unloading(const TomlTable& r, const Field& f, DepletionSetup& s) {
  const std::vector<WellPeriod> periods = s.well.periods();
  bool can_unload = periods.size() > 1;
  for (const WellPeriod& q : periods)
    can_unload = can_unload || (q.control == WellPeriod::Control::rate && q.rate_m3_per_s < 0) ||
                 (q.control == WellPeriod::Control::bhp && q.bhp_Pa > s.initial_pressure_Pa);
  const bool table_rock = r.has("table") && !r.has("rocktab");
  std::optional<upscale::TableData> branch;
  const std::string branch_name = r.string("unloading_table_name", "uniaxial_strain_unloading");
  if (r.has("unloading_table")) {
    branch = read_table_key(r, "unloading_table", f.path, "unloading_table_name");
  } else if (table_rock && r.string("table").ends_with(".h5")) {
    try {
      branch = upscale::read_table(relative_to(f.path, r.string("table")), branch_name);
    } catch (const std::exception&) {
      // the file has no unloading branch
    }
  }
  std::string fallback = branch ? "table" : can_unload ? "" : "reversible";
  if (!r.has("unloading") && fallback.empty())
    r.fail("unloading", std::string("the schedule ") + (periods.size() > 1 ? "has several periods" : "injects") +
                            ", so cells unload: say how ([rock] unloading = \"elastic\" with unloading_modulus, \"closed_form\" with "
                            "unloading_pore_compressibility, \"reversible\" along the loading branch, or \"table\" with a "
                            "uniaxial_strain_unloading table)" +
                            (table_rock ? "; the rock table has no uniaxial_strain_unloading branch" : ""));
  const std::string mode = r.string("unloading", fallback);
  r.require(mode == "reversible" || mode == "table" || mode == "elastic" || mode == "closed_form", "unloading",
            "expected \"reversible\", \"table\", \"elastic\" or \"closed_form\"");
  r.require(mode == "table" || !r.has("unloading_table"), "unloading_table", "only with unloading = \"table\"");
  r.require(mode == "elastic" || !r.has("unloading_modulus"), "unloading_modulus", "only with unloading = \"elastic\"");
  for (const char* key : {"unloading_pore_compressibility", "unloading_stress_sensitivity"})
    r.require(mode == "closed_form" || !r.has(key), key, "only with unloading = \"closed_form\"");
  if (mode == "table") {
    r.require(table_rock, "unloading", "\"table\" needs the loading branch from a [rock] table");
    if (!branch) r.fail("unloading", "the rock table's file has no " + branch_name + " table: give unloading_table (and unloading_table_name)");
    try {
      s.rock.set_unloading_table(*branch);
    } catch (const std::exception& e) {
      r.fail(r.has("unloading_table") ? "unloading_table" : "table", e.what());
    }
  } else if (mode == "elastic") {
    s.rock.set_unloading_elastic(positive(r, "unloading_modulus", dim::pressure));
  } else if (mode == "closed_form") {
    s.rock.set_unloading_closed_form(nonnegative(r, "unloading_pore_compressibility", dim::compressibility, 0),
                                     nonnegative(r, "unloading_stress_sensitivity", dim::compressibility, 0));
  }
}

void read_depletion(const TomlTable& top, Field& f) {
  DepletionSetup s;
  {
    const TomlTable g = top.table("grid");
    const std::string geometry = g.string("geometry");
    g.require(geometry == "linear" || geometry == "radial", "geometry", "expected \"linear\" or \"radial\"");
    s.grid.geometry = geometry == "linear" ? Geometry::linear : Geometry::radial;
    s.grid.cells = static_cast<int>(g.integer_in("cells", 2, 1000000));
    s.grid.thickness = positive(g, "thickness", dim::length);
    if (s.grid.geometry == Geometry::linear) {
      s.grid.inner = 0;
      s.grid.outer = positive(g, "length", dim::length);
      s.grid.width = positive(g, "width", dim::length);
    } else {
      s.grid.inner = positive(g, "well_radius", dim::length);
      s.grid.outer = positive(g, "outer_radius", dim::length);
      g.require(s.grid.outer > s.grid.inner, "outer_radius", "must exceed well_radius");
    }
    g.finish();
  }
  {
    const TomlTable fl = top.table("fluid");
    s.fluid.viscosity_Pa_s = positive(fl, "viscosity", dim::viscosity);
    s.fluid.compressibility_per_Pa = nonnegative(fl, "compressibility", dim::compressibility, 0);
    s.fluid.reference_density = positive(fl, "density", dim::density);
    fl.finish();
  }
  const TomlTable in = top.table("initial");
  s.initial_pressure_Pa = positive(in, "pressure", dim::pressure);
  s.fluid.reference_pressure = s.initial_pressure_Pa;  // density is given at the initial pressure
  const TomlTable r = top.table("rock");
  s.biot = r.quantity("biot", dim::none, 1.0);
  r.require(s.biot > 0 && s.biot <= 1, "biot", "must lie in (0, 1]");
  const bool has_sv = in.has("vertical_stress"), has_se = in.has("vertical_effective_stress");
  if (has_sv == has_se) in.fail(has_sv ? "vertical_stress" : "vertical_effective_stress",
                                "give exactly one of vertical_stress (total) and vertical_effective_stress");
  s.vertical_stress_Pa = has_sv ? positive(in, "vertical_stress", dim::pressure)
                                : positive(in, "vertical_effective_stress", dim::pressure) + s.biot * s.initial_pressure_Pa;
  const double s_i = s.vertical_stress_Pa - s.biot * s.initial_pressure_Pa;
  in.require(s_i > 0, has_sv ? "vertical_stress" : "vertical_effective_stress",
             "the initial effective vertical stress sigma_v - alpha p must be > 0");
  in.finish();
  if (r.has("table")) {
    f.rock_table = read_table_key(r, "table", f.path, "table_name");
    const bool extrapolate = r.boolean("extrapolate", false);
    std::optional<double> k_i;
    if (r.has("permeability")) k_i = positive(r, "permeability", dim::area);
    try {
      s.rock = Rock::from_table(*f.rock_table, s_i, k_i, extrapolate);
    } catch (const std::exception& e) {
      r.fail("table", std::string(e.what()) + " (initial effective vertical stress " + std::to_string(s_i) + " Pa)");
    }
  } else if (r.has("rocktab")) {
    // ECLIPSE/OPM ROCKTAB: multipliers over pressure, with the porosity and permeability where they are 1.
    const double phi = fraction(r, "porosity", 0, 1);
    const double k = positive(r, "permeability", dim::area);
    try {
      f.rock_table = upscale::read_rocktab(relative_to(f.path, r.string("rocktab")), s.vertical_stress_Pa, s.biot, phi, k);
      s.rock = Rock::from_table(*f.rock_table, s_i, std::nullopt, r.boolean("extrapolate", false));
    } catch (const std::exception& e) {
      r.fail("rocktab", e.what());
    }
  } else {
    const double phi = fraction(r, "porosity", 0, 1);
    const double c_phi = nonnegative(r, "pore_compressibility", dim::compressibility, 0);
    const double k = positive(r, "permeability", dim::area);
    const double gamma = nonnegative(r, "stress_sensitivity", dim::compressibility, 0);
    const std::string form = r.string("pore_volume", "linear");
    r.require(form == "linear" || form == "opm", "pore_volume", "expected \"linear\" (phi_i (1 + X)) or \"opm\" (OPM's ROCK: phi_i (1 + X + X^2/2))");
    s.rock = Rock::closed_form(s_i, phi, c_phi, k, gamma, form == "opm");
  }
  {
    const TomlTable w = top.table("well");
    const std::vector<TomlTable> periods = w.tables("period");
    if (periods.empty()) {
      const WellPeriod one = read_well_period(w, s.initial_pressure_Pa, false);
      s.well.control = one.control == WellPeriod::Control::bhp ? Well::Control::bhp : Well::Control::rate;
      w.require(one.control != WellPeriod::Control::shut, "control", "a well that is shut throughout has nothing to forecast");
      s.well.bhp_Pa = one.bhp_Pa;
      s.well.rate_m3_per_s = one.rate_m3_per_s;
      s.well.bhp_limit_Pa = one.limit_Pa;
    } else {
      for (const char* key : {"control", "rate", "bhp", "bhp_limit", "bhp_max"})
        w.require(!w.has(key), key, "give it in each [[well.period]] (the well has a schedule)");
      for (size_t k = 0; k < periods.size(); ++k) {
        s.well.schedule.push_back(read_well_period(periods[k], s.initial_pressure_Pa, k + 1 < periods.size()));
        if (k > 0)
          periods[k].require(!(k + 1 < periods.size()) || s.well.schedule[k].end_s > s.well.schedule[k - 1].end_s, "end",
                             "must be later than the previous period's end");
        periods[k].finish();
      }
    }
    // the pressures the well can impose
    double p_min = s.initial_pressure_Pa, p_max = s.initial_pressure_Pa;
    for (const auto& q : s.well.periods()) {
      const double held = q.control == WellPeriod::Control::bhp ? q.bhp_Pa : q.control == WellPeriod::Control::rate ? q.limit_Pa : p_min;
      p_min = std::min(p_min, held);
      p_max = std::max(p_max, held);
    }
    const bool linear = s.grid.geometry == Geometry::linear;
    const std::string model = w.string("model", w.has("connection_factor") ? "given" : "peaceman");
    w.require(model == "peaceman" || model == "face" || model == "given", "model", "expected \"peaceman\", \"face\" (linear grids) or \"given\"");
    w.require(model != "face" || linear, "model", "\"face\" needs a linear grid (a radial grid's well is its inner boundary)");
    s.well.model = model == "face" ? WellModel::face : model == "given" ? WellModel::given : WellModel::peaceman;
    if (model == "given") s.well.connection_factor_m3 = positive(w, "connection_factor", dim::volume);
    w.require(model == "given" || !w.has("connection_factor"), "connection_factor", "only with model = \"given\"");
    if (model == "peaceman" && linear) s.well.radius_m = positive(w, "radius", dim::length);
    w.require(!w.has("radius") || (model == "peaceman" && linear), "radius",
              "only a Peaceman well on a linear grid takes a radius (a radial grid's is [grid] well_radius)");
    s.well.skin = w.quantity("skin", dim::none, 0.0);
    w.require(s.well.skin >= -6 && s.well.skin <= 1e4, "skin", "must lie in [-6, 10000] (a stimulated well reaches about -5)");
    w.require(model == "peaceman" || s.well.skin == 0, "skin", "only a Peaceman well takes a skin");
    read_unloading(r, f, s);
    r.finish();
    // The rock must be defined over the pressures the well can impose.
    const double s_max = s.vertical_stress_Pa - s.biot * p_min, s_min = s.vertical_stress_Pa - s.biot * p_max;
    if (s.rock.has_memory() && s_min < s.rock.min_unloading_stress())
      w.fail(!periods.empty() ? "period" : "bhp_max",
             "implies an effective vertical stress down to " + std::to_string(s_min) + " Pa, below the unloading branch's range (from " +
                 std::to_string(s.rock.min_unloading_stress()) + " Pa; set [rock] extrapolate = true to extend it)");
    const std::string key = !periods.empty() ? "period" : s.well.control == Well::Control::bhp ? "bhp" : "bhp_limit";
    if (s_max > s.rock.max_stress() || s_min < s.rock.min_stress())
      w.fail(key, "implies an effective vertical stress from " + std::to_string(s_min) + " to " + std::to_string(s_max) +
                      " Pa, outside the rock table's range [" + std::to_string(s.rock.min_stress()) + ", " +
                      std::to_string(s.rock.max_stress()) + "] Pa (set [rock] extrapolate = true to extend it)");
    w.finish();
  }
  if (auto tr = top.optional_table("transport")) {
    // the injected brine's mass fraction, carried by the Darcy flux (depletion.h)
    s.transport = true;
    s.injected_concentration = tr->quantity("injected_concentration", dim::none, 1.0);
    tr->require(s.injected_concentration > 0 && s.injected_concentration <= 1, "injected_concentration", "must lie in (0, 1]");
    tr->finish();
  }
  if (auto ob = top.optional_table("outer_boundary")) {
    const std::string type = ob->string("type");
    ob->require(type == "closed" || type == "constant_pressure", "type", "expected \"closed\" or \"constant_pressure\"");
    s.outer.constant_pressure = type == "constant_pressure";
    s.outer.pressure_Pa = ob->quantity("pressure", dim::pressure, s.initial_pressure_Pa);
    ob->require(!ob->has("pressure") || s.outer.constant_pressure, "pressure", "only a constant_pressure boundary takes one");
    ob->finish();
  }
  f.depletion = s;
}

// A lambda law: first order (initial, final, rate) or a schedule (times_key, values), over time or
// exposure time.
LambdaLaw read_lambda_law(const TomlTable& lam, const char* times_key) {
  LambdaLaw law;
  const std::string model = lam.string("model");
  lam.require(model == "first_order" || model == "schedule", "model", "expected \"first_order\" or \"schedule\"");
  if (model == "first_order") {
    law.kind = LambdaLaw::Kind::first_order;
    law.initial = lam.quantity("initial", dim::none);
    law.final_value = lam.quantity("final", dim::none);
    law.rate_per_s = positive(lam, "rate", dim::rate);
  } else {
    law.kind = LambdaLaw::Kind::schedule;
    law.times_s = lam.quantities(times_key, dim::time);
    law.values = lam.quantities("values", dim::none);
    lam.require(law.times_s.size() == law.values.size() && law.times_s.size() >= 2, "values",
                std::string("needs as many values as ") + times_key + ", at least 2");
    for (size_t k = 1; k < law.times_s.size(); ++k)
      lam.require(law.times_s[k] > law.times_s[k - 1], times_key, "must increase strictly");
    law.initial = law.values.front();
  }
  return law;
}

// The rows of a two-axis table (lambda x sigma3_Pa, upscale run) at one confinement, `table_sigma3`
// (needed where the table has several).
upscale::TableData at_one_confinement(const TomlTable& st, upscale::TableData t) {
  if (!(t.has("sigma3_Pa") && t.has("lambda"))) return t;
  const auto& s3 = t.column("sigma3_Pa");
  std::vector<double> levels(s3);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  double pick = levels.front();
  if (st.has("table_sigma3")) {
    pick = st.quantity("table_sigma3", dim::pressure);
    st.require(std::find(levels.begin(), levels.end(), pick) != levels.end(), "table_sigma3",
               "must be one of the table's confinements (sigma3_Pa)");
  } else {
    st.require(levels.size() == 1, "table", "has rows at several confinements (sigma3_Pa): give table_sigma3 = the one to use");
  }
  upscale::TableData at = t;
  for (auto& [name, column] : at.columns) {
    column.clear();
    for (size_t r = 0; r < s3.size(); ++r)
      if (s3[r] == pick) column.push_back(t.columns.at(name)[r]);
  }
  at.source = t.source + " at sigma3 = " + std::to_string(pick) + " Pa";
  return at;
}

// Weakening over lambda (E and sigma_xx at unchanged strain) from `table` (+ `stress_table` for
// sigma_xx_over_initial where the first has none) or an inline [<section>.weakening]; checked
// over the lambda law's range.  Returns the stressed_dissolution table's data too (for strain_zz).
WeakeningTable read_weakening(const TomlTable& st, const Field& f, const LambdaLaw& law, std::string& source,
                              upscale::TableData* stress_data = nullptr) {
  upscale::TableData t;
  if (st.has("table")) {
    t = at_one_confinement(st, read_table_key(st, "table", f.path, "table_name"));
  } else {
    const TomlTable w = st.table("weakening");
    t.source = f.path + " " + st.where().substr(0, st.where().size() - 1) + ".weakening]";
    t.column_order = {"lambda", "youngs_Pa", "sigma_xx_over_initial"};
    t.columns["lambda"] = w.quantities("lambda", dim::none);
    t.columns["youngs_Pa"] = w.quantities("youngs", dim::pressure);
    t.columns["sigma_xx_over_initial"] = w.quantities("sigma_xx_over_initial", dim::none);
    w.finish();
  }
  // The table schema (docs/tables.md) keeps youngs_Pa in dissolution_weakening and sigma_xx_over_initial in
  // stressed_dissolution tables: a second file may supply the latter.
  upscale::TableData ts;
  if (st.has("stress_table")) ts = read_table_key(st, "stress_table", f.path, "stress_table_name");
  const upscale::TableData& tsig = st.has("stress_table") ? ts : t;
  source = t.source + (st.has("stress_table") ? " + " + ts.source : "");
  WeakeningTable table;
  try {
    using upscale::Interpolation;
    const char* e_col = t.has("youngs_Pa") ? "youngs_Pa" : "youngs_over_intact";
    table.youngs = std::make_shared<upscale::Table1D>(t.source + " " + e_col, t.column("lambda"), t.column(e_col), false,
                                                      Interpolation::monotone_cubic);
    table.sigma_ratio = std::make_shared<upscale::Table1D>(tsig.source + " sigma_xx_over_initial", tsig.column("lambda"),
                                                           tsig.column("sigma_xx_over_initial"), false, Interpolation::monotone_cubic);
    if (t.has("peak_over_intact") || t.has("peak_Pa")) {
      const char* p_col = t.has("peak_over_intact") ? "peak_over_intact" : "peak_Pa";
      table.strength = std::make_shared<upscale::Table1D>(t.source + " " + p_col, t.column("lambda"), t.column(p_col), false,
                                                          Interpolation::monotone_cubic);
    }
    for (double lambda : {law.initial, law.kind == LambdaLaw::Kind::first_order ? law.final_value : law.values.back()}) {
      (*table.youngs)(lambda);
      (*table.sigma_ratio)(lambda);
      if (table.strength) (*table.strength)(lambda);
    }
  } catch (const std::exception& e) {
    st.fail(st.has("table") ? "table" : "weakening", std::string(e.what()) + " (the lambda law must stay inside the table)");
  }
  if (stress_data) *stress_data = tsig;
  return table;
}

void read_dissolution(const TomlTable& d, Field& f) {
  if (!f.depletion || !f.depletion->transport)
    d.fail("model", "exposure-driven dissolution needs [transport] (the injected brine whose exposure advances lambda)");
  DissolutionConfig c;
  c.law = read_lambda_law(d, "exposure_times");
  d.require(d.has("table") || d.has("weakening"), "table",
            "exposure-driven dissolution needs a weakening table (a dissolution_weakening table, or [dissolution.weakening])");
  upscale::TableData stress;
  c.table = read_weakening(d, f, c.law, c.table_source, &stress);
  if (stress.has("strain_zz")) {
    try {
      c.strain = std::make_shared<upscale::Table1D>(stress.source + " strain_zz", stress.column("lambda"), stress.column("strain_zz"), false,
                                                    upscale::Interpolation::monotone_cubic);
      (*c.strain)(c.law.initial);
      (*c.strain)(c.law.kind == LambdaLaw::Kind::first_order ? c.law.final_value : c.law.values.back());
    } catch (const std::exception& e) {
      d.fail("stress_table", std::string(e.what()) + " (the lambda law must stay inside the table)");
    }
  }
  d.finish();
  f.dissolution = c;
}

void read_stress_transfer(const TomlTable& st, Field& f) {
  StressTransferConfig c;
  c.friction = st.quantity("friction", dim::none);
  st.require(c.friction > 0 && c.friction < 2, "friction", "must lie in (0, 2)");
  c.threshold_Pa = st.quantity("threshold", dim::pressure, 0.1e6);
  c.lambda_from_dissolution = f.dissolution.has_value();
  if (c.lambda_from_dissolution) {
    for (const char* key : {"lambda", "table", "weakening", "stress_table"})
      st.require(!st.has(key), key, "the column takes lambda and its weakening from [dissolution] (exposure-driven)");
    c.lambda = f.dissolution->law;
    c.table = f.dissolution->table;
    c.table_source = f.dissolution->table_source;
  } else {
    const TomlTable lam = st.table("lambda");
    c.lambda = read_lambda_law(lam, "times");
    lam.finish();
    c.table = read_weakening(st, f, c.lambda, c.table_source);
  }
  c.coupled = f.depletion.has_value();
  if (c.coupled) {
    const Grid& g = f.depletion->grid;
    if (st.has("position")) {
      const double x = st.quantity("position", dim::length);
      st.require(x >= g.inner && x <= g.outer, "position", "must lie on the grid");
      Grid built = g;
      built.build();
      size_t best = 0;
      for (size_t i = 0; i < built.centre.size(); ++i)
        if (std::abs(built.centre[i] - x) < std::abs(built.centre[best] - x)) best = i;
      c.cell = best;
    }
    const std::string k0 = st.string("k0", f.rock_table && f.rock_table->has("k0_ratio") ? "table" : "poroelastic");
    st.require(k0 == "table" || k0 == "poroelastic", "k0", "expected \"table\" (the rock table's k0_ratio) or \"poroelastic\" (nu/(1 - nu))");
    if (k0 == "table") {
      st.require(f.rock_table && f.rock_table->has("k0_ratio"), "k0", "\"table\" needs a [rock] table with a k0_ratio column");
      c.k0_ratio = std::make_shared<upscale::Table1D>(f.rock_table->source + " k0_ratio", f.rock_table->column("effective_stress_Pa"),
                                                      f.rock_table->column("k0_ratio"), false, upscale::Interpolation::monotone_cubic);
    }
  } else {
    for (const char* key : {"position", "k0"}) st.require(!st.has(key), key, "only with the depletion model (the column's pore pressure)");
  }
  for (const TomlTable& l : st.tables("layers")) {
    Layer layer;
    layer.name = l.string("name");
    layer.thickness = positive(l, "thickness", dim::length);
    layer.youngs_Pa = positive(l, "youngs", dim::pressure);
    layer.poisson = l.quantity("poisson", dim::none, 0.25);
    l.require(layer.poisson >= 0 && layer.poisson < 0.5, "poisson", "must lie in [0, 0.5)");
    layer.sigma_h_Pa = l.quantity("sigma_h", dim::pressure);
    layer.sigma_v_Pa = l.quantity("sigma_v", dim::pressure);
    layer.weakens = l.boolean("weakens", false);
    l.finish();
    c.layers.push_back(layer);
  }
  st.require(c.layers.size() >= 2, "layers", "needs at least two [[stress_transfer.layers]]");
  bool any = false;
  for (const Layer& l : c.layers) any = any || l.weakens;
  st.require(any, "layers", "no layer has weakens = true");
  st.finish();
  f.stress_transfer = c;
}

}  // namespace

Field load_field_text(const std::string& text, const std::string& path) {
  Field f;
  f.path = path;
  f.text = text;
  const toml::value root = porelab::parse_toml(text, path);
  const TomlTable top(root, path, "");
  f.title = top.string("title", "");
  if (top.has("grid") || top.has("well") || top.has("rock")) read_depletion(top, f);
  // The keys read_depletion consumed (or they are absent).
  for (const char* k : {"grid", "fluid", "rock", "initial", "well", "outer_boundary", "transport"}) top.has(k);
  {
    const TomlTable sc = top.table("schedule");
    f.end_s = positive(sc, "end", dim::time);
    f.output_interval_s = positive(sc, "output_interval", dim::time);
    sc.require(f.output_interval_s <= f.end_s, "output_interval", "must not exceed end");
    sc.require(f.end_s / f.output_interval_s <= 1e6, "output_interval", "gives more than 1e6 outputs");
    if (sc.has("profile_interval")) {
      const double every = positive(sc, "profile_interval", dim::time) / f.output_interval_s;
      sc.require(every >= 1 - 1e-9 && std::abs(every - std::round(every)) <= 1e-6 * every, "profile_interval",
                 "must be a whole multiple of output_interval");
      f.profile_every = std::lround(every);
    }
    sc.finish();
  }
  if (auto so = top.optional_table("solver")) {
    f.solver.rtol = so->quantity("rtol", dim::none, f.solver.rtol);
    so->require(f.solver.rtol >= 1e-14 && f.solver.rtol <= 1e-2, "rtol", "must lie in [1e-14, 1e-2]");
    f.solver.max_steps = so->integer("max_steps", f.solver.max_steps);
    so->require(f.solver.max_steps > 0, "max_steps", "must be > 0");
    const std::string jac = so->string("jacobian", "analytic");
    so->require(jac == "analytic" || jac == "difference_quotient" || jac == "dense", "jacobian",
                "expected \"analytic\" (banded), \"difference_quotient\" (banded) or \"dense\"");
    f.solver.jacobian = jac == "analytic"              ? SolveOptions::Jacobian::analytic
                        : jac == "difference_quotient" ? SolveOptions::Jacobian::difference_quotient
                                                       : SolveOptions::Jacobian::dense;
    so->finish();
  }
  if (auto sb = top.optional_table("subsidence")) {
    if (!f.depletion) sb->fail("depth", "subsidence needs the depletion model ([grid], [well], ...)");
    SubsidenceConfig c;
    c.depth_m = positive(*sb, "depth", dim::length);
    c.poisson = sb->quantity("poisson", dim::none, 0.25);
    sb->require(c.poisson >= 0 && c.poisson < 0.5, "poisson", "must lie in [0, 0.5)");
    if (f.depletion->grid.geometry == Geometry::linear) c.radius_m = positive(*sb, "radius", dim::length);
    else sb->require(!sb->has("radius"), "radius", "radial grids subside ring by ring; no radius");
    sb->finish();
    f.subsidence = c;
  }
  if (auto d = top.optional_table("dissolution")) read_dissolution(*d, f);
  if (auto st = top.optional_table("stress_transfer")) read_stress_transfer(*st, f);
  if (auto ex = top.optional_table("export")) {
    f.export_rocktab = ex->boolean("rocktab", false);
    ex->require(!f.export_rocktab || f.rock_table, "rocktab", "needs [rock] table");
    ex->finish();
  }
  if (!f.depletion && !f.stress_transfer)
    throw porelab::Error(path + ": nothing to run: give the depletion model ([grid], [fluid], [rock], [initial], [well]) and/or [stress_transfer]");
  top.finish();
  if (f.depletion) {
    // what only the assembled model can check (the well index of the first cell)
    try {
      const Depletion model(*f.depletion);
    } catch (const porelab::Error& e) {
      throw porelab::Error(path + ": " + e.what());
    }
  }
  return f;
}

Field load_field(const std::string& path) {
  return load_field_text(porelab::read_text_file(path, "field file"), path);
}

}  // namespace reservoir

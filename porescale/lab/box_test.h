// The base of the box-cell lab tests with the lateral walls fixed (lab::BoxCell, six plane walls):
// uniaxial_strain (lab/uniaxial_strain.h) and stressed_dissolution (lab/stressed_dissolution.h).
//
// [test] keys (units as strings):  box = {lo = [..], hi = [..]} (default: the particles' bounding
// box), wall_material (a [[material]] name; default: a frictionless copy of the first material,
// added as "lab_wall"), platen_material and lateral_material (default wall_material),
// max_velocity (servo speed limit, default "0.1 m/s"),
// equilibrium_stress_tolerance, equilibrium_kinetic_ratio, equilibrium_max_steps (lab_test.h).
// Series columns and summary keys: see series_columns() / summary() in each test's .cpp; every
// column names its unit.  Each stage reports its largest kinetic ratio (lab_test.h) over the
// equilibrium checks, and on a stress ramp also over the recorded points.  Bond breaks are counted since the start of loading (dissolution):
// *_tensile counts breaks with the tensile criterion exceeded, *_shear those with the shear
// criterion exceeded (a break exceeding both counts in both).
// Limits: the platens and lateral walls are frictionless unless their materials say otherwise; the
// lateral walls are infinite planes (the sample cannot pass them, the platens' corners are not
// modelled); sigma_h is the mean over each wall pair.
#pragma once
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bond/bond_model.h"
#include "engine/simulation.h"
#include "lab/analysis.h"
#include "lab/cell.h"
#include "lab/lab_test.h"

namespace porescale::lab {

using nlohmann::json;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// NaN is not JSON: null instead.
inline json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
inline double from_number(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

inline double solid_volume(const ParticleStore& p) {
  double v = 0.0;
  for (size_t k = 0; k < p.size(); ++k) v += 4.0 / 3.0 * std::numbers::pi * p.radius[k] * p.radius[k] * p.radius[k];
  return v;
}

struct BreakCounts {
  long tensile = 0, shear = 0;
};
// Breaks in the record from index `first` on: tensile (criterion exceeded in tension), shear.
inline BreakCounts break_counts(const Simulation& sim, size_t first) {
  BreakCounts c;
  const BondModel* b = sim.bond_model();
  if (!b) return c;
  const auto& r = b->breaks();
  for (size_t k = first; k < r.size(); ++k) {
    const int m = static_cast<int>(r[k].mode);
    c.tensile += (m & 1) ? 1 : 0;
    c.shear += (m & 2) ? 1 : 0;
  }
  return c;
}
inline size_t break_record_size(const Simulation& sim) { return sim.bond_model() ? sim.bond_model()->breaks().size() : 0; }

// A test's state fields, listed once (fields(self, f)) and written or read by name.
struct StateWriter {
  json& j;
  void operator()(const char* key, const double& v) const { j[key] = number(v); }
  template <class T>
  void operator()(const char* key, const T& v) const { j[key] = v; }
};
struct StateReader {
  const json& j;
  void operator()(const char* key, double& v) const { v = from_number(j.at(key)); }
  template <class T>
  void operator()(const char* key, T& v) const { v = j.at(key).get<T>(); }
};

// What both tests share: the box cell, its wall material, servo speed limit and equilibrium
// criterion, and the stage list.
class BoxTest : public LabTest {
 protected:
  void configure_cell(const porelab::TomlTable& t, Simulation& sim) {
    const ParticleStore& P = sim.particles();
    Vec3 lo, hi;
    if (auto b = t.optional_table("box")) {
      lo = b->vector("lo", porelab::dim::length);
      hi = b->vector("hi", porelab::dim::length);
      b->require((hi - lo).minCoeff() > 0, "hi", "every component must exceed the one of 'lo'");
      b->finish();
    } else {
      if (P.size() == 0) t.fail("box", "required: the scene has no particles to take the bounding box of");
      lo = Vec3::Constant(std::numeric_limits<double>::max());
      hi = -lo;
      for (size_t k = 0; k < P.size(); ++k) {
        lo = lo.cwiseMin(P.position[k] - Vec3::Constant(P.radius[k]));
        hi = hi.cwiseMax(P.position[k] + Vec3::Constant(P.radius[k]));
      }
    }
    materials_ = cell_materials(t, sim);
    max_velocity_ = t.quantity("max_velocity", porelab::dim::velocity, 0.1);
    t.require(max_velocity_ > 0, "max_velocity", "must be > 0 (servo speed limit, m/s)");
    eq_.criterion = read_equilibrium(t);
    cell_ = std::make_unique<BoxCell>(lo, hi);
    cell_->build(sim, materials_);
  }

  // Relative deviation of the platens (and, with `lateral`, the side walls) from `target`.
  double deviation(double target, bool lateral) const {
    double d = std::max(std::abs(cell_->top->stress - target), std::abs(cell_->bottom->stress - target)) / target;
    if (lateral) d = std::max(d, cell_->lateral_deviation(target));
    return d;
  }

  void begin_stage(const std::string& name, const Simulation& sim) {
    StageStats s;
    s.name = name;
    s.first_step = sim.steps();
    stages_.push_back(s);
    eq_.reset();
    eq_steps_ = 0;
    row_wanted_ = true;
  }
  StageStats& stage() { return stages_.back(); }
  const StageStats& stage() const { return stages_.back(); }

  // One step of an equilibration towards `target`; true once equilibrated (throws after max_steps).
  bool equilibrated(const Simulation& sim, double target, bool lateral) {
    ++eq_steps_;
    const bool done = eq_.check(sim, eq_steps_, [&] { return deviation(target, lateral); });
    if (eq_steps_ % eq_.criterion.check_every == 0 && std::isfinite(eq_.last_kinetic))
      stage().max_kinetic_ratio = std::max(stage().max_kinetic_ratio, eq_.last_kinetic);
    if (done) {
      stage().end = eq_.end();
      return true;
    }
    if (eq_steps_ >= eq_.criterion.max_steps)
      throw Error(fmt::format("{} test: stage '{}' did not reach equilibrium in {} steps (equilibrium_max_steps): stress deviation {:.3g}, "
                              "kinetic ratio {:.3g}",
                              kind(), stage().name, eq_.criterion.max_steps, eq_.last_deviation, eq_.last_kinetic));
    return false;
  }

  // The test's own state fields (besides the stages and the equilibrium streak).
  virtual void write_fields(json& j) const = 0;
  virtual void read_fields(const json& j) = 0;

  json common_state() const {
    json j;
    json st = json::array();
    for (const auto& s : stages_) st.push_back(to_json(s));
    j["stages"] = st;
    j["eq_streak"] = eq_.streak;
    j["eq_last_deviation"] = number(eq_.last_deviation);
    j["eq_last_kinetic"] = number(eq_.last_kinetic);
    j["eq_steps"] = eq_steps_;
    j["finished"] = finished_;
    return j;
  }
  void restore_common(const json& j, Simulation& sim) {
    stages_.clear();
    for (const auto& s : j.at("stages")) stages_.push_back(stage_from_json(s));
    eq_.streak = j.at("eq_streak").get<int>();
    eq_.last_deviation = from_number(j.at("eq_last_deviation"));
    eq_.last_kinetic = from_number(j.at("eq_last_kinetic"));
    eq_steps_ = j.at("eq_steps").get<long>();
    finished_ = j.at("finished").get<bool>();
    cell_->attach(sim);
    row_wanted_ = false;
  }
  json stage_list() const {
    json st = json::array();
    for (const auto& s : stages_) st.push_back(to_json(s));
    return st;
  }
  long equilibration_estimate() const { return 10L * eq_.criterion.check_every * eq_.criterion.hold; }

 public:
  bool wants_row() const override { return row_wanted_; }
  json state() const override {
    json j = common_state();
    write_fields(j);
    return j;
  }
  void restore(const json& j, Simulation& sim) override {
    restore_common(j, sim);
    read_fields(j);
  }
  void start(Simulation& sim) override { begin_stage("consolidate", sim); }

 protected:
  // Start of control(): false once finished; the cell's areas follow the walls.
  bool begin_step() {
    row_wanted_ = false;
    if (finished_) return false;
    cell_->update();
    return true;
  }

 protected:
  std::unique_ptr<BoxCell> cell_;
  CellMaterials materials_;
  double max_velocity_ = 0.1;
  Equilibrium eq_;
  long eq_steps_ = 0;
  std::vector<StageStats> stages_;
  bool row_wanted_ = false, finished_ = false;
};

}  // namespace porescale::lab

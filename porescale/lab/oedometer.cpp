// Uniaxial strain (oedometer) and stressed dissolution tests on a box cell: equations, keys and
// limits in lab/oedometer.h.
#include "lab/oedometer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <unordered_set>

#include "bond/fragments.h"
#include "bond/bond_model.h"
#include "pack/packing.h"
#include "lab/analysis.h"
#include "lab/cell.h"
#include "lab/lab_test.h"

namespace porescale::lab {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr porelab::Dimension kStressRate{{-1, 1, -3, 0}};  // Pa/s
const double kHcpFraction = std::numbers::pi / (3.0 * std::sqrt(2.0));  // solid fraction of HCP, -

// NaN is not JSON: null instead.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double from_number(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

double solid_volume(const ParticleStore& p) {
  double v = 0.0;
  for (size_t k = 0; k < p.size(); ++k) v += 4.0 / 3.0 * std::numbers::pi * p.radius[k] * p.radius[k] * p.radius[k];
  return v;
}

struct BreakCounts {
  long tensile = 0, shear = 0;
};
// Breaks in the record from index `first` on: tensile (criterion exceeded in tension), shear.
BreakCounts break_counts(const Simulation& sim, size_t first) {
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
size_t break_record_size(const Simulation& sim) { return sim.bond_model() ? sim.bond_model()->breaks().size() : 0; }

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

// D_a of seed Eq. 6.4, m: sphere diameters (every sphere a grain) or fragments over intact bonds.
double grain_size(const Simulation& sim, bool fragments_of_bonds) {
  const ParticleStore& P = sim.particles();
  if (fragments_of_bonds && sim.bond_model()) return harmonic_mean(fragment_diameters(fragments(P.size(), *sim.bond_model()), P));
  std::vector<double> d(P.size());
  for (size_t k = 0; k < P.size(); ++k) d[k] = 2.0 * P.radius[k];
  return harmonic_mean(d);
}

// Eq. 6.3, or NaN where Eq. 6.2 has left (0, 1) (a crushed sample compacted past phi_0).
double permeability(double grain_size, double porosity) {
  return porosity > 0.0 && porosity < 1.0 ? kozeny_carman(grain_size, porosity) : kNaN;
}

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

// =============================================================================================
class UniaxialStrainTest final : public BoxTest {
 public:
  const char* kind() const override { return kUniaxialStrain; }

  void configure(const porelab::TomlTable& t, Simulation& sim, uint64_t) override {
    seating_ = t.quantity("seating_stress", porelab::dim::pressure, 0.1e6);
    t.require(seating_ > 0, "seating_stress", "must be > 0 (Pa, compressive)");
    max_stress_ = t.quantity("max_stress", porelab::dim::pressure);
    t.require(max_stress_ > seating_, "max_stress", fmt::format("must exceed seating_stress ({:g} Pa)", seating_));
    const bool ramp = t.has("stress_rate"), stepped = t.has("stresses");
    if (ramp == stepped) t.fail("stress_rate", "give exactly one of 'stress_rate' (Pa/s ramp) and 'stresses' (load steps)");
    if (ramp) {
      rate_ = t.quantity("stress_rate", kStressRate);
      t.require(rate_ > 0, "stress_rate", "must be > 0 (Pa/s)");
      if (t.has("report_stresses")) {
        report_ = t.quantities("report_stresses", porelab::dim::pressure);
        for (size_t k = 0; k < report_.size(); ++k)
          t.require(report_[k] > seating_ && report_[k] <= max_stress_ && (k == 0 || report_[k] > report_[k - 1]), "report_stresses",
                    "must increase, within (seating_stress, max_stress]");
      } else {
        for (int k = 1; k < 10; ++k) report_.push_back(seating_ + (max_stress_ - seating_) * k / 10.0);
      }
    } else {
      t.require(!t.has("report_stresses"), "report_stresses", "only with stress_rate (load steps are reported each)");
      steps_ = t.quantities("stresses", porelab::dim::pressure);
      t.require(!steps_.empty(), "stresses", "must not be empty");
      for (size_t k = 0; k < steps_.size(); ++k)
        t.require(steps_[k] > seating_ && (k == 0 || steps_[k] > steps_[k - 1]), "stresses", "must increase, each above seating_stress");
      t.require(std::abs(steps_.back() - max_stress_) <= 1e-9 * max_stress_, "stresses", "the last load step must be max_stress");
    }
    if (t.has("unload_to")) {
      unload_to_ = t.quantity("unload_to", porelab::dim::pressure);
      t.require(unload_to_ > 0 && unload_to_ < max_stress_, "unload_to", "must be in (0, max_stress) (the servo holds a compressive stress)");
    }
    const std::string gs = t.string("grain_size", "particles");
    t.require(gs == "particles" || gs == "fragments", "grain_size", "must be \"particles\" or \"fragments\" (agglomerates)");
    fragments_ = gs == "fragments";
    if (t.has("initial_porosity")) {
      initial_porosity_ = t.quantity("initial_porosity", porelab::dim::none);
      t.require(initial_porosity_ > 0 && initial_porosity_ < 1, "initial_porosity", "must be in (0, 1)");
    }
    configure_cell(t, sim);
    t.finish();
  }

  bool control(Simulation& sim) override {
    if (!begin_step()) return false;
    const std::string& name = stage().name;
    if (name == "consolidate") {
      target_ = seating_;
      cell_->axial_servo(seating_, max_velocity_);
      cell_->lateral_servo(seating_, max_velocity_);
      return true;
    }
    cell_->lateral_fixed();
    const double elapsed = static_cast<double>(stage().steps) * sim.dt();
    if (name == "load")
      target_ = rate_ > 0 ? std::min(max_stress_, seating_ + rate_ * elapsed) : steps_[static_cast<size_t>(load_index_)];
    else if (name == "unload")
      target_ = rate_ > 0 ? std::max(unload_to_, max_stress_ - rate_ * elapsed) : unload_to_;
    cell_->axial_servo(target_, max_velocity_);
    return true;
  }

  void observe(const Simulation& sim) override {
    ++stage().steps;
    const std::string name = stage().name;
    if (name == "consolidate") {
      if (!equilibrated(sim, seating_, true)) return;
      height0_ = cell_->height();
      volume0_ = cell_->volume();
      // grains of bonded spheres own their HCP cells (the seed's cement-filled intra-agglomerate voids)
      const double grain_volume = solid_volume(sim.particles()) / (fragments_ ? kHcpFraction : 1.0);
      porosity0_ = std::isfinite(initial_porosity_) ? initial_porosity_ : 1.0 - grain_volume / volume0_;
      grain_size0_ = grain_size(sim, fragments_);
      permeability0_ = permeability(grain_size0_, porosity0_);
      breaks0_ = break_record_size(sim);
      sigma_v0_ = cell_->axial_stress();
      sigma_h0_ = 0.5 * (cell_->stress_x() + cell_->stress_y());
      load_points_.push_back(point(sim, "seated"));
      begin_stage("load", sim);
      return;
    }
    if (name == "load") {
      const double goal = rate_ > 0 ? max_stress_ : steps_[static_cast<size_t>(load_index_)];
      if (rate_ > 0) {
        while (next_report_ < report_.size() && target_ >= report_[next_report_]) {
          load_points_.push_back(point(sim, "ramp"));
          const double kr = kinetic_ratio(sim);  // a ramp's quasi-static check: at its points and final hold
          if (std::isfinite(kr)) stage().max_kinetic_ratio = std::max(stage().max_kinetic_ratio, kr);
          ++next_report_;
          row_wanted_ = true;
        }
        if (target_ < max_stress_) return;
      }
      if (!equilibrated(sim, goal, false)) return;
      load_points_.push_back(point(sim, "equilibrium"));
      row_wanted_ = true;
      if (rate_ <= 0 && load_index_ + 1 < static_cast<long>(steps_.size())) {
        ++load_index_;
        eq_.reset();
        eq_steps_ = 0;
        return;
      }
      end_of_loading_ = point(sim, "end of loading");
      if (unload_to_ > 0)
        begin_stage("unload", sim);
      else
        finished_ = true;
      return;
    }
    if (name == "unload") {
      if (rate_ > 0 && target_ > unload_to_) return;
      if (!equilibrated(sim, unload_to_, false)) return;
      unload_points_.push_back(point(sim, "equilibrium"));
      row_wanted_ = true;
      finished_ = true;
    }
  }

  std::vector<std::string> series_columns() const override {
    return {"stage_1",         "sigma_target_Pa", "sigma_v_Pa",           "sigma_xx_Pa",         "sigma_yy_Pa",
            "sigma_h_Pa",      "eps_zz_1",        "porosity_eq62_1",      "porosity_measured_1", "K0_1",
            "broken_tensile_1", "broken_shear_1",  "D_a_m",                "permeability_m2",     "k_over_k0_1",
            "kinetic_ratio_1"};
  }

  std::vector<double> series_row(const Simulation& sim) const override {
    const Measure m = measure(sim);
    return {static_cast<double>(stages_.size()) - 1.0,
            target_,
            m.sigma_v,
            m.sigma_xx,
            m.sigma_yy,
            m.sigma_h,
            m.eps_zz,
            m.porosity_eq62,
            m.porosity_measured,
            m.k0,
            static_cast<double>(m.breaks.tensile),
            static_cast<double>(m.breaks.shear),
            m.grain_size,
            m.permeability,
            m.permeability / permeability0_,
            kinetic_ratio(sim)};
  }

  json summary(const Simulation& sim) const override {
    json j;
    j["kind"] = kind();
    j["cell"] = cell_->describe();
    j["seating_stress_Pa"] = seating_;
    j["max_stress_Pa"] = max_stress_;
    j["loading"] = rate_ > 0 ? json{{"stress_rate_Pa_per_s", rate_}} : json{{"stresses_Pa", steps_}};
    if (unload_to_ > 0) j["unload_to_Pa"] = unload_to_;
    j["grain_size"] = fragments_ ? "fragments" : "particles";
    j["initial_porosity_source"] = std::isfinite(initial_porosity_) ? "[test] initial_porosity"
                                   : fragments_ ? "measured: 1 - sum(sphere volumes) / (pi / (3 sqrt 2)) / box volume"
                                                : "measured: 1 - sum(sphere volumes) / box volume";
    j["porosity0_1"] = number(porosity0_);
    j["height0_m"] = number(height0_);
    j["D_a0_m"] = number(grain_size0_);
    j["permeability0_m2"] = number(permeability0_);
    j["stages"] = stage_list();
    j["load_points"] = load_points_;
    if (!unload_points_.empty()) j["unload_points"] = unload_points_;
    if (!end_of_loading_.is_null()) {
      j["end_of_loading"] = end_of_loading_;
      j["K0_end_of_loading_1"] = end_of_loading_["K0_1"];
      const double dv = end_of_loading_["sigma_v_Pa"].get<double>() - sigma_v0_;
      j["K0_incremental_1"] = number((end_of_loading_["sigma_h_Pa"].get<double>() - sigma_h0_) / dv);
    }
    j["completed"] = finished_;
    j["now"] = point(sim, "end of run");
    return j;
  }

  std::string progress() const override {
    if (stages_.empty()) return "uniaxial strain";
    return fmt::format("{}, sigma_v target {:.4g} MPa of {:.4g} MPa", stage().name, 1e-6 * target_, 1e-6 * max_stress_);
  }

  long expected_steps(const Simulation& sim) const override {
    long n = equilibration_estimate();  // consolidation
    if (rate_ > 0) {
      n += static_cast<long>((max_stress_ - seating_) / rate_ / sim.dt()) + equilibration_estimate();
      if (unload_to_ > 0) n += static_cast<long>((max_stress_ - unload_to_) / rate_ / sim.dt()) + equilibration_estimate();
    } else {
      n += static_cast<long>(steps_.size() + (unload_to_ > 0 ? 1 : 0)) * equilibration_estimate();
    }
    return n;
  }

  void write_fields(json& j) const override { fields(*this, StateWriter{j}); }
  void read_fields(const json& j) override { fields(*this, StateReader{j}); }

 private:
  template <class Self, class F>
  static void fields(Self& s, F&& f) {
    f("target", s.target_);
    f("load_index", s.load_index_);
    f("next_report", s.next_report_);
    f("height0", s.height0_);
    f("volume0", s.volume0_);
    f("porosity0", s.porosity0_);
    f("grain_size0", s.grain_size0_);
    f("permeability0", s.permeability0_);
    f("sigma_v0", s.sigma_v0_);
    f("sigma_h0", s.sigma_h0_);
    f("breaks0", s.breaks0_);
    f("load_points", s.load_points_);
    f("unload_points", s.unload_points_);
    f("end_of_loading", s.end_of_loading_);
  }

  struct Measure {
    double sigma_v, sigma_xx, sigma_yy, sigma_h, eps_zz, porosity_eq62, porosity_measured, k0, grain_size, permeability;
    BreakCounts breaks;
  };
  Measure measure(const Simulation& sim) const {
    Measure m;
    m.sigma_v = cell_->axial_stress();
    m.sigma_xx = cell_->stress_x();
    m.sigma_yy = cell_->stress_y();
    m.sigma_h = 0.5 * (m.sigma_xx + m.sigma_yy);
    m.eps_zz = std::isfinite(height0_) ? (height0_ - cell_->height()) / height0_ : kNaN;
    m.porosity_eq62 = std::isfinite(porosity0_) ? porosity_from_strain(porosity0_, m.eps_zz) : kNaN;
    m.porosity_measured = 1.0 - solid_volume(sim.particles()) / cell_->volume();
    m.k0 = m.sigma_v > 0 ? m.sigma_h / m.sigma_v : kNaN;
    m.grain_size = grain_size(sim, fragments_);
    m.permeability = permeability(m.grain_size, m.porosity_eq62);
    m.breaks = break_counts(sim, breaks0_);
    return m;
  }
  json point(const Simulation& sim, const char* what) const {
    const Measure m = measure(sim);
    return {{"at", what},
            {"step", sim.steps()},
            {"time_s", sim.time()},
            {"sigma_target_Pa", target_},
            {"sigma_v_Pa", m.sigma_v},
            {"sigma_xx_Pa", m.sigma_xx},
            {"sigma_yy_Pa", m.sigma_yy},
            {"sigma_h_Pa", m.sigma_h},
            {"eps_zz_1", number(m.eps_zz)},
            {"porosity_eq62_1", number(m.porosity_eq62)},
            {"porosity_measured_1", m.porosity_measured},
            {"K0_1", number(m.k0)},
            {"broken_tensile_1", m.breaks.tensile},
            {"broken_shear_1", m.breaks.shear},
            {"D_a_m", number(m.grain_size)},
            {"permeability_m2", number(m.permeability)},
            {"k_over_k0_1", number(m.permeability / permeability0_)},
            {"kinetic_ratio_1", number(kinetic_ratio(sim))}};
  }

  // configuration
  double seating_ = 0, max_stress_ = 0, rate_ = 0, unload_to_ = 0;
  std::vector<double> steps_, report_;
  bool fragments_ = false;
  double initial_porosity_ = kNaN;
  // state
  double target_ = 0;
  long load_index_ = 0;
  size_t next_report_ = 0;
  double height0_ = kNaN, volume0_ = kNaN, porosity0_ = kNaN, grain_size0_ = kNaN, permeability0_ = kNaN, sigma_v0_ = kNaN,
         sigma_h0_ = kNaN;
  size_t breaks0_ = 0;
  json load_points_ = json::array(), unload_points_ = json::array(), end_of_loading_;
};

// =============================================================================================
class StressedDissolutionTest final : public BoxTest {
 public:
  const char* kind() const override { return kStressedDissolution; }

  void configure(const porelab::TomlTable& t, Simulation& sim, uint64_t seed) override {
    stress_ = t.quantity("stress", porelab::dim::pressure);
    t.require(stress_ > 0, "stress", "must be > 0 (Pa, compressive sigma_zz)");
    seed_ = seed;
    const bool by_lambda = t.has("lambda_to"), by_removal = t.has("remove_fractions");
    if (by_lambda == by_removal)
      t.fail("lambda_to", "give exactly one of 'lambda_to' (cement dissolution) and 'remove_fractions' (grain dissolution)");
    lambda_mode_ = by_lambda;
    if (by_lambda) {
      if (!sim.bond_model() || sim.bond_model()->empty())
        t.fail("lambda_to", "cement dissolution needs bonds at scene load ([bonds] when = \"start\")");
      lambda_to_ = t.quantity("lambda_to", porelab::dim::none);
      t.require(lambda_to_ > 0 && lambda_to_ <= 1, "lambda_to", "must be in (0, 1]");
      dissolution_steps_ = t.integer("dissolution_steps");
      t.require(dissolution_steps_ > 0, "dissolution_steps", "must be > 0");
      lambda_every_ = t.integer("lambda_every", 50);
      t.require(lambda_every_ > 0, "lambda_every", "must be > 0 (steps between lambda updates)");
      lambda_points_ = t.has("lambda_points") ? t.quantities("lambda_points", porelab::dim::none) : std::vector<double>{lambda_to_};
      for (size_t k = 0; k < lambda_points_.size(); ++k)
        t.require(lambda_points_[k] >= lambda_to_ && (k == 0 || lambda_points_[k] < lambda_points_[k - 1]), "lambda_points",
                  "must decrease, each >= lambda_to");
      if (std::abs(lambda_points_.back() - lambda_to_) > 1e-12) lambda_points_.push_back(lambda_to_);
    } else {
      for (const char* k : {"dissolution_steps", "lambda_points", "lambda_every"})
        t.require(!t.has(k), k, "only with lambda_to (cement dissolution)");
      fractions_ = t.quantities("remove_fractions", porelab::dim::none);
      t.require(!fractions_.empty(), "remove_fractions", "must not be empty");
      for (size_t k = 0; k < fractions_.size(); ++k)
        t.require(fractions_[k] > 0 && fractions_[k] < 1 && (k == 0 || fractions_[k] > fractions_[k - 1]), "remove_fractions",
                  "must increase, each in (0, 1) (cumulative V_diss)");
    }
    configure_cell(t, sim);
    t.finish();
  }

  bool control(Simulation& sim) override {
    if (!begin_step()) return false;
    const std::string& name = stage().name;
    cell_->axial_servo(stress_, max_velocity_);
    if (name == "consolidate") {
      cell_->lateral_servo(stress_, max_velocity_);
      return true;
    }
    cell_->lateral_fixed();
    if (lambda_mode_ && (name == "dissolve" || name == "equilibrate")) {
      if (name == "equilibrate" || dissolved_steps_ % lambda_every_ == 0) apply_lambda(sim, static_cast<double>(dissolved_steps_) / dissolution_steps_);
    }
    if (!lambda_mode_ && name == "dissolve") {
      remove_to(sim, fractions_[next_point_]);
      stage().name = "equilibrate";  // the removal is instantaneous: this stage re-equilibrates
    }
    return true;
  }

  void observe(const Simulation& sim) override {
    ++stage().steps;
    const std::string name = stage().name;
    if (name == "dissolve" || name == "equilibrate") {
      window_sum_ += cell_->axial_stress();
      if (++window_steps_ == eq_.criterion.check_every) {
        const double dev = std::abs(window_sum_ / static_cast<double>(window_steps_) / stress_ - 1.0);
        double& worst = name == "dissolve" ? worst_dissolving_ : worst_equilibrating_;
        worst = std::max(worst, dev);
        window_sum_ = 0.0;
        window_steps_ = 0;
      }
    }
    if (name == "consolidate") {
      if (equilibrated(sim, stress_, true)) begin_stage("hold", sim);
      return;
    }
    if (name == "hold") {
      if (!equilibrated(sim, stress_, false)) return;
      height0_ = cell_->height();
      sigma_xx0_ = cell_->stress_x();
      sigma_yy0_ = cell_->stress_y();
      breaks0_ = break_record_size(sim);
      particles0_ = static_cast<long>(sim.particles().size());
      solid0_ = solid_volume(sim.particles());
      if (lambda_mode_) {
        lambda_start_ = sim.bond_model()->lambda_mean();
        for (size_t k = 0; k < lambda_points_.size(); ++k) {
          const double f = (lambda_start_ - lambda_points_[k]) / (lambda_start_ - lambda_to_);
          point_steps_.push_back(std::clamp(std::llround(f * static_cast<double>(dissolution_steps_)), 0LL,
                                            static_cast<long long>(dissolution_steps_)));
        }
      } else {
        removal_order_ = sim.particles().id;
        std::sort(removal_order_.begin(), removal_order_.end());
        std::mt19937_64 rng(seed_ ^ 0x6a09e667f3bcc909ULL);
        for (size_t k = removal_order_.size(); k > 1; --k)  // Fisher-Yates with uniform01 (same on every platform)
          std::swap(removal_order_[k - 1], removal_order_[std::min(k - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(k)))]);
      }
      points_.push_back(point(sim));
      row_wanted_ = true;
      begin_stage("dissolve", sim);
      return;
    }
    if (name == "dissolve") {  // cement dissolution (grain removal goes straight to equilibrate)
      ++dissolved_steps_;
      if (dissolved_steps_ >= point_steps_[next_point_]) begin_stage("equilibrate", sim);
      return;
    }
    if (name == "equilibrate") {
      if (!equilibrated(sim, stress_, false)) return;
      points_.push_back(point(sim));
      row_wanted_ = true;
      ++next_point_;
      const size_t n = lambda_mode_ ? lambda_points_.size() : fractions_.size();
      if (next_point_ >= n) {
        finished_ = true;
        return;
      }
      begin_stage("dissolve", sim);
      if (lambda_mode_ && dissolved_steps_ >= point_steps_[next_point_]) begin_stage("equilibrate", sim);
    }
  }

  std::vector<std::string> series_columns() const override {
    return {"stage_1",     lambda_mode_ ? "lambda_1" : "V_diss_1", "eps_zz_1", "sigma_xx_over_sigma_xx0_1", "sigma_yy_over_sigma_yy0_1",
            "sigma_xx_Pa", "sigma_yy_Pa", "sigma_zz_Pa", "broken_tensile_1", "broken_shear_1", "kinetic_ratio_1"};
  }

  std::vector<double> series_row(const Simulation& sim) const override {
    const BreakCounts b = break_counts(sim, breaks0_);
    return {static_cast<double>(stages_.size()) - 1.0,
            lambda_mode_ ? schedule_lambda() : v_diss(),
            std::isfinite(height0_) ? (height0_ - cell_->height()) / height0_ : kNaN,
            cell_->stress_x() / sigma_xx0_,
            cell_->stress_y() / sigma_yy0_,
            cell_->stress_x(),
            cell_->stress_y(),
            cell_->axial_stress(),
            static_cast<double>(b.tensile),
            static_cast<double>(b.shear),
            kinetic_ratio(sim)};
  }

  json summary(const Simulation& sim) const override {
    json j;
    j["kind"] = kind();
    j["cell"] = cell_->describe();
    j["stress_Pa"] = stress_;
    j["dissolution"] = lambda_mode_ ? json{{"mode", "cement (lambda)"},
                                          {"lambda_start_1", number(lambda_start_)},
                                          {"lambda_to_1", lambda_to_},
                                          {"dissolution_steps", dissolution_steps_},
                                          {"lambda_every", lambda_every_},
                                          {"lambda_points_1", lambda_points_}}
                                    : json{{"mode", "grains (V_diss, number fraction)"}, {"remove_fractions_1", fractions_}};
    j["height0_m"] = number(height0_);
    j["sigma_xx0_Pa"] = number(sigma_xx0_);
    j["sigma_yy0_Pa"] = number(sigma_yy0_);
    j["stages"] = stage_list();
    j["points"] = points_;
    j["servo_worst_window_deviation_dissolving_1"] = worst_dissolving_;
    j["servo_worst_window_deviation_equilibrating_1"] = worst_equilibrating_;
    j["servo_window_steps"] = eq_.criterion.check_every;
    j["completed"] = finished_;
    j["now"] = point(sim);
    return j;
  }

  std::string progress() const override {
    if (stages_.empty()) return "stressed dissolution";
    if (lambda_mode_) return fmt::format("{}, lambda {:.4g} -> {:.4g}", stage().name, schedule_lambda(), lambda_to_);
    return fmt::format("{}, V_diss {:.3g}", stage().name, v_diss());
  }

  long expected_steps(const Simulation&) const override {
    const long points = static_cast<long>(lambda_mode_ ? lambda_points_.size() : fractions_.size());
    return (2 + points) * equilibration_estimate() + (lambda_mode_ ? dissolution_steps_ : 0);
  }

  void write_fields(json& j) const override { fields(*this, StateWriter{j}); }
  void read_fields(const json& j) override { fields(*this, StateReader{j}); }

 private:
  template <class Self, class F>
  static void fields(Self& s, F&& f) {
    f("height0", s.height0_);
    f("sigma_xx0", s.sigma_xx0_);
    f("sigma_yy0", s.sigma_yy0_);
    f("breaks0", s.breaks0_);
    f("particles0", s.particles0_);
    f("solid0", s.solid0_);
    f("lambda_start", s.lambda_start_);
    f("applied_fraction", s.applied_fraction_);
    f("dissolved_steps", s.dissolved_steps_);
    f("point_steps", s.point_steps_);
    f("next_point", s.next_point_);
    f("removed", s.removed_);
    f("removal_order", s.removal_order_);
    f("window_sum", s.window_sum_);
    f("window_steps", s.window_steps_);
    f("worst_dissolving", s.worst_dissolving_);
    f("worst_equilibrating", s.worst_equilibrating_);
    f("points", s.points_);
  }

  double schedule_lambda() const {
    return std::isfinite(lambda_start_) ? lambda_start_ + applied_fraction_ * (lambda_to_ - lambda_start_) : kNaN;
  }
  double v_diss() const { return particles0_ > 0 ? static_cast<double>(removed_) / static_cast<double>(particles0_) : 0.0; }

  // Every bond's lambda at schedule fraction f: lambda_b(f) = lambda_b(0) + f (lambda_to - lambda_b(0)),
  // reached from the values at the fraction applied so far (no per-bond start values needed).
  void apply_lambda(Simulation& sim, double f) {
    f = std::min(f, 1.0);
    if (f == applied_fraction_) return;
    BondModel& b = sim.bonds();
    const double scale = (1.0 - f) / (1.0 - applied_fraction_);
    for (auto& v : b.values) v.lambda = f >= 1.0 ? lambda_to_ : lambda_to_ + (v.lambda - lambda_to_) * scale;
    b.update_constants(sim.particles());
    applied_fraction_ = f;
  }

  // Removes particles (first in removal_order_ still present) until round(fraction N0) are gone.
  void remove_to(Simulation& sim, double fraction) {
    const long goal = std::lround(fraction * static_cast<double>(particles0_));
    if (goal <= removed_) return;
    const std::unordered_set<int64_t> ids(removal_order_.begin() + removed_, removal_order_.begin() + goal);
    const ParticleStore& P = sim.particles();
    std::vector<uint8_t> flag(P.size(), 0);
    for (size_t k = 0; k < P.size(); ++k) flag[k] = ids.count(P.id[k]) ? 1 : 0;
    sim.remove_particles(flag);
    removed_ = goal;
  }

  json point(const Simulation& sim) const {
    const BreakCounts b = break_counts(sim, breaks0_);
    json p = {{"step", sim.steps()},
              {"time_s", sim.time()},
              {"eps_zz_1", number(std::isfinite(height0_) ? (height0_ - cell_->height()) / height0_ : kNaN)},
              {"sigma_xx_over_sigma_xx0_1", number(cell_->stress_x() / sigma_xx0_)},
              {"sigma_yy_over_sigma_yy0_1", number(cell_->stress_y() / sigma_yy0_)},
              {"sigma_xx_Pa", cell_->stress_x()},
              {"sigma_yy_Pa", cell_->stress_y()},
              {"sigma_zz_Pa", cell_->axial_stress()},
              {"broken_tensile_1", b.tensile},
              {"broken_shear_1", b.shear},
              {"kinetic_ratio_1", number(kinetic_ratio(sim))}};
    if (lambda_mode_) {
      p["lambda_1"] = number(schedule_lambda());
      p["lambda_mean_intact_1"] = number(sim.bond_model() ? sim.bond_model()->lambda_mean() : kNaN);
    } else {
      p["V_diss_1"] = v_diss();
      p["removed_particles"] = removed_;
      p["removed_solid_volume_fraction_1"] = std::isfinite(solid0_) ? 1.0 - solid_volume(sim.particles()) / solid0_ : 0.0;
    }
    return p;
  }

  // configuration
  double stress_ = 0;
  uint64_t seed_ = 0;
  bool lambda_mode_ = true;
  double lambda_to_ = 0;
  long dissolution_steps_ = 0, lambda_every_ = 50;
  std::vector<double> lambda_points_, fractions_;
  // state
  double height0_ = kNaN, sigma_xx0_ = kNaN, sigma_yy0_ = kNaN, solid0_ = kNaN, lambda_start_ = kNaN;
  size_t breaks0_ = 0;
  long particles0_ = 0;
  double applied_fraction_ = 0.0;
  long dissolved_steps_ = 0;
  std::vector<long long> point_steps_;
  size_t next_point_ = 0;
  long removed_ = 0;
  std::vector<int64_t> removal_order_;
  double window_sum_ = 0.0;
  long window_steps_ = 0;
  double worst_dissolving_ = 0.0, worst_equilibrating_ = 0.0;
  json points_ = json::array();
};

const bool registered = [] {
  LabTestRegistry::instance().add(kUniaxialStrain, [] { return std::make_unique<UniaxialStrainTest>(); });
  LabTestRegistry::instance().add(kStressedDissolution, [] { return std::make_unique<StressedDissolutionTest>(); });
  return true;
}();

}  // namespace
}  // namespace porescale::lab

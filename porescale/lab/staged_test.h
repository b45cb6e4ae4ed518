// The base every lab test stands on: a list of stages (each with its first step, length, largest
// kinetic ratio and what ended it), the equilibrium criterion of the stage being held
// (lab_test.h: stress deviation and kinetic ratio below their tolerances for `hold` checks in a
// row), the series-row flag and a named-state checkpoint: each test lists its own state fields once
// (fields(Self&, F&&)) and they are written to and read from the checkpoint by name.
//
// A test derives from StagedTest, calls begin_stage() at each stage, equilibrated() on each step
// of a stage held to equilibrium (it throws after equilibrium_max_steps), begin_step() at the start
// of control(), and supplies attach() (its walls after a restore), update_cell() (the cell's areas
// follow the walls) and write_fields()/read_fields().
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/simulation.h"
#include "lab/lab_test.h"

namespace porescale::lab {

using nlohmann::json;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// NaN is not JSON: null instead.
inline json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
inline double from_number(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

// A test's state fields, listed once (fields(self, f)) and written or read by name.
struct StateWriter {
  json& j;
  void operator()(const char* key, const double& v) const { j[key] = number(v); }
  void operator()(const char* key, const Vec3& v) const { j[key] = {v.x(), v.y(), v.z()}; }
  template <class T>
  void operator()(const char* key, const T& v) const { j[key] = v; }
};
struct StateReader {
  const json& j;
  void operator()(const char* key, double& v) const { v = from_number(j.at(key)); }
  void operator()(const char* key, Vec3& v) const { v = Vec3(j.at(key)[0].get<double>(), j.at(key)[1].get<double>(), j.at(key)[2].get<double>()); }
  template <class T>
  void operator()(const char* key, T& v) const { v = j.at(key).get<T>(); }
};

class StagedTest : public LabTest {
 public:
  bool wants_row() const override { return row_wanted_; }
  json state() const override {
    json j;
    json st = json::array();
    for (const auto& s : stages_) st.push_back(to_json(s));
    j["stages"] = st;
    j["eq_streak"] = eq_.streak;
    j["eq_last_deviation"] = number(eq_.last_deviation);
    j["eq_last_kinetic"] = number(eq_.last_kinetic);
    j["eq_steps"] = eq_steps_;
    j["finished"] = finished_;
    write_fields(j);
    return j;
  }
  void restore(const json& j, Simulation& sim) override {
    stages_.clear();
    for (const auto& s : j.at("stages")) stages_.push_back(stage_from_json(s));
    eq_.streak = j.at("eq_streak").get<int>();
    eq_.last_deviation = from_number(j.at("eq_last_deviation"));
    eq_.last_kinetic = from_number(j.at("eq_last_kinetic"));
    eq_steps_ = j.at("eq_steps").get<long>();
    finished_ = j.at("finished").get<bool>();
    attach(sim);
    row_wanted_ = false;
    read_fields(j);
  }

 protected:
  // The walls of the test's cell after a restore, and the cell's areas following its walls.
  virtual void attach(Simulation& sim) = 0;
  virtual void update_cell() = 0;
  // The test's own state fields (besides the stages and the equilibrium streak).
  virtual void write_fields(json& j) const = 0;
  virtual void read_fields(const json& j) = 0;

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

  // One step of a stage held to equilibrium, `deviation` the relative stress deviation (evaluated
  // on check steps only); true once equilibrated (the stage's end recorded), throws after max_steps.
  template <class Deviation>
  bool equilibrated(const Simulation& sim, Deviation&& deviation) {
    ++eq_steps_;
    const bool done = eq_.check(sim, eq_steps_, deviation);
    if (eq_steps_ % eq_.criterion.check_every == 0 && std::isfinite(eq_.last_kinetic))
      stage().max_kinetic_ratio = std::max(stage().max_kinetic_ratio, eq_.last_kinetic);
    if (done) {
      stage().end = eq_.end();
      return true;
    }
    if (eq_steps_ >= eq_.criterion.max_steps)
      throw Error(fmt::format("{} test: stage '{}' did not reach equilibrium in {} steps (equilibrium_max_steps): stress deviation {:.3g}, "
                              "kinetic ratio {:.3g}; raise equilibrium_max_steps or check the servo settings",
                              kind(), stage().name, eq_.criterion.max_steps, eq_.last_deviation, eq_.last_kinetic));
    return false;
  }

  json stage_list() const {
    json st = json::array();
    for (const auto& s : stages_) st.push_back(to_json(s));
    return st;
  }
  long equilibration_estimate() const { return 10L * eq_.criterion.check_every * eq_.criterion.hold; }

  // Start of control(): false once finished; the cell's areas follow the walls.
  bool begin_step() {
    row_wanted_ = false;
    if (finished_) return false;
    update_cell();
    return true;
  }

  Equilibrium eq_;
  long eq_steps_ = 0;  // steps of the current stage counted by equilibrated() (or by the test)
  std::vector<StageStats> stages_;
  bool row_wanted_ = false, finished_ = false;
};

}  // namespace porescale::lab

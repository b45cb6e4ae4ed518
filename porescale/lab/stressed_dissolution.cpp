// The stressed dissolution test (seed section 5.4.1, Fig. 5.9) on a box cell.
// Equations, stages, keys and limits in lab/stressed_dissolution.h.
#include "lab/stressed_dissolution.h"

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
#include "bond/dissolution.h"
#include "pack/packing.h"
#include "lab/box_test.h"
#include "porelab/toml_reader.h"

namespace porescale::lab {
namespace {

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
        removal_order_ = removal_order(sim.particles().id, seed_ ^ 0x6a09e667f3bcc909ULL);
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
    dissolve_cement_linearly(sim.bonds(), sim.particles(), lambda_to_, applied_fraction_, f);
    applied_fraction_ = f;
  }

  // Removes particles (first in removal_order_ still present) until round(fraction N0) are gone.
  void remove_to(Simulation& sim, double fraction) {
    const long goal = std::lround(fraction * static_cast<double>(particles0_));
    if (goal <= removed_) return;
    sim.remove_particles(removal_flags(sim.particles().id, removal_order_, static_cast<size_t>(removed_), static_cast<size_t>(goal)));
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

const bool stressed_dissolution_registered = [] {
  LabTestRegistry::instance().add(kStressedDissolution, [] { return std::make_unique<StressedDissolutionTest>(); });
  return true;
}();

}  // namespace
}  // namespace porescale::lab

// Isotropic compaction (lab/isotropic_compaction.h: keys, stages, measurements and limits).
#include "lab/isotropic_compaction.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "lab/box_test.h"
#include "lab/cell.h"
#include "lab/staged_test.h"
#include "porelab/toml_reader.h"

namespace porescale::lab {
namespace {

class IsotropicCompactionTest final : public StagedTest {
 public:
  const char* kind() const override { return kIsotropicCompaction; }

  void configure(const porelab::TomlTable& t, Simulation& sim, uint64_t) override {
    if (sim.particles().size() == 0) t.fail("kind", "the isotropic compaction needs particles");
    const std::string shape = t.string("shape", "cylinder");
    t.require(shape == "cylinder" || shape == "cuboid", "shape", "must be \"cylinder\" or \"cuboid\"");
    stresses_ = t.quantities("stresses", porelab::dim::pressure);
    t.require(!stresses_.empty(), "stresses", "must not be empty");
    for (size_t k = 0; k < stresses_.size(); ++k)
      t.require(stresses_[k] > 0 && (k == 0 || stresses_[k] > stresses_[k - 1]), "stresses", "must increase, each > 0 (Pa, compressive)");
    if (t.has("target_porosity")) {
      target_porosity_ = t.quantity("target_porosity", porelab::dim::none);
      t.require(target_porosity_ > 0 && target_porosity_ < 1, "target_porosity", "must be in (0, 1)");
    }
    if (t.has("unload_to")) {
      t.require(!std::isfinite(target_porosity_), "unload_to", "not with target_porosity (the test ends on reaching it)");
      unload_to_ = t.quantity("unload_to", porelab::dim::pressure);
      t.require(unload_to_ > 0 && unload_to_ < stresses_.front(), "unload_to", "must be in (0, the first of stresses)");
    }
    max_velocity_ = t.quantity("max_velocity", porelab::dim::velocity, max_velocity_);
    t.require(max_velocity_ > 0, "max_velocity", "must be > 0 (servo speed limit, m/s)");
    eq_.criterion = read_equilibrium(t);
    const CellMaterials materials = cell_materials(t, sim);
    std::array<int, 2> segments{8, 4};
    cell_ = read_cell(t, sim.particles(), shape, /*lateral=*/true, segments);
    cell_->build(sim, materials);
    t.finish();
    solid_ = solid_volume(sim.particles());
  }

  void start(Simulation& sim) override {
    row_wanted_ = false;
    next(sim, 0);
    row_wanted_ = false;
  }

  bool control(Simulation&) override { return begin_step(); }

  void observe(const Simulation& sim) override {
    ++stage().steps;
    const long n = static_cast<long>(stresses_.size());
    if (index_ == n + 1) {  // settling between the stopped walls
      if (!settled(sim)) return;
      points_.push_back(point(sim, 0.0));
      stage().end["porosity_1"] = porosity();
      row_wanted_ = true;
      finished_ = true;
      return;
    }
    if (index_ < n && std::isfinite(target_porosity_) && porosity() <= target_porosity_) {
      // reached while loading: the walls stop here and the sample settles between them
      reached_at_ = stress_of(index_);
      stop_energy_ = sim.elastic_energy();
      stage().end = {{"criterion", fmt::format("porosity reached target_porosity = {:g}", target_porosity_)}, {"porosity_1", porosity()}};
      next(sim, n + 1);
      return;
    }
    const double target = stress_of(index_);
    const bool done = equilibrated(sim, [&] {
      double dev = std::max(std::abs(cell_->axial_stress() / target - 1.0), std::abs(cell_->lateral_stress() / target - 1.0));
      return std::max(dev, cell_->lateral_deviation(target) / 5.0);
    });
    if (!done) return;
    json p = point(sim, target);
    stage().end["porosity_1"] = p["porosity_1"];
    points_.push_back(std::move(p));
    row_wanted_ = true;
    if (index_ + 1 < n)
      next(sim, index_ + 1);
    else if (index_ < n && unload_to_ > 0)
      next(sim, n);
    else
      finished_ = true;  // the last stage held (a target porosity not reached: target_reached_at_Pa null)
  }

  std::vector<std::string> series_columns() const override {
    // (contacts per particle and the largest overlap are in every run's series)
    return {"test_stage_1", "sigma_target_Pa", "sigma_a_Pa", "sigma_lat_Pa", "porosity_1", "kinetic_ratio_1"};
  }

  std::vector<double> series_row(const Simulation& sim) const override {
    return {static_cast<double>(stages_.size()) - 1.0, stress_of(index_), cell_->axial_stress(), cell_->lateral_stress(), porosity(),
            kinetic_ratio(sim)};
  }

  json summary(const Simulation& sim) const override {
    json j;
    j["kind"] = kind();
    j["cell"] = cell_->describe();
    j["stresses_Pa"] = stresses_;
    if (unload_to_ > 0) j["unload_to_Pa"] = unload_to_;
    j["stages"] = stage_list();
    j["points"] = points_;
    if (std::isfinite(target_porosity_)) {
      j["target_porosity_1"] = target_porosity_;
      j["target_reached_at_Pa"] = number(reached_at_);
    }
    j["complete"] = finished_;
    j["now"] = point(sim, stress_of(index_));
    return j;
  }

  std::string progress() const override {
    return fmt::format("{} (porosity {:.4f}, stress deviation {:.2g}, kinetic ratio {:.2g})", stages_.empty() ? "" : stage().name, porosity(),
                       eq_.last_deviation, eq_.last_kinetic);
  }

  long expected_steps(const Simulation&) const override {
    return static_cast<long>(stresses_.size() + (unload_to_ > 0 ? 1 : 0)) * equilibration_estimate();
  }

  void write_fields(json& j) const override { fields(*this, StateWriter{j}); }
  void read_fields(const json& j) override { fields(*this, StateReader{j}); }

 protected:
  void attach(Simulation& sim) override { cell_->attach(sim); }
  void update_cell() override { cell_->update(); }

 private:
  // Settled between stopped walls: the kinetic energy below equilibrium_kinetic_ratio times the
  // elastic energy stored when the walls stopped, for `hold` checks in a row.  (Not the kinetic
  // ratio of lab::Equilibrium: a frictionless packing held above its jamming density relaxes
  // towards zero stored energy, and that ratio grows without bound.)
  bool settled(const Simulation& sim) {
    const EquilibriumCriterion& c = eq_.criterion;
    if (++eq_steps_ % c.check_every != 0) return false;
    const double ratio = (sim.translational_energy() + sim.rotational_energy()) / stop_energy_;
    eq_.last_kinetic = ratio;
    eq_.last_deviation = 0.0;
    eq_.streak = ratio < c.kinetic_tolerance ? eq_.streak + 1 : 0;
    if (eq_.streak >= c.hold) {
      stage().end = {{"criterion", fmt::format("kinetic energy below {:g} of the elastic energy at the stop for {} checks {} steps apart",
                                               c.kinetic_tolerance, c.hold, c.check_every)},
                     {"kinetic_over_stop_energy", ratio}};
      return true;
    }
    if (eq_steps_ >= c.max_steps)
      throw Error(fmt::format("{} test: stage '{}' did not settle in {} steps (equilibrium_max_steps): kinetic energy {:.3g} of the "
                              "elastic energy at the stop",
                              kind(), stage().name, c.max_steps, ratio));
    return false;
  }

  template <class Self, class F>
  static void fields(Self& s, F&& f) {
    f("stop_energy", s.stop_energy_);
    f("index", s.index_);
    f("points", s.points_);
    f("reached_at", s.reached_at_);
  }

  // stage k < n: stresses_[k]; k == n: the unloading; k == n + 1: settling at the target porosity
  // between stopped walls (no stress target: 0)
  double stress_of(long k) const {
    const long n = static_cast<long>(stresses_.size());
    return k < n ? stresses_[static_cast<size_t>(k)] : k == n ? unload_to_ : 0.0;
  }
  std::string stage_name(long k) const {
    const long n = static_cast<long>(stresses_.size());
    return k < n    ? fmt::format("compact {:g} MPa", 1e-6 * stress_of(k))
           : k == n ? fmt::format("unload {:g} MPa", 1e-6 * unload_to_)
                    : fmt::format("settle at porosity {:g}", target_porosity_);
  }
  void next(const Simulation& sim, long k) {
    index_ = k;
    begin_stage(stage_name(k), sim);
    if (k == static_cast<long>(stresses_.size()) + 1) {
      cell_->axial_fixed();
      cell_->lateral_fixed();
    } else {
      cell_->axial_servo(stress_of(k), max_velocity_);
      cell_->lateral_servo(stress_of(k), max_velocity_);
    }
  }
  double porosity() const { return 1.0 - solid_ / cell_->volume(); }
  static double coordination(const Simulation& sim) {
    return 2.0 * static_cast<double>(sim.touching_pairs()) / static_cast<double>(sim.particles().size());
  }
  json point(const Simulation& sim, double target) const {
    return {{"sigma_target_Pa", target},
            {"sigma_a_Pa", cell_->axial_stress()},
            {"sigma_lat_Pa", cell_->lateral_stress()},
            {"porosity_1", porosity()},
            {"coordination_1", coordination(sim)},
            {"max_overlap_1", sim.max_overlap_fraction()},
            {"volume_m3", cell_->volume()},
            {"step", sim.steps()}};
  }

  std::vector<double> stresses_;
  double target_porosity_ = kNaN, unload_to_ = 0.0, max_velocity_ = 0.5, solid_ = 0.0, reached_at_ = kNaN, stop_energy_ = 0.0;
  std::unique_ptr<Cell> cell_;
  long index_ = 0;
  json points_ = json::array();
};

const bool isotropic_compaction_registered = [] {
  LabTestRegistry::instance().add(kIsotropicCompaction, [] { return std::make_unique<IsotropicCompactionTest>(); });
  return true;
}();

}  // namespace
}  // namespace porescale::lab

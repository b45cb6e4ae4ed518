// The uniaxial strain (oedometer) test (seed section 6.3, Figs. 6.5-6.7) on a box cell.
// Equations, stages, keys and limits in lab/uniaxial_strain.h.
#include "lab/uniaxial_strain.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <unordered_set>

#include "bond/cement.h"
#include "bond/fragments.h"
#include "bond/bond_model.h"
#include "pack/packing.h"
#include "lab/box_test.h"
#include "porelab/toml_reader.h"

namespace porescale::lab {
namespace {

constexpr porelab::Dimension kStressRate{{-1, 1, -3, 0}};  // Pa/s
const double kHcpFraction = std::numbers::pi / (3.0 * std::sqrt(2.0));  // solid fraction of HCP, -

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
      load_points_.push_back(point(sim, "seated", seating_));
      begin_stage("load", sim);
      return;
    }
    if (name == "load") {
      const double goal = rate_ > 0 ? max_stress_ : steps_[static_cast<size_t>(load_index_)];
      if (rate_ > 0) {
        while (next_report_ < report_.size() && target_ >= report_[next_report_]) {
          load_points_.push_back(point(sim, "ramp", report_[next_report_]));
          const double kr = kinetic_ratio(sim);  // a ramp's quasi-static check: at its points and final hold
          if (std::isfinite(kr)) stage().max_kinetic_ratio = std::max(stage().max_kinetic_ratio, kr);
          ++next_report_;
          row_wanted_ = true;
        }
        if (target_ < max_stress_) return;
      }
      if (!equilibrated(sim, goal, false)) return;
      load_points_.push_back(point(sim, "equilibrium", goal));
      row_wanted_ = true;
      if (rate_ <= 0 && load_index_ + 1 < static_cast<long>(steps_.size())) {
        ++load_index_;
        eq_.reset();
        eq_steps_ = 0;
        return;
      }
      end_of_loading_ = point(sim, "end of loading", goal);
      if (unload_to_ > 0)
        begin_stage("unload", sim);
      else
        finished_ = true;
      return;
    }
    if (name == "unload") {
      if (rate_ > 0) {
        // the report stresses below max_stress, passed on the way down (the unloading branch)
        while (next_report_ > 0 && target_ <= report_[next_report_ - 1]) {
          const double s = report_[--next_report_];
          if (s >= max_stress_ || s <= unload_to_) continue;
          unload_points_.push_back(point(sim, "ramp", s));
          row_wanted_ = true;
        }
        if (target_ > unload_to_) return;
      }
      if (!equilibrated(sim, unload_to_, false)) return;
      unload_points_.push_back(point(sim, "equilibrium", unload_to_));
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
    j["cement_volume_fraction_1"] = cement_fraction(sim);
    j["porosity_with_cement_mapping"] =
        fragments_ ? "porosity_with_cement = porosity_eq62: the grain volume already counts each agglomerate's HCP cells (cement-filled)"
                   : "seed Eq. 4.3: porosity_with_cement = 1 - (1 - porosity_eq62) / (1 - V_c), V_c = cement_volume_fraction_1 at "
                     "cementation (lambda, bonds / particles)";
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
  // Cement share of the solid at cementation, seed Eq. 4.3 (bond/cement.h); 0 without bonds.
  // Broken cement stays in the sample as solid, so the value at cementation holds throughout.
  static double cement_fraction(const Simulation& sim) {
    const BondModel* b = sim.bond_model();
    if (!b || b->report.particles <= 0 || !std::isfinite(b->report.lambda_mean)) return 0.0;
    return cement_volume_fraction(b->report.lambda_mean, static_cast<double>(b->report.bonds_made) / static_cast<double>(b->report.particles));
  }

  // `nominal`: the stress the point is recorded for (a report stress, a load step, the seating
  // stress; NaN for none), which the target passes at the step the point is taken.
  json point(const Simulation& sim, const char* what, double nominal = kNaN) const {
    const Measure m = measure(sim);
    return {{"at", what},
            {"step", sim.steps()},
            {"time_s", sim.time()},
            {"sigma_nominal_Pa", number(nominal)},
            {"sigma_target_Pa", target_},
            {"sigma_v_Pa", m.sigma_v},
            {"sigma_xx_Pa", m.sigma_xx},
            {"sigma_yy_Pa", m.sigma_yy},
            {"sigma_h_Pa", m.sigma_h},
            {"eps_zz_1", number(m.eps_zz)},
            {"porosity_eq62_1", number(m.porosity_eq62)},
            {"porosity_measured_1", m.porosity_measured},
            {"porosity_with_cement_1", number(fragments_ ? m.porosity_eq62 : porosity_with_cement(m.porosity_eq62, cement_fraction(sim)))},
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

const bool uniaxial_strain_registered = [] {
  LabTestRegistry::instance().add(kUniaxialStrain, [] { return std::make_unique<UniaxialStrainTest>(); });
  return true;
}();

}  // namespace
}  // namespace porescale::lab

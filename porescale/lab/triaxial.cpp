#include "lab/triaxial.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "bond/bond_model.h"
#include "lab/analysis.h"
#include "porelab/toml_reader.h"

namespace porescale::lab {

// A curve point in checkpoints: its fields in order.
void to_json(nlohmann::json& j, const TriaxialPoint& q) {
  j = {q.axial_strain, q.radial_strain, q.radial_strain_particles, q.volumetric_strain, q.sigma1, q.sigma3, q.deviatoric,
          q.segment_deviation, q.kinetic_ratio, q.tensile, q.shear, q.mixed, q.time, q.step};
}

void from_json(const nlohmann::json& j, TriaxialPoint& q) {
  q.axial_strain = j[0];
  q.radial_strain = j[1];
  q.radial_strain_particles = j[2];
  q.volumetric_strain = j[3];
  q.sigma1 = j[4];
  q.sigma3 = j[5];
  q.deviatoric = j[6];
  q.segment_deviation = j[7];
  q.kinetic_ratio = j[8];
  q.tensile = j[9];
  q.shear = j[10];
  q.mixed = j[11];
  q.time = j[12];
  q.step = j[13];
}

void TriaxialTest::configure(const porelab::TomlTable& t, Simulation& sim, uint64_t) {
  s_.shape = t.string("shape", s_.shape);
  t.require(s_.shape == "cylinder" || s_.shape == "cuboid", "shape", "must be \"cylinder\" or \"cuboid\"");
  s_.confining_stress = t.quantity("confining_stress", porelab::dim::pressure);
  t.require(s_.confining_stress >= 0, "confining_stress", "must be >= 0 (sigma_3; 0 for a UCS test)");
  s_.seating_stress = t.quantity("seating_stress", porelab::dim::pressure, s_.seating_stress);
  t.require(s_.seating_stress > 0, "seating_stress", "must be > 0");
  s_.axial_strain_rate = t.quantity("axial_strain_rate", porelab::dim::rate, s_.axial_strain_rate);
  t.require(s_.axial_strain_rate > 0, "axial_strain_rate", "must be > 0 (1/s)");
  s_.max_axial_strain = t.quantity("max_axial_strain", porelab::dim::none, s_.max_axial_strain);
  t.require(s_.max_axial_strain > 0 && s_.max_axial_strain < 0.5, "max_axial_strain", "must be in (0, 0.5)");
  s_.end_strain_ratio = t.quantity("end_strain_ratio", porelab::dim::none, s_.end_strain_ratio);
  t.require(s_.end_strain_ratio > 1, "end_strain_ratio", "must be > 1 (multiple of the strain at peak)");
  s_.end_drop = t.quantity("end_drop", porelab::dim::none, s_.end_drop);
  s_.min_axial_strain = t.quantity("min_axial_strain", porelab::dim::none, s_.min_axial_strain);
  t.require(s_.min_axial_strain >= 0 && s_.min_axial_strain < s_.max_axial_strain, "min_axial_strain",
            "must be in [0, max_axial_strain) (the post-peak end criterion applies only beyond it)");
  t.require(s_.end_drop >= 0 && s_.end_drop < 1, "end_drop", "must be in [0, 1) (0: run to max_axial_strain)");
  s_.max_velocity = t.quantity("max_velocity", porelab::dim::velocity, s_.max_velocity);
  t.require(s_.max_velocity > 0, "max_velocity", "must be > 0 (servo speed limit, m/s)");
  s_.mid_band = t.quantity("mid_band", porelab::dim::none, s_.mid_band);
  t.require(s_.mid_band > 0 && s_.mid_band <= 0.5, "mid_band", "must be in (0, 0.5] (fraction of the height each side of mid-height)");
  s_.record_every = t.integer("record_every", s_.record_every);
  t.require(s_.record_every > 0, "record_every", "must be > 0 (steps)");
  s_.equilibrium = read_equilibrium(t);
  eq_.criterion = s_.equilibrium;
  if (sim.particles().size() == 0) t.fail("kind", "the triaxial test needs particles");
  const CellMaterials materials = cell_materials(t, sim);
  has_membrane_ = s_.confining_stress > 0.0;
  if (s_.shape == "cuboid")
    t.require(has_membrane_, "confining_stress", "must be > 0 for a cuboid sample (its side walls cannot stand back for a UCS)");
  std::array<int, 2> segments{s_.segments_theta, s_.segments_z};
  cell_ = read_cell(t, sim.particles(), s_.shape, has_membrane_, segments);
  s_.segments_theta = segments[0];
  s_.segments_z = segments[1];
  cell_->build(sim, materials);
  t.finish();
  // quasi-static indicator inputs
  double d = 0.0, rho = 0.0;
  for (size_t p = 0; p < sim.particles().size(); ++p) {
    d += 2.0 * sim.particles().radius[p];
    rho += sim.particles().mass[p] / (4.0 / 3.0 * M_PI * std::pow(sim.particles().radius[p], 3));
  }
  mean_diameter_ = d / static_cast<double>(sim.particles().size());
  density_ = rho / static_cast<double>(sim.particles().size());
}

void TriaxialTest::start(Simulation& sim) {
  begin_stage("consolidate", sim);
  row_wanted_ = false;  // the first row comes after the first step
  breaks_seen_ = sim.bond_model() ? sim.bond_model()->breaks().size() : 0;
  // the consolidation's controls, set once: wall controls persist (and a restart restores them)
  cell_->axial_servo(has_membrane_ ? s_.confining_stress : s_.seating_stress, s_.max_velocity);
  if (has_membrane_) cell_->lateral_servo(s_.confining_stress, s_.max_velocity);
}

bool TriaxialTest::control(Simulation&) { return begin_step(); }

double TriaxialTest::ring_radial_strain(const Simulation& sim) const {
  if (ring_ids_.empty()) return 0.0;
  std::unordered_map<int64_t, size_t> slot;
  slot.reserve(ring_ids_.size() * 2);
  for (size_t k = 0; k < ring_ids_.size(); ++k) slot[ring_ids_[k]] = k;
  const ParticleStore& P = sim.particles();
  double now = 0.0, before = 0.0;
  for (size_t p = 0; p < P.size(); ++p) {
    auto it = slot.find(P.id[p]);
    if (it == slot.end()) continue;
    const Vec3 d = P.position[p] - ring_centre_;
    now += std::hypot(d.x(), d.y());
    before += ring_rho0_[it->second];
  }
  return before > 0.0 ? -(now - before) / before : 0.0;
}

void TriaxialTest::begin_shear(const Simulation& sim) {
  stage().steps = eq_steps_;
  stage().end = eq_.end();
  // bottom minus top platen stress: the membrane's net axial push on the sample, Pa
  stage().end["platen_stress_difference_Pa"] = cell_->bottom->stress - cell_->top->stress;
  begin_stage("shear", sim);
  height0_ = cell_->height();
  size0_ = cell_->lateral_size();
  // the particle ring at mid-height
  const ParticleStore& P = sim.particles();
  const ParticleExtent e = particle_extent(P);
  ring_centre_ = e.centre;
  double dmax = 0.0;
  for (double r : P.radius) dmax = std::max(dmax, 2.0 * r);
  const double zmid = 0.5 * (cell_->bottom->point().z() + cell_->top->point().z());
  ring_ids_.clear();
  ring_rho0_.clear();
  for (size_t p = 0; p < P.size(); ++p) {
    const Vec3 d = P.position[p] - e.centre;
    const double rho = std::hypot(d.x(), d.y());
    if (std::abs(P.position[p].z() - zmid) <= s_.mid_band * height0_ && rho + P.radius[p] >= e.radius - dmax) {
      ring_ids_.push_back(P.id[p]);
      ring_rho0_.push_back(rho);
    }
  }
  tensile_ = shear_ = mixed_ = 0;
  breaks_seen_ = sim.bond_model() ? sim.bond_model()->breaks().size() : 0;
  cell_->axial_velocity(0.5 * s_.axial_strain_rate * height0_);
  curve_.clear();
  curve_.push_back(measure(sim));
  row_wanted_ = true;
}

void TriaxialTest::count_breaks(const Simulation& sim) {
  const BondModel* b = sim.bond_model();
  if (!b) return;
  const auto& br = b->breaks();
  for (; breaks_seen_ < br.size(); ++breaks_seen_) switch (br[breaks_seen_].mode) {
      case BreakMode::tensile: ++tensile_; break;
      case BreakMode::shear: ++shear_; break;
      case BreakMode::both: ++mixed_; break;
      default: break;
    }
}

TriaxialPoint TriaxialTest::measure(const Simulation& sim) const {
  TriaxialPoint q;
  q.axial_strain = height0_ > 0 ? (height0_ - cell_->height()) / height0_ : 0.0;
  q.radial_strain = has_membrane_ && size0_ > 0 ? (size0_ - cell_->lateral_size()) / size0_ : 0.0;
  q.radial_strain_particles = ring_radial_strain(sim);
  const double er = has_membrane_ ? q.radial_strain : q.radial_strain_particles;
  q.volumetric_strain = q.axial_strain + 2.0 * er;
  // without a membrane (UCS) the cross-section is the nominal one
  q.sigma1 = cell_->axial_stress();
  q.sigma3 = has_membrane_ ? cell_->lateral_stress() : 0.0;
  q.deviatoric = q.sigma1 - (has_membrane_ ? s_.confining_stress : 0.0);
  q.segment_deviation = segment_dev_count_ > 0 ? segment_dev_sum_ / static_cast<double>(segment_dev_count_) : 0.0;
  q.kinetic_ratio = kinetic_ratio(sim);
  q.tensile = tensile_;
  q.shear = shear_;
  q.mixed = mixed_;
  q.time = sim.time();
  q.step = sim.steps();
  return q;
}

void TriaxialTest::observe(const Simulation& sim) {
  if (stage_number() == 0) {
    const bool done = equilibrated(sim, [&] {
      const double target = has_membrane_ ? s_.confining_stress : s_.seating_stress;
      // the platens by their mean (a paired servo: the two differ by the membrane's net axial
      // push, which the servo cannot and should not remove), the membrane by its mean stress; a
      // single segment (a dozen contacts) only within 5x the tolerance, so one patch's
      // granularity cannot hold up the stage
      double dev = std::abs(cell_->axial_stress() - target) / target;
      if (has_membrane_) {
        dev = std::max(dev, std::abs(cell_->lateral_stress() / s_.confining_stress - 1.0));
        dev = std::max(dev, cell_->lateral_deviation(s_.confining_stress) / 5.0);
      }
      return dev;
    });
    if (done) begin_shear(sim);
    return;
  }
  ++eq_steps_;
  if (stage_number() != 1) return;
  count_breaks(sim);
  if (has_membrane_) {
    segment_dev_sum_ += cell_->lateral_deviation(s_.confining_stress);
    ++segment_dev_count_;
  }
  if (eq_steps_ % s_.record_every != 0) return;
  TriaxialPoint q = measure(sim);
  segment_dev_sum_ = 0.0;
  segment_dev_count_ = 0;
  stages_.back().max_kinetic_ratio = std::max(stages_.back().max_kinetic_ratio, q.kinetic_ratio);
  curve_.push_back(q);
  if (q.deviatoric > peak_) {
    peak_ = q.deviatoric;
    strain_at_peak_ = q.axial_strain;
  }
  std::string reason;
  if (q.axial_strain >= s_.max_axial_strain) reason = fmt::format("axial strain reached max_axial_strain = {:g}", s_.max_axial_strain);
  else if (s_.end_drop > 0 && peak_ > 0 && q.axial_strain >= s_.min_axial_strain && q.axial_strain >= s_.end_strain_ratio * strain_at_peak_ &&
           q.deviatoric <= (1 - s_.end_drop) * peak_)
    reason = fmt::format("axial strain {:.4g} >= {:g} x strain at peak and q {:.4g} Pa <= {:g} x peak", q.axial_strain, s_.end_strain_ratio,
                         q.deviatoric, 1 - s_.end_drop);
  if (!reason.empty()) {
    end_reason_ = reason;
    stage().steps = eq_steps_;
    stage().end = {{"criterion", reason}};
    finished_ = true;
    cell_->axial_fixed();
  }
  row_wanted_ = true;
}

std::vector<std::string> TriaxialTest::series_columns() const {
  return {"test_stage_1",        "axial_strain_1",      "radial_strain_1",  "radial_strain_particles_1", "volumetric_strain_1",
          "sigma1_Pa",           "sigma3_Pa",           "deviatoric_stress_Pa", "segment_deviation_1",   "kinetic_ratio_1",
          "broken_tensile_1",    "broken_shear_1",      "broken_mixed_1"};
}

std::vector<double> TriaxialTest::series_row(const Simulation& sim) const {
  const TriaxialPoint q = stage_number() == 0 ? TriaxialPoint{} : curve_.empty() ? TriaxialPoint{} : curve_.back();
  TriaxialPoint now = q;
  if (stage_number() == 0) {
    now.sigma1 = cell_->axial_stress();
    now.sigma3 = has_membrane_ ? cell_->lateral_stress() : 0.0;
  }
  return {static_cast<double>(stage_number()), now.axial_strain, now.radial_strain, now.radial_strain_particles, now.volumetric_strain,
          now.sigma1,                       now.sigma3,       now.deviatoric,    now.segment_deviation,       now.kinetic_ratio,
          static_cast<double>(now.tensile), static_cast<double>(now.shear), static_cast<double>(now.mixed)};
}

nlohmann::json TriaxialTest::summary(const Simulation& sim) const {
  nlohmann::json j;
  j["kind"] = kind();
  j["cell"] = cell_->describe();
  j["confining_stress_Pa"] = s_.confining_stress;
  j["axial_strain_rate_per_s"] = s_.axial_strain_rate;
  j["complete"] = finished_;
  j["end"] = end_reason_;
  j["stages"] = stage_list();
  j["curve_points"] = curve_.size();
  if (curve_.size() < 4) return j;
  TriaxialCurve c;
  TriaxialCurve cp;
  for (const auto& q : curve_) {
    c.axial_strain.push_back(q.axial_strain);
    c.radial_strain.push_back(has_membrane_ ? q.radial_strain : q.radial_strain_particles);
    c.deviatoric_stress.push_back(q.deviatoric);
    cp.axial_strain.push_back(q.axial_strain);
    cp.radial_strain.push_back(q.radial_strain_particles);
    cp.deviatoric_stress.push_back(q.deviatoric);
  }
  try {
    const TriaxialResult r = analyse_triaxial(c);
    j["youngs_Pa"] = r.youngs_Pa;
    j["poisson"] = r.poisson;
    j["peak_Pa"] = r.peak_Pa;
    j["peak_sigma1_Pa"] = r.peak_Pa + (has_membrane_ ? s_.confining_stress : 0.0);
    j["strain_at_peak"] = r.strain_at_peak;
    j["residual_Pa"] = r.residual_Pa;
    j["strain_at_residual"] = r.strain_at_residual;
    j["k_ac_Pa"] = r.k_ac_Pa;
    j["BI_p1"] = r.bi_p1;
    j["BI_p2"] = r.bi_p2;
    j["BI_p"] = r.bi_p;
    j["post_peak"] = r.post_peak;
    const TriaxialResult rp = analyse_triaxial(cp);
    j["poisson_particles"] = rp.poisson;
    // crack counts at peak and at the end
    for (const auto& q : curve_)
      if (q.axial_strain >= r.strain_at_peak) {
        j["cracks_at_peak"] = {{"tensile", q.tensile}, {"shear", q.shear}, {"mixed", q.mixed}};
        break;
      }
    for (const auto& q : curve_)
      if (q.axial_strain >= 1.5 * r.strain_at_peak) {
        j["steps_to_1.5x_strain_at_peak"] = q.step - stages_[1].first_step;
        break;
      }
  } catch (const Error& e) {
    j["analysis_error"] = e.what();
  }
  const TriaxialPoint& last = curve_.back();
  j["cracks_at_end"] = {{"tensile", last.tensile}, {"shear", last.shear}, {"mixed", last.mixed}};
  double worst_kinetic = 0.0;
  std::vector<double> dev, seg, dev_pre;
  for (size_t k = 1; k < curve_.size(); ++k) {
    if (has_membrane_) {
      dev.push_back(std::abs(curve_[k].sigma3 / s_.confining_stress - 1.0));
      seg.push_back(curve_[k].segment_deviation);
      if (curve_[k].axial_strain <= strain_at_peak_) dev_pre.push_back(dev.back());
    }
    worst_kinetic = std::max(worst_kinetic, curve_[k].kinetic_ratio);
  }
  if (has_membrane_ && !dev.empty()) {
    // crack bursts are dynamic events the membrane follows within a few hundred steps: the
    // hold is judged by its mean and 95th percentile over the curve points, the max reported too
    auto stats = [](std::vector<double> v) {
      double mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      std::sort(v.begin(), v.end());
      return nlohmann::json{{"mean", mean}, {"p95", v[static_cast<size_t>(0.95 * static_cast<double>(v.size() - 1))]}, {"max", v.back()}};
    };
    j["sigma3_deviation"] = stats(dev);
    if (!dev_pre.empty()) j["sigma3_deviation_pre_peak"] = stats(dev_pre);
    j["sigma3_segment_deviation"] = stats(seg);
  }
  const double p = has_membrane_ ? s_.confining_stress : std::max(s_.seating_stress, peak_);
  j["quasi_static"] = {{"max_kinetic_ratio", worst_kinetic},
                       {"inertial_number", s_.axial_strain_rate * mean_diameter_ * std::sqrt(density_ / p)}};
  (void)sim;
  return j;
}

std::string TriaxialTest::progress() const {
  switch (stage_number()) {
    case 0:
      return fmt::format("consolidating (stress deviation {:.2g}, kinetic ratio {:.2g})", eq_.last_deviation, eq_.last_kinetic);
    case 1: {
      const TriaxialPoint q = curve_.empty() ? TriaxialPoint{} : curve_.back();
      return fmt::format("shear eps_a {:.3f}%  q {:.4g} MPa (peak {:.4g})", 100 * q.axial_strain, 1e-6 * q.deviatoric, 1e-6 * peak_);
    }
    default: return "done";
  }
}

long TriaxialTest::expected_steps(const Simulation& sim) const {
  const double strain = std::min(s_.max_axial_strain, 0.02);
  return 20000 + static_cast<long>(strain / s_.axial_strain_rate / sim.dt());
}

template <class Self, class F>
void TriaxialTest::fields(Self& s, F&& f) {
  f("height0", s.height0_);
  f("size0", s.size0_);
  f("ring_centre", s.ring_centre_);
  f("ring_ids", s.ring_ids_);
  f("ring_rho0", s.ring_rho0_);
  f("breaks_seen", s.breaks_seen_);
  f("tensile", s.tensile_);
  f("shear", s.shear_);
  f("mixed", s.mixed_);
  f("segment_dev_sum", s.segment_dev_sum_);
  f("segment_dev_count", s.segment_dev_count_);
  f("curve", s.curve_);
  f("peak", s.peak_);
  f("strain_at_peak", s.strain_at_peak_);
  f("end", s.end_reason_);
}

void TriaxialTest::write_fields(nlohmann::json& j) const { fields(*this, StateWriter{j}); }
void TriaxialTest::read_fields(const nlohmann::json& j) { fields(*this, StateReader{j}); }

static const bool triaxial_registered = [] {
  LabTestRegistry::instance().add("triaxial", [] { return std::make_unique<TriaxialTest>(); });
  return true;
}();

}  // namespace porescale::lab

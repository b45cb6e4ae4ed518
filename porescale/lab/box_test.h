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
#include "lab/staged_test.h"
#include "porelab/toml_reader.h"

namespace porescale::lab {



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

// What both tests share: the box cell, its wall material and servo speed limit, on the staged
// base (lab/staged_test.h: stages, equilibrium, named state).
class BoxTest : public StagedTest {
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

  // One step of an equilibration towards `target`; true once equilibrated (throws after max_steps).
  bool equilibrated(const Simulation& sim, double target, bool lateral) {
    return StagedTest::equilibrated(sim, [&] { return deviation(target, lateral); });
  }

  void attach(Simulation& sim) override { cell_->attach(sim); }
  void update_cell() override { cell_->update(); }

 public:
  void start(Simulation& sim) override { begin_stage("consolidate", sim); }

 protected:
  std::unique_ptr<BoxCell> cell_;
  CellMaterials materials_;
  double max_velocity_ = 0.1;
};

}  // namespace porescale::lab

// Virtual lab tests as registered models: `[test] kind = "triaxial"` (triaxial.cpp),
// "uniaxial_strain" and "stressed_dissolution" (one file each, on box_test.h) and
// "isotropic_compaction" (isotropic_compaction.cpp).  A LabTest builds the sample's
// boundary (its own walls), drives the loading stages (wall servo targets and velocities, bond
// changes), measures what a rock-mechanics lab reports and writes its own series columns and
// summary keys.  Adding a test means one .cpp with a registrar (LabTestRegistry::add).
//
// The runner (run/runner.cpp) drives it, with the scene's [run] steps/duration as a cap:
//   configure  at scene load, after [particles], [[wall]] and [bonds] (reads [test], adds walls)
//   start      after Simulation::initialize (records the reference geometry)
//   each step: control(sim) (false ends the run: the test is complete), sim.step(), observe(sim)
//   series_row whenever a series row is written (every [output] series_every steps, and when
//              wants_row() says a stage or load step has just ended), summary at the end.
// A test's state (stage, counters, reference geometry, curve so far) goes into the checkpoint as
// JSON (state/restore), so a restarted test continues bit-identically.
//
// Conventions of every test: stresses in Pa and strains dimensionless, compression positive (an
// axial shortening is a positive strain, a bulging sample has a negative radial strain); the
// quasi-static indicator is the ratio of the particles' kinetic energy to the stored elastic
// energy (contacts and bonds), reported with its maximum over each stage.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/simulation.h"

namespace porelab {
class TomlTable;  // porelab/toml_reader.h
}

namespace porescale {

class LabTest {
 public:
  virtual ~LabTest() = default;
  virtual const char* kind() const = 0;

  // Reads the [test] table (and finishes it: unknown keys are errors), adds the test's walls.
  virtual void configure(const porelab::TomlTable& t, Simulation& sim, uint64_t seed) = 0;
  // After Simulation::initialize (a fresh run; a restart calls restore instead).
  virtual void start(Simulation& sim) = 0;
  // Before each step: sets the controls of the current stage.  Returns false when the test has
  // finished (the run then ends with status "completed").
  virtual bool control(Simulation& sim) = 0;
  // After each step: measurements and stage transitions.
  virtual void observe(const Simulation& sim) = 0;

  virtual std::vector<std::string> series_columns() const = 0;  // each names its unit
  virtual std::vector<double> series_row(const Simulation& sim) const = 0;
  // True right after a stage (or a load step) has ended, so that the series holds that state.
  virtual bool wants_row() const { return false; }
  // The test's summary keys (under "test" in summary.json).
  virtual nlohmann::json summary(const Simulation& sim) const = 0;
  // Short text for the progress line ("axial loading, eps_a 0.42%").
  virtual std::string progress() const = 0;
  // Estimate of the run's length in steps once started (for the default frame/series intervals).
  virtual long expected_steps(const Simulation& sim) const = 0;

  virtual nlohmann::json state() const = 0;
  virtual void restore(const nlohmann::json& state, Simulation& sim) = 0;
};

class LabTestRegistry {
 public:
  using Factory = std::function<std::unique_ptr<LabTest>()>;
  static LabTestRegistry& instance();
  void add(const std::string& kind, Factory f) { factories_[kind] = std::move(f); }
  // Throws Error naming the known kinds when `kind` is not registered.
  std::unique_ptr<LabTest> create(const std::string& kind) const;
  std::vector<std::string> kinds() const;

 private:
  std::map<std::string, Factory> factories_;
};

namespace lab {

// Kinetic energy (translational + rotational) over the stored elastic energy of contacts and
// bonds, -; infinite when nothing is stored yet.
double kinetic_ratio(const Simulation& sim);

// A running maximum per stage, reported in the summary.
struct StageStats {
  std::string name;
  long first_step = 0, steps = 0;
  double max_kinetic_ratio = 0.0;
  nlohmann::json end;  // what ended the stage (criterion and values)
};
nlohmann::json to_json(const StageStats& s);
StageStats stage_from_json(const nlohmann::json& j);

// The walls' materials of a lab cell (indices into sim.materials()): [test] platen_material and
// lateral_material (the membrane or the side walls), each defaulting to wall_material (a
// [[material]] name), else to a frictionless copy of the first material, added once as
// "lab_wall" (lubricated platens; a rough cell names a material with friction).
struct CellMaterials {
  int platen = 0, lateral = 0;
};
CellMaterials cell_materials(const porelab::TomlTable& t, Simulation& sim);

// End criterion of an equilibration (consolidation, hold) stage, checked every `check_every`
// steps: the stage has equilibrated once, for `hold` consecutive checks, the largest relative
// deviation of the servo-controlled stresses from their targets is below `stress_tolerance` and
// the kinetic ratio is below `kinetic_tolerance`; it fails (Error naming the stage) after
// `max_steps`.  [test] keys: equilibrium_stress_tolerance, equilibrium_kinetic_ratio,
// equilibrium_max_steps.
struct EquilibriumCriterion {
  double stress_tolerance = 0.01;
  double kinetic_tolerance = 1e-3;
  long check_every = 200;
  int hold = 5;
  long max_steps = 2000000;
};
EquilibriumCriterion read_equilibrium(const porelab::TomlTable& t);

class Equilibrium {
 public:
  // Call every step with the stage's step count; `deviation` is evaluated only on check steps.
  // Returns true once equilibrated; `end()` then says what ended it.
  template <class Deviation>
  bool check(const Simulation& sim, long stage_steps, Deviation&& deviation) {
    if (stage_steps % criterion.check_every != 0) return false;
    const double dev = deviation();
    const double kr = kinetic_ratio(sim);
    last_deviation = dev;
    last_kinetic = kr;
    streak = (dev < criterion.stress_tolerance && kr < criterion.kinetic_tolerance) ? streak + 1 : 0;
    return streak >= criterion.hold;
  }
  nlohmann::json end() const;
  void reset() { streak = 0; }
  EquilibriumCriterion criterion;
  int streak = 0;
  double last_deviation = 0.0, last_kinetic = 0.0;
};

}  // namespace lab
}  // namespace porescale

// Scenes (docs/scene-keys.md): a TOML file whose sections name the physics.  load_scene parses
// and validates every key (unknown, missing, wrong unit, out of range: an Error naming file, line,
// key and constraint) and builds the Simulation; only what the scene names is built.
//
//   [run]       steps | duration, seed, safety, dt, skin, max_overlap, threads, sort_interval,
//               density_scale
//   [output]    frames (count) | frame_every (steps), series_every (steps), checkpoint_every
//   [gravity]   acceleration = [0, 0, "-9.81 m/s^2"]
//   [damping]   local = 0.7                      (Cundall local damping)
//   [contact]   law = "hertz_mindlin" | "linear"; limit_damping = false (true: F_N >= 0)
//   [[material]] name, density, youngs, poisson, friction, restitution, stiffness_ratio
//   [particles] source = "lattice" | "random" | "file" | "frame", ...
//   [[wall]]    type = "plane" | "cylinder", geometry, material, motion or servo
//   [bonds]     cementation and bond properties (scene/scene_bonds.h)
//   [test]      a registered virtual lab test, kind = "triaxial" | ... (lab/lab_test.h); with a
//               test, [run] steps / duration are optional and cap the run's length
#pragma once
#include <cstdint>
#include <memory>
#include <string>


#include "engine/simulation.h"

namespace porescale {

// Limits of a run: steps (and intervals in steps) up to 1e15, threads up to 4096.
inline constexpr long kMaxSteps = 1'000'000'000'000'000L;
inline constexpr long kMaxThreads = 4096;

struct RunControl {
  std::string name = "run";
  uint64_t seed = 0;
  long steps = 0;           // steps to run (from `steps` or `duration` / dt)
  double duration = 0.0;    // s, if given instead of steps
  int threads = 0;          // 0: OpenMP default
  long series_every = 0;    // steps between series rows (0: ~1000 rows)
  long frame_every = 0;     // steps between frames (0: from `frames`)
  long frames = 10;         // number of frames when frame_every is not given
  long checkpoint_every = 0;  // steps between checkpoints (0: every frame)
  double density_scale = 1.0;  // density (mass) scaling for quasi-static runs: every material's density x this
};

class LabTest;  // lab/lab_test.h

struct Scene {
  std::string path;  // file it came from ("<embedded demo>" for the demo)
  std::string text;  // the scene's TOML text, stored in run.h5
  RunControl run;
  std::shared_ptr<LabTest> test;  // the [test] section's lab test; null without one
};

// Parses the scene at `path` (or the given text, with `path` only used in messages and to resolve
// relative file names) and builds it into `sim` (materials, law, particles, walls, settings).
// The simulation is not initialised; the caller calls sim.initialize().
Scene load_scene(const std::string& path, Simulation& sim);
Scene load_scene_text(const std::string& text, const std::string& path, Simulation& sim);

// A scene key set to a TOML value (porelab::override_toml_key, common/porelab/toml_reader.h).
std::string override_scene_text(const std::string& text, const std::string& dotted_key, const std::string& value);

// SHA-256 of what a scene is, for restarts: its parsed content with the run length and the
// outputs left out ([run] steps, duration, threads and the [output] section), so that a run
// continued for longer or with other outputs still matches its checkpoint.
std::string scene_identity(const std::string& text, const std::string& path);

// Initialises `sim` (time step, neighbour list, initial forces; Simulation::initialize) for a
// scene loaded with load_scene.  Its errors are rethrown naming the scene file, and the key for a
// `dt` above the automatic step; an InstabilityError (spheres overlapping beyond max_overlap at
// the start) passes unchanged.
void initialize_scene(const Scene& scene, Simulation& sim);

// Settles the run length once the time step is known (duration -> steps; default intervals).
// `expected_steps` (a lab test's estimate, 0 without a test) sets the default intervals when the
// scene gives no length; the cap is then unlimited.
void finalize_run_control(RunControl& run, const Simulation& sim, long expected_steps = 0);

}  // namespace porescale

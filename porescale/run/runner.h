// Running a scene: the step loop with its outputs (docs/outputs.md).  Writes DIR/run.h5,
// DIR/series.csv, DIR/run.xdmf and DIR/summary.json; prints a progress line to stderr for runs
// longer than a few seconds; ends cleanly on Ctrl-C (SIGINT/SIGTERM) with the last frame and a
// checkpoint written (a second signal ends the process at once); on an instability writes the last
// good state as the final frame and a summary with status "unstable" and the error, then rethrows.
// With continue_in_place, an unfinished run in DIR (summary "running" after kill -9, or
// "interrupted"; its checkpoint of this scene) goes on from its last checkpoint: the series rows
// up to the checkpoint's step are read back (porelab/series.h) and written again before the new
// ones, so series.csv and run.h5's series equal an uninterrupted run's, bit for bit; run.h5 holds
// the frames from the checkpoint on; the summary adds continued_from_step.  An unfinished run
// without a usable checkpoint is run again from the start.  checkpoint_interval_s adds a
// checkpoint whenever that much wall time has passed since the last (checked every 64 steps; a
// checkpoint does not change the trajectory).  Checkpoints carry the run's wall time so far
// (over every attempt), which the summary gives as wall_total_s.
// A scene that is unstable before its first step (InstabilityError from initialize, e.g. spheres
// overlapping beyond max_overlap) still gets its outputs: the initial state as the only frame and
// an "unstable" summary.
// A scene with [[group]]s adds per group the series columns group_<name>_force_{x,y,z}_N (sum of
// the contact, bond and wall forces on its particles) and group_<name>_displacement_{x,y,z}_m
// (mean displacement of its particles since the start), and summary.json "groups": {name:
// {particles, force_N, displacement_m}} (core/groups.h).
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "engine/simulation.h"
#include "scene/scene.h"

namespace porescale {

struct RunOptions {
  std::filesystem::path out = "out";
  std::filesystem::path restart;  // an earlier run of the same scene (its directory, checkpoint.h5 or run.h5): continue from its checkpoint
  bool allow_scene_change = false;  // with restart: continue although the scene differs (scene_identity)
  bool overwrite = false;           // replace the outputs of an earlier run in `out` (else refused)
  long extra_steps = -1;          // with restart: steps to run (default: to the scene's end)
  bool continue_in_place = false; // an unfinished run of this scene in `out` goes on from its checkpoint (above)
  double checkpoint_interval_s = 0;  // > 0: also a checkpoint each time this much wall time has passed
  bool progress = true;           // progress line on stderr (runs longer than ~3 s)
  bool install_signal_handlers = true;
};

struct RunResult {
  std::string status;  // "completed", "interrupted", "unstable", "failed" (a lab test could not go on)
  long steps = 0;      // steps taken in this invocation
  double wall_s = 0.0;
  double wall_total_s = 0.0;  // with the earlier attempts of a continued run (up to their last checkpoint)
  long continued_from_step = -1;  // continue_in_place: the checkpoint's step, else -1
  std::filesystem::path summary;
};

// Initialises (or restores) `sim`, runs it and writes the outputs.  The scene must have been
// loaded into `sim` with load_scene.
RunResult run_scene(Scene& scene, Simulation& sim, const RunOptions& options);

}  // namespace porescale

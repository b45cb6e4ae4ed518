// One lab run of a scene text, in-process, as every sweep point and every calibration run is
// made: porescale's scene loader and step loop (run/runner.h) writing DIR/summary.json, run.h5,
// series.csv, ... (DIR overwritten), with `share` OpenMP threads for the packing the scene builds
// and for the engine unless `threads` (> 0) or the scene's [run] threads says otherwise.  Nothing
// is thrown: an unstable run, a lab test that cannot go on or a scene refused at load is
// "failed" with its message; `stop` (set while the scene loads) gives "interrupted".
// A run left unfinished in DIR by kill -9 or Ctrl-C goes on from its last checkpoint, written every
// `checkpoint_interval_s` of wall time (run/runner.h, continue_in_place: the outputs equal an
// uninterrupted run's, but for run.h5's frames before the checkpoint).
// completed_run: DIR holds a completed run of exactly this scene (summary.json says completed,
// and the scene text run.h5 keeps hashes to `scene_sha256`), so it need not run again.
#pragma once
#include <atomic>
#include <filesystem>
#include <string>

namespace upscale::sweep {

inline constexpr double kCheckpointInterval_s = 300.0;

struct SceneRunResult {
  std::string status = "pending", message;  // completed | failed | interrupted
  double wall_s = 0.0;
};

SceneRunResult run_scene_text(const std::string& scene_text, const std::filesystem::path& scene_path, const std::filesystem::path& dir,
                              int threads, int share, const std::atomic<bool>& stop, double checkpoint_interval_s = kCheckpointInterval_s);

bool completed_run(const std::filesystem::path& dir, const std::string& scene_sha256);

}  // namespace upscale::sweep

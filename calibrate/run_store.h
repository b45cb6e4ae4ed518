// The lab runs of a calibration, cached by the SHA-256 of their scene text: DIR/<first 16 hex of
// the hash>/ holds the porescale run (summary.json, run.h5, series.csv) of that exact scene, made
// by upscale's scene runner (sweep/scene_run.h).  A scene already completed there is not run again
// (a restart, a second objective or another calibration sharing the store reuses it); a run
// left half-written by Ctrl-C or kill -9 is run again.  `jobs` runs at once, one std::thread each,
// the longest expected first (so that with fewer jobs than runs the last to finish is a short
// one: longest-processing-time-first scheduling); the results do not depend on the order.
#pragma once
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

namespace calibrate {

struct SceneRequest {
  std::string text;
  std::filesystem::path scene_path;  // relative file names in the scene resolve from here
  double expected_s = 0;             // an estimate of its run time (0: unknown, run in request order)
};

// The order in which to start runs of these expected times: longest first, ties (and unknowns) in
// the given order.
std::vector<size_t> longest_first(const std::vector<double>& expected_s);

struct StoredRun {
  std::filesystem::path dir;
  std::string sha256, status, message;  // status: completed | failed | interrupted
  double wall_s = 0.0;
  bool cached = false;  // completed before this request
};

class RunStore {
 public:
  // checkpoint_interval_s: wall time between a run's checkpoints (a run cut short by a kill goes on
  // from its last one: upscale/sweep/scene_run.h)
  RunStore(std::filesystem::path dir, int jobs, int threads, double checkpoint_interval_s);
  // Every request's run (in order), running the ones not in the store.
  std::vector<StoredRun> run(const std::vector<SceneRequest>& requests, const std::atomic<bool>& stop);
  const std::filesystem::path& dir() const { return dir_; }
  long runs_made() const { return made_; }

 private:
  std::filesystem::path dir_;
  int jobs_, threads_;
  double checkpoint_interval_s_;
  long made_ = 0;
};

}  // namespace calibrate

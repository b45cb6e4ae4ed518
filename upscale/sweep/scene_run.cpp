#include "sweep/scene_run.h"

#include <omp.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "porelab/h5.h"
#include "porelab/sha256.h"
#include "run/runner.h"
#include "scene/scene.h"

namespace upscale::sweep {

SceneRunResult run_scene_text(const std::string& scene_text, const std::filesystem::path& scene_path, const std::filesystem::path& dir,
                              int threads, int share, const std::atomic<bool>& stop, double checkpoint_interval_s) {
  SceneRunResult result;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  try {
    // The packing a scene builds while loading runs on this thread's OpenMP default, so that
    // default is the run's share too (several runs at once must not oversubscribe).
    omp_set_num_threads(share);
    porescale::Simulation sim;
    porescale::Scene scene = porescale::load_scene_text(scene_text, scene_path.string(), sim);
    if (threads > 0) sim.settings().threads = threads;
    else if (sim.settings().threads <= 0) sim.settings().threads = share;
    if (stop) {  // Ctrl-C while the packing was built
      result.status = "interrupted";
      result.message = "interrupted before the run started";
      result.wall_s = elapsed();
      return result;
    }
    porescale::RunOptions o;
    o.out = dir;
    o.overwrite = true;  // the caller's own directory: a half-written earlier attempt is replaced,
    o.continue_in_place = true;  // or continued from its last checkpoint
    o.checkpoint_interval_s = checkpoint_interval_s;
    o.progress = false;
    o.install_signal_handlers = false;
    const porescale::RunResult r = porescale::run_scene(scene, sim, o);
    result.status = r.status == "completed" ? "completed" : r.status == "interrupted" ? "interrupted" : "failed";
    result.message = r.status == "completed" ? "" : "run ended with status " + r.status;
  } catch (const porescale::InstabilityError& e) {
    result.status = "failed";
    result.message = std::string("unstable: ") + e.what();
  } catch (const std::exception& e) {
    result.status = "failed";
    result.message = e.what();
  }
  result.wall_s = elapsed();
  return result;
}

bool completed_run(const std::filesystem::path& dir, const std::string& scene_sha256) {
  try {
    std::ifstream in(dir / "summary.json");
    if (!in) return false;
    const nlohmann::json summary = nlohmann::json::parse(in);
    if (summary.value("status", "") != "completed") return false;
    const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
    return porelab::sha256_hex(f.string_attribute("scene")) == scene_sha256;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace upscale::sweep

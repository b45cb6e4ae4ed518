#include "run_store.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <thread>

#include "porelab/sha256.h"
#include "sweep/scene_run.h"

namespace calibrate {

namespace fs = std::filesystem;

std::vector<size_t> longest_first(const std::vector<double>& expected_s) {
  std::vector<size_t> order(expected_s.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return expected_s[a] > expected_s[b]; });
  return order;
}

RunStore::RunStore(fs::path dir, int jobs, int threads, double checkpoint_interval_s)
    : dir_(std::move(dir)), jobs_(std::max(1, jobs)), threads_(threads), checkpoint_interval_s_(checkpoint_interval_s) {
  fs::create_directories(dir_);
}

std::vector<StoredRun> RunStore::run(const std::vector<SceneRequest>& requests, const std::atomic<bool>& stop) {
  std::vector<StoredRun> out(requests.size());
  std::vector<size_t> todo;  // first request of each scene not in the store
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < requests.size(); ++i) {
    StoredRun& r = out[i];
    r.sha256 = porelab::sha256_hex(requests[i].text);
    r.dir = dir_ / r.sha256.substr(0, 16);
    if (upscale::sweep::completed_run(r.dir, r.sha256)) {
      r.status = "completed";
      r.cached = true;
    } else if (first.emplace(r.sha256, i).second) {
      todo.push_back(i);
    }
  }
  {
    std::vector<double> expected;
    for (size_t i : todo) expected.push_back(requests[i].expected_s);
    std::vector<size_t> sorted;
    for (size_t at : longest_first(expected)) sorted.push_back(todo[at]);
    todo = std::move(sorted);
  }
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int at_once = std::min<int>(jobs_, static_cast<int>(std::max<size_t>(1, todo.size())));
  const int share = threads_ > 0 ? threads_ : std::max(1, hardware / at_once);
  std::mutex mutex;
  size_t next = 0;
  auto worker = [&] {
    for (;;) {
      size_t i;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        if (next == todo.size()) return;
        i = todo[next++];
      }
      StoredRun& r = out[i];
      if (stop) {
        r.status = "interrupted";
        r.message = "interrupted before the run started";
        continue;
      }
      const upscale::sweep::SceneRunResult res = upscale::sweep::run_scene_text(requests[i].text, requests[i].scene_path, r.dir, threads_, share, stop,
                                                                                   checkpoint_interval_s_);
      r.status = res.status;
      r.message = res.message;
      r.wall_s = res.wall_s;
    }
  };
  std::vector<std::thread> workers;
  for (int k = 0; k < at_once; ++k) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  made_ += static_cast<long>(todo.size());
  // repeated scenes of one request share the run
  for (size_t i = 0; i < requests.size(); ++i) {
    const auto it = first.find(out[i].sha256);
    if (it != first.end() && it->second != i && !out[i].cached) {
      const StoredRun& f = out[it->second];
      out[i].status = f.status;
      out[i].message = f.message;
      out[i].cached = true;
    }
  }
  return out;
}

}  // namespace calibrate

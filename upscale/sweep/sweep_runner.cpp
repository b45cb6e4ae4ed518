#include "sweep/sweep_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <fstream>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "porelab/interrupt.h"
#include "porelab/output_dir.h"
#include "porelab/types.h"
#include "sweep/scene_run.h"
#include "sweep/sweep_tables.h"
#include "table_io.h"
#include "porelab_commit.h"  // PORELAB_COMMIT, written by every build (cmake/write_commit.cmake)


namespace upscale::sweep {

namespace fs = std::filesystem;
using nlohmann::json;
using porelab::Error;

namespace {

constexpr const char* kManifest = "manifest.json";
constexpr const char* kTablesFile = "tables.h5";

std::string point_dir(size_t index) { return fmt::format("points/{:04d}", index); }

struct PointState {
  std::string status = "pending", message;
  double wall_s = 0.0;
  int rank = 0;  // the MPI rank that ran it
};

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw Error(fmt::format("cannot open '{}'", p.string()));
  return json::parse(in);
}

// A point finished by an earlier invocation: its manifest status says so, and its directory
// holds a completed run of the point's scene.
bool finished_earlier(const fs::path& dir, const Point& p, const json& old_point) {
  return old_point.value("status", "") == "completed" && completed_run(dir / point_dir(p.index), p.scene_sha256);
}

std::string format_seconds(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}


// Runs one point into DIR/points/NNNN with `share` engine threads (the scene's [run] threads
// unless options.threads is given); its outcome in `result`.
void run_point(const Sweep& sweep, const RunnerOptions& options, const fs::path& dir, int share, const std::atomic<bool>& stop,
               const Point& p, PointState& result) {
  const SceneRunResult r =
      run_scene_text(p.scene_text, sweep.scene_path, dir / point_dir(p.index), options.threads, share, stop, options.checkpoint_interval_s);
  result.status = r.status;
  result.message = r.message;
  result.wall_s = r.wall_s;
}

// Engine threads per point: --threads, else the cores of this node shared by the points that
// run on it at once (jobs per rank x ranks on the node).
int thread_share(const RunnerOptions& options) {
  if (options.threads > 0) return options.threads;
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int ranks = options.mpi ? options.mpi->local_size() : 1;
  return std::max(1, hardware / (options.jobs * ranks));
}

// Messages between the ranks of `mpirun -n R upscale run`: rank 0 owns DIR, the manifest and the
// tables and hands out points; every other rank runs `jobs` points at once and reports each.
enum Tag : int { kAssign = 1, kResult = 2, kStop = 3 };

}  // namespace

SweepRunner::SweepRunner(Sweep sweep, RunnerOptions options) : sweep_(std::move(sweep)), options_(std::move(options)) {
  options_.jobs = std::max(1, options_.jobs);
}

SweepOutcome SweepRunner::run_rank() {
  const porelab::InterruptGuard guard(true);
  const MpiRanks& mpi = *options_.mpi;
  const fs::path dir = options_.out;
  const int share = thread_share(options_);
  struct Slot {
    size_t index = 0;
    PointState result;
    std::atomic<bool> done{false};
    std::thread thread;
  };
  std::list<Slot> slots;
  std::atomic<bool> stop{false};
  bool stopping = false;
  while (!stopping || !slots.empty()) {
    if (porelab::interrupt_signal()) stop = true;
    while (const auto m = mpi.poll()) {
      if (m->tag == kStop) stopping = true;
      if (m->tag != kAssign) continue;
      const json j = json::parse(m->text);
      Slot& slot = slots.emplace_back();
      slot.index = j.at("index").get<size_t>();
      if (slot.index >= sweep_.points.size() || sweep_.points[slot.index].scene_sha256 != j.at("scene_sha256").get<std::string>()) {
        slot.result.status = "failed";
        slot.result.message = fmt::format("rank {} has another scene for this point (the sweep file or its scene differ between the ranks)", mpi.rank());
        slot.done = true;
        continue;
      }
      slot.thread = std::thread([&, s = &slot] {
        run_point(sweep_, options_, dir, share, stop, sweep_.points[s->index], s->result);
        s->done = true;
      });
    }
    for (auto it = slots.begin(); it != slots.end();) {
      if (!it->done) {
        ++it;
        continue;
      }
      if (it->thread.joinable()) it->thread.join();
      mpi.send(0, kResult, json{{"index", it->index}, {"status", it->result.status}, {"message", it->result.message}, {"wall_s", it->result.wall_s}}.dump());
      it = slots.erase(it);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {};
}

SweepOutcome SweepRunner::run() {
  if (options_.mpi && options_.mpi->size() > 1 && options_.mpi->rank() > 0) return run_rank();
  const porelab::InterruptGuard guard(true);
  const fs::path dir = options_.out;
  const porelab::OutputDir claim(dir, {}, false);  // the lock; what is there is judged below
  const size_t n = sweep_.points.size();

  // An earlier manifest: the same sweep is resumed, another one is refused unless overwrite.
  json old;
  bool have_old = false, same = false;
  if (fs::exists(dir / kManifest)) {
    have_old = true;
    try {
      old = read_json(dir / kManifest);
      same = old.is_object() && old.contains("points") && old["points"].is_array() && old["points"].size() == n;
      for (size_t i = 0; same && i < n; ++i) same = old["points"][i].value("scene_sha256", "") == sweep_.points[i].scene_sha256;
    } catch (const std::exception&) {
      old = json();
    }
  }
  // An edited sweep (an axis value or a replicate added, points reordered) whose points include
  // every completed point of the earlier manifest (the same scene hash) extends it: those points
  // are kept, moved to their new index, and only the others run.  The moves go through
  // points/.moving/<hash>, which a later invocation also looks in, so a kill between them loses no
  // finished point.
  const fs::path staging = dir / "points" / ".moving";
  std::vector<fs::path> carried(n);  // per point of this sweep: where its earlier completed run is
  std::vector<double> carried_wall(n, 0.0);
  size_t kept_old = 0, lost_old = 0;
  if (have_old && !same && old.is_object() && old.contains("points") && old["points"].is_array()) {
    std::map<std::string, size_t> by_hash;
    for (size_t i = 0; i < n; ++i) by_hash.emplace(sweep_.points[i].scene_sha256, i);
    for (const auto& op : old["points"]) {
      if (!op.is_object() || op.value("status", "") != "completed" || !op.contains("index") || !op["index"].is_number_unsigned()) continue;
      const std::string hash = op.value("scene_sha256", "");
      const auto at = by_hash.find(hash);
      const fs::path was = dir / point_dir(op["index"].get<size_t>());
      const fs::path src = completed_run(was, hash) ? was : completed_run(staging / hash, hash) ? staging / hash : fs::path();
      if (src.empty()) continue;  // no longer on disk: nothing to keep
      if (at == by_hash.end()) {
        ++lost_old;
        continue;
      }
      carried[at->second] = src;
      carried_wall[at->second] = op.value("wall_s", 0.0);
      ++kept_old;
    }
  }
  const bool extend = have_old && !same && !options_.overwrite && kept_old > 0 && lost_old == 0;
  if (have_old && !same && !extend && !options_.overwrite)
    throw Error(fmt::format("output directory '{}' holds the manifest of another sweep ({}{}); give --overwrite to replace it, or choose "
                            "another --out",
                            dir.string(), old.is_object() ? fmt::format("'{}' from {}", old.value("name", "?"), old.value("sweep_path", "?")) : "unreadable",
                            lost_old ? fmt::format(": {} of its completed points are not points of this sweep", lost_old) : ""));
  if (!have_old && fs::exists(dir / "points") && !options_.overwrite)
    throw Error(fmt::format("output directory '{}' holds points/ but no {}; give --overwrite to replace it, or choose another --out",
                            dir.string(), kManifest));
  // Tables are written again at the end; an overwrite also removes the earlier points.
  if (old.is_object() && old.contains("table_files") && old["table_files"].is_array())
    for (const auto& f : old["table_files"])
      if (f.is_string() && fs::path(f.get<std::string>()).filename() == f.get<std::string>()) fs::remove(dir / f.get<std::string>());
  fs::remove(dir / kTablesFile);
  const bool resume = same && !options_.overwrite;
  if (extend) {
    fs::create_directories(staging);
    for (size_t i = 0; i < n; ++i)
      if (!carried[i].empty() && carried[i].parent_path() != staging) {
        const fs::path to = staging / sweep_.points[i].scene_sha256;
        fs::remove_all(to);
        fs::rename(carried[i], to);
        carried[i] = to;
      }
    for (const auto& entry : fs::directory_iterator(dir / "points"))
      if (entry.path() != staging) fs::remove_all(entry.path());
    for (size_t i = 0; i < n; ++i)
      if (!carried[i].empty()) fs::rename(carried[i], dir / point_dir(i));
    fs::remove_all(staging);
  } else if (!resume) {
    fs::remove_all(dir / "points");
    fs::remove(dir / kManifest);
  }
  fs::create_directories(dir / "points");

  std::vector<PointState> state(n);
  SweepOutcome outcome;
  outcome.points = n;
  for (size_t i = 0; resume && i < n; ++i)
    if (finished_earlier(dir, sweep_.points[i], old["points"][i])) {
      state[i].status = "completed";
      state[i].wall_s = old["points"][i].value("wall_s", 0.0);
      ++outcome.kept;
    }
  for (size_t i = 0; extend && i < n; ++i)
    if (!carried[i].empty()) {
      state[i].status = "completed";
      state[i].wall_s = carried_wall[i];
      ++outcome.kept;
    }

  json manifest;
  manifest["format"] = "porelab upscale sweep manifest 1";
  manifest["name"] = sweep_.name;
  manifest["sweep_path"] = sweep_.path.string();
  manifest["sweep_text"] = sweep_.text;
  manifest["scene_path"] = sweep_.scene_path.string();
  manifest["test_kind"] = sweep_.test_kind;
  manifest["porelab_version"] = PORELAB_VERSION;
  manifest["commit"] = PORELAB_COMMIT;
  manifest["started"] = resume || extend ? old.value("started", porelab::utc_now()) : porelab::utc_now();
  manifest["resumed"] = (resume || extend) && old.contains("resumed") ? old["resumed"] : json::array();
  if (resume) manifest["resumed"].push_back(porelab::utc_now());
  manifest["extended"] = (resume || extend) && old.contains("extended") ? old["extended"] : json::array();
  if (extend) manifest["extended"].push_back({{"date", porelab::utc_now()}, {"kept", kept_old}, {"earlier_sweep_text", old.value("sweep_text", "")}});
  manifest["replicates"] = sweep_.replicates;
  manifest["tables"] = sweep_.tables;
  manifest["axes"] = json::array();
  for (const auto& a : sweep_.axes) {
    json values = json::array();
    for (const auto& v : a.values) values.push_back(v.written);
    manifest["axes"].push_back({{"key", a.key}, {"values", values}});
  }
  std::mutex mutex;
  // Writes the manifest with the points' states (the caller holds `mutex`).
  auto write_manifest = [&] {
    json points = json::array();
    for (size_t i = 0; i < n; ++i) {
      const Point& p = sweep_.points[i];
      json values = json::object();
      for (size_t a = 0; a < sweep_.axes.size(); ++a) values[sweep_.axes[a].key] = sweep_.axes[a].values[p.value[a]].written;
      points.push_back({{"index", p.index},
                        {"dir", point_dir(p.index)},
                        {"values", values},
                        {"replicate", p.replicate},
                        {"seed", p.seed},
                        {"scene_text", p.scene_text},
                        {"scene_sha256", p.scene_sha256},
                        {"status", state[i].status},
                        {"message", state[i].message},
                        {"wall_s", state[i].wall_s},
                        {"rank", state[i].rank}});
    }
    manifest["points"] = std::move(points);
    porelab::write_file_atomic(dir / kManifest, manifest.dump(1) + "\n");
  };
  {
    const std::lock_guard<std::mutex> lock(mutex);
    write_manifest();
  }

  const int share = thread_share(options_);
  std::atomic<bool> stop{false};
  std::deque<size_t> queue;
  for (size_t i = 0; i < n; ++i)
    if (state[i].status != "completed") queue.push_back(i);
  std::condition_variable changed;
  std::set<size_t> running;
  int alive = options_.jobs;
  std::string manifest_error;
  double wall_done = 0.0;
  size_t done_here = 0;
  // Both with `mutex` held, for the local workers and for the other ranks' slots alike: the next
  // point, marked running (none when stopping or done), and a point's result.
  auto note_manifest = [&] {
    try {
      write_manifest();
    } catch (const std::exception& e) {
      if (manifest_error.empty()) manifest_error = e.what();
      stop = true;
    }
  };
  auto take_next = [&]() -> std::optional<size_t> {
    if (stop || porelab::interrupt_requested() || queue.empty()) return std::nullopt;
    const size_t i = queue.front();
    queue.pop_front();
    state[i].status = "running";
    state[i].message.clear();
    running.insert(i);
    note_manifest();
    return i;
  };
  auto record = [&](size_t i, const PointState& result) {
    state[i] = result;
    running.erase(i);
    if (result.status != "interrupted") {
      wall_done += result.wall_s;
      ++done_here;
    }
    note_manifest();
  };
  auto worker = [&] {
    for (;;) {
      std::optional<size_t> i;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        i = take_next();
        if (!i) {
          --alive;
          changed.notify_all();
          return;
        }
      }
      PointState result;
      run_point(sweep_, options_, dir, share, stop, sweep_.points[*i], result);
      const std::lock_guard<std::mutex> lock(mutex);
      record(*i, result);
      changed.notify_all();
    }
  };

  // The other ranks' slots (rank, point or -1), served from this thread: MPI is called only here.
  const MpiRanks* mpi = options_.mpi && options_.mpi->size() > 1 ? options_.mpi : nullptr;
  std::vector<std::pair<int, long>> remote;
  for (int r = 1; mpi && r < mpi->size(); ++r)
    for (int k = 0; k < options_.jobs; ++k) remote.emplace_back(r, -1);
  const int slots = options_.jobs * (mpi ? mpi->size() : 1);
  auto serve_ranks = [&] {  // the caller holds `mutex`
    while (const auto m = mpi->poll()) {
      if (m->tag != kResult) continue;
      const json j = json::parse(m->text);
      const size_t i = j.at("index").get<size_t>();
      for (auto& slot : remote)
        if (slot.first == m->source && slot.second == static_cast<long>(i)) {
          slot.second = -1;
          break;
        }
      PointState result;
      result.status = j.at("status").get<std::string>();
      result.message = j.at("message").get<std::string>();
      result.wall_s = j.at("wall_s").get<double>();
      result.rank = m->source;
      record(i, result);
    }
    for (auto& slot : remote) {
      if (slot.second >= 0) continue;
      const std::optional<size_t> i = take_next();
      if (!i) break;
      slot.second = static_cast<long>(*i);
      mpi->send(slot.first, kAssign, json{{"index", *i}, {"scene_sha256", sweep_.points[*i].scene_sha256}}.dump());
    }
  };
  auto remote_busy = [&] {
    return std::any_of(remote.begin(), remote.end(), [](const auto& slot) { return slot.second >= 0; });
  };

  std::vector<std::thread> workers;
  for (int k = 0; k < options_.jobs; ++k) workers.emplace_back(worker);
  auto last_print = std::chrono::steady_clock::now();
  bool printed = false;
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait_for(lock, std::chrono::milliseconds(20));
    if (porelab::interrupt_signal()) stop = true;
    if (mpi) {
      try {
        serve_ranks();
      } catch (const std::exception& e) {
        if (manifest_error.empty()) manifest_error = e.what();
        stop = true;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    const bool finished = alive == 0 && !remote_busy();
    if (options_.progress && (finished || now - last_print > std::chrono::seconds(1))) {
      size_t completed = 0, failed = 0;
      for (const auto& s : state) {
        completed += s.status == "completed";
        failed += s.status == "failed";
      }
      const size_t left = queue.size() + running.size();
      const double eta = done_here ? wall_done / static_cast<double>(done_here) * static_cast<double>(left) / slots : NAN;
      std::string names;
      for (const size_t i : running) names += fmt::format(" {:04d}", i);
      fmt::print(stderr, "\rupscale: {}/{} points done{}, ETA {}{}{}   ", completed + failed, n,
                 failed ? fmt::format(" ({} failed)", failed) : "", format_seconds(left ? eta : 0.0), names.empty() ? "" : ", running",
                 names);
      last_print = now;
      printed = true;
    }
    if (finished) break;
  }
  for (auto& w : workers) w.join();
  for (int r = 1; mpi && r < mpi->size(); ++r) mpi->send(r, kStop, "");
  if (printed) fmt::print(stderr, "\n");
  if (!manifest_error.empty()) throw Error(manifest_error);

  for (size_t i = 0; i < n; ++i) {
    if (state[i].status == "completed") ++outcome.completed;
    if (state[i].status == "failed")
      outcome.failed.push_back(fmt::format("point {:04d} ({}): {}", i, sweep_.describe(sweep_.points[i]), state[i].message));
  }
  outcome.interrupted = porelab::interrupt_signal() != 0 || outcome.completed + outcome.failed.size() < n;
  if (outcome.interrupted) return outcome;

  // The tables from the completed points.
  std::vector<PointSummary> finished;
  for (size_t i = 0; i < n; ++i) {
    if (state[i].status != "completed") continue;
    const Point& p = sweep_.points[i];
    const json summary = read_json(dir / point_dir(i) / "summary.json");
    finished.push_back({p.index, p.value, p.replicate, p.scene_sha256, summary.value("test", json::object())});
  }
  SweepInfo info;
  info.name = sweep_.name;
  info.text = sweep_.text;
  info.porelab_version = PORELAB_VERSION;
  info.commit = PORELAB_COMMIT;
  info.created = porelab::utc_now();
  info.replicates = sweep_.replicates;
  for (const auto& a : sweep_.axes) {
    info.axis_keys.push_back(a.key);
    info.axis_values.emplace_back();
    info.axis_si.emplace_back();
    for (const auto& v : a.values) {
      info.axis_values.back().push_back(v.toml);
      info.axis_si.back().push_back(v.si ? *v.si : NAN);
    }
  }
  std::vector<TableData> tables;
  for (const auto& kind : sweep_.tables) {
    try {
      for (auto& t : build_tables(info, kind, finished)) tables.push_back(std::move(t));
    } catch (const TableError& e) {
      outcome.table_errors.push_back(fmt::format("table {}: {}", kind, e.what()));
    }
  }
  json files = json::array();
  if (!tables.empty()) {
    write_tables_h5(tables, dir / kTablesFile);
    files.push_back(kTablesFile);
    for (const auto& t : tables) {
      write_table_csv(t, dir / (t.name + ".csv"));
      files.push_back(t.name + ".csv");
      outcome.tables.push_back(t.name);
    }
  }
  manifest["table_files"] = files;
  manifest["table_errors"] = outcome.table_errors;
  manifest["finished"] = porelab::utc_now();
  {
    const std::lock_guard<std::mutex> lock(mutex);
    write_manifest();
  }
  return outcome;
}

}  // namespace upscale::sweep

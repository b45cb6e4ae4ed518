#include "run/runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <unistd.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "bond/bond_io.h"
#include "io/bond_report.h"
#include "io/checkpoint.h"
#include "io/output.h"
#include "lab/lab_test.h"
#include "porelab/interrupt.h"
#include "porelab/output_dir.h"
#include "porelab/series.h"

namespace porescale {
namespace {

// An output that could not be written (a full disk, a failing file system): ends the step loop.
struct OutputFailure : Error {
  using Error::Error;
};

std::vector<std::string> series_columns(const Simulation& sim, const LabTest* test) {
  std::vector<std::string> c = {"time_s",          "step_1",           "kinetic_energy_J",       "rotational_energy_J",
                                "elastic_energy_J", "contacts_per_particle_1", "max_overlap_1", "neighbour_builds_1"};
  if (sim.settings().gravity_on) c.push_back("gravitational_energy_J");
  for (const auto& w : sim.walls()) {
    const std::string n = "wall_" + w->name + "_";
    for (const char* s : {"force_x_N", "force_y_N", "force_z_N", "stress_Pa", "displacement_m", "contacts_1"}) c.push_back(n + s);
  }
  if (const ParticleGroups* groups = sim.particle_groups())
    for (const auto& name : groups->names()) {
      const std::string g = "group_" + name + "_";
      for (const char* s : {"force_x_N", "force_y_N", "force_z_N", "displacement_x_m", "displacement_y_m", "displacement_z_m"})
        c.push_back(g + s);
    }
  if (sim.bond_model())
    for (auto& b : bond_series_columns()) c.push_back(b);
  if (test)
    for (auto& t : test->series_columns()) c.push_back(t);
  return c;
}

std::vector<double> series_row(const Simulation& sim, const LabTest* test) {
  const double n = std::max<double>(1.0, static_cast<double>(sim.particles().size()));
  std::vector<double> r = {sim.time(),
                           static_cast<double>(sim.steps()),
                           sim.translational_energy(),
                           sim.rotational_energy(),
                           sim.elastic_energy(),
                           2.0 * static_cast<double>(sim.touching_pairs()) / n,
                           sim.max_overlap_fraction(),
                           static_cast<double>(sim.neighbor_builds())};
  if (sim.settings().gravity_on) r.push_back(sim.gravitational_energy());
  for (const auto& w : sim.walls()) {
    r.insert(r.end(), {w->force.x(), w->force.y(), w->force.z(), w->stress, w->displacement, static_cast<double>(w->contacts)});
  }
  if (const ParticleGroups* groups = sim.particle_groups())
    for (const GroupState& g : groups->measure(sim.particles()))
      r.insert(r.end(), {g.force.x(), g.force.y(), g.force.z(), g.displacement.x(), g.displacement.y(), g.displacement.z()});
  if (sim.bond_model())
    for (double b : bond_series_row(sim)) r.push_back(b);
  if (test)
    for (double t : test->series_row(sim)) r.push_back(t);
  return r;
}

// The lab test's state rides in the checkpoint group as JSON text (exact: doubles are written
// with 17 significant digits); the scene's identity hash beside it.
const char* kLabState = "lab_test_state";
const char* kSceneHash = "scene_sha256";
const char* kRunWall = "run_wall_s";  // the run's wall time up to the checkpoint, over every attempt
const char* kSeriesRows = "series_rows";  // the series rows written up to the checkpoint

// The outputs of a run directory (OutputDir refuses to replace them without --overwrite).
// series.continuing.csv: the rows of a run being continued in place, kept until they are written
// again (run_scene).
const std::vector<std::string> kOutputs = {"run.h5", "series.csv", "run.xdmf", "summary.json", "checkpoint.h5", "series.continuing.csv"};

// The checkpoint a --restart names: DIR, DIR/checkpoint.h5, or DIR/run.h5 (its checkpoint.h5
// beside it).
std::filesystem::path checkpoint_of(const std::filesystem::path& p) {
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return p / "checkpoint.h5";
  if (p.filename() == "run.h5") {
    const auto beside = p.parent_path() / "checkpoint.h5";
    if (!std::filesystem::exists(beside, ec))
      throw Error(fmt::format("--restart '{}': no checkpoint.h5 beside it (a run writes its checkpoints there)", p.string()));
    return beside;
  }
  return p;
}

void restore(Scene& scene, Simulation& sim, const RunOptions& options) {
  const std::filesystem::path path = checkpoint_of(options.restart);
  try {
    const porelab::h5::File f = porelab::h5::File::open(path, porelab::h5::File::Mode::read);
    if (!f.exists("checkpoint")) throw Error("it holds no checkpoint");
    const porelab::h5::Group c = f.group("checkpoint");
    c.verify_seal("checkpoint");
    if (!options.allow_scene_change) {
      const std::string here = scene_identity(scene.text, scene.path);
      if (!c.has_attribute(kSceneHash) || c.string_attribute(kSceneHash) != here)
        throw Error(fmt::format("the checkpoint is of another scene (scene SHA-256 {}, this scene {}; the run length, threads and [output] "
                                "may differ, nothing else); give --allow-scene-change to continue it with this scene anyway",
                                c.has_attribute(kSceneHash) ? c.string_attribute(kSceneHash).substr(0, 16) : "none", here.substr(0, 16)));
    }
    read_checkpoint(f, sim);
    if (scene.test) {
      if (!c.has_attribute(kLabState)) throw Error("the checkpoint has no lab test state; it is not of a [test] scene");
      scene.test->restore(nlohmann::json::parse(c.string_attribute(kLabState)), sim);
    }
  } catch (const Error& e) {
    throw Error(fmt::format("--restart '{}': {}", path.string(), e.what()));
  }
}

// The status in DIR/summary.json ("" when there is none or it does not read).
std::string summary_status(const std::filesystem::path& dir) {
  try {
    std::ifstream in(dir / "summary.json");
    return in ? nlohmann::json::parse(in).value("status", "") : "";
  } catch (const std::exception&) {
    return "";
  }
}

// "running" (killed), "interrupted", or no summary although the directory holds a checkpoint (killed
// while a continuation replaced the earlier outputs).
bool unfinished(const std::filesystem::path& dir) {
  const std::string status = summary_status(dir);
  std::error_code ec;
  return status == "running" || status == "interrupted" || (status.empty() && std::filesystem::exists(dir / "checkpoint.h5", ec));
}

// An unfinished run in `dir` that continue_in_place takes up: its checkpoint (sealed, of this
// scene), the checkpoint's step and wall time, and the series rows up to that step, all of them (as
// many as the checkpoint counted), from series.continuing.csv when an earlier continuation left it
// (killed before it had written them again), else from series.csv.
struct Continuation {
  std::filesystem::path checkpoint, series_file;
  long step = 0, last_row_step = -1;  // the checkpoint's step, the last kept row's
  double wall_s = 0.0;
  porelab::SeriesRows series;
};

std::optional<Continuation> continuation(const Scene& scene, const std::filesystem::path& dir) {
  if (!unfinished(dir)) return std::nullopt;
  try {
    Continuation c;
    int64_t rows_then = -1;
    c.checkpoint = dir / "checkpoint.h5";
    {
      const porelab::h5::File f = porelab::h5::File::open(c.checkpoint, porelab::h5::File::Mode::read);
      const porelab::h5::Group g = f.group("checkpoint");
      g.verify_seal("checkpoint");
      if (!g.has_attribute(kSceneHash) || g.string_attribute(kSceneHash) != scene_identity(scene.text, scene.path)) return std::nullopt;
      c.step = static_cast<long>(g.int_attribute("steps"));
      if (g.has_attribute(kRunWall)) c.wall_s = g.double_attribute(kRunWall);
      if (g.has_attribute(kSeriesRows)) rows_then = g.int_attribute(kSeriesRows);
    }
    std::error_code ec;
    c.series_file = dir / "series.continuing.csv";
    if (!std::filesystem::exists(c.series_file, ec)) c.series_file = dir / "series.csv";
    c.series = porelab::read_series_csv(c.series_file);
    const auto col = std::find(c.series.columns.begin(), c.series.columns.end(), "step_1");
    if (col == c.series.columns.end()) return std::nullopt;
    const size_t k = static_cast<size_t>(col - c.series.columns.begin());
    auto& rows = c.series.rows;
    rows.erase(std::find_if(rows.begin(), rows.end(), [&](const std::vector<double>& r) { return r[k] > static_cast<double>(c.step); }),
               rows.end());
    // a checkpoint without the count (an earlier porelab's) is taken up only after a clean
    // interruption, which flushed every row
    if (rows_then < 0 ? summary_status(dir) != "interrupted" : static_cast<int64_t>(rows.size()) != rows_then) return std::nullopt;
    if (!rows.empty()) c.last_row_step = static_cast<long>(rows.back()[k]);
    return c;
  } catch (const std::exception&) {
    return std::nullopt;  // no checkpoint, a damaged one, no series: run again from the start
  }
}

nlohmann::json summary_json(const Scene& scene, const Simulation& sim, const RunResult& res, const std::string& error) {
  nlohmann::json j;
  j["status"] = res.status;
  if (!error.empty()) j["error"] = error;
  j["scene"] = scene.path;
  j["name"] = scene.run.name;
  j["seed"] = scene.run.seed;
  j["porelab_version"] = PORELAB_VERSION;
  j["modules"] = sim.modules();
  j["particles"] = sim.particles().size();
  j["steps"] = sim.steps();
  j["steps_this_run"] = res.steps;
  j["time_s"] = sim.time();
  j["dt_s"] = sim.dt();
  j["dt_automatic_s"] = sim.dt_automatic();
  j["dt_limit"] = sim.time_scale().limit;
  j["contact_time_scale_s"] = sim.time_scale().time;
  j["safety"] = sim.settings().safety;
  j["skin_m"] = sim.skin();
  j["threads"] = sim.threads();
  j["wall_s"] = res.wall_s;
  j["wall_total_s"] = res.wall_total_s;
  if (res.continued_from_step >= 0) j["continued_from_step"] = res.continued_from_step;
  j["steps_per_s"] = res.wall_s > 0 ? static_cast<double>(res.steps) / res.wall_s : 0.0;
  j["particle_steps_per_s"] = res.wall_s > 0 ? static_cast<double>(res.steps) * static_cast<double>(sim.particles().size()) / res.wall_s : 0.0;
  j["neighbour_builds"] = sim.neighbor_builds();
  j["contacts_per_particle"] = sim.particles().size() ? 2.0 * static_cast<double>(sim.touching_pairs()) / static_cast<double>(sim.particles().size()) : 0.0;
  j["max_overlap_fraction"] = sim.max_overlap_fraction();
  j["kinetic_energy_J"] = sim.translational_energy();
  j["rotational_energy_J"] = sim.rotational_energy();
  j["elastic_energy_J"] = sim.elastic_energy();
  if (sim.settings().local_damping > 0) j["local_damping"] = sim.settings().local_damping;
  if (scene.run.density_scale != 1.0) j["density_scale"] = scene.run.density_scale;
  if (sim.settings().gravity_on) j["gravity_m_per_s2"] = {sim.settings().gravity.x(), sim.settings().gravity.y(), sim.settings().gravity.z()};
  for (const auto& w : sim.walls()) {
    nlohmann::json jw;
    jw["kind"] = w->kind();
    jw["force_N"] = {w->force.x(), w->force.y(), w->force.z()};
    jw["stress_Pa"] = w->stress;
    jw["displacement_m"] = w->displacement;
    jw["contacts"] = w->contacts;
    if (w->control == WallControl::servo) {
      if (w->servo.target_force > 0) jw["servo_target_force_N"] = w->servo.target_force;
      else jw["servo_target_stress_Pa"] = w->servo.target_stress;
    }
    j["walls"][w->name] = jw;
  }
  if (const ParticleGroups* groups = sim.particle_groups()) {
    const std::vector<GroupState> measured = groups->measure(sim.particles());
    for (size_t k = 0; k < measured.size(); ++k) {
      const GroupState& g = measured[k];
      nlohmann::json jg;
      jg["particles"] = g.particles;
      jg["force_N"] = {g.force.x(), g.force.y(), g.force.z()};
      jg["displacement_m"] = {g.displacement.x(), g.displacement.y(), g.displacement.z()};
      j["groups"][groups->names()[k]] = jg;
    }
  }
  if (sim.bond_model()) j["bonds"] = bond_summary(sim);
  if (scene.test) j["test"] = scene.test->summary(sim);
  return j;
}

void write_json(const std::filesystem::path& path, const nlohmann::json& j) { porelab::write_file_atomic(path, j.dump(2) + "\n"); }

std::string format_seconds(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

// Restores the checkpoint a restart names, or initializes the scene and starts its lab test.
// Returns the error of a scene already unstable at the start (spheres overlapping beyond
// max_overlap: there is no good state, but the outputs are still written, the initial state as the
// only frame, before the error is rethrown); "" otherwise.
std::string prepare(Scene& scene, Simulation& sim, const RunOptions& options) {
  if (!options.restart.empty()) {
    restore(scene, sim, options);
    return "";
  }
  try {
    initialize_scene(scene, sim);
  } catch (const InstabilityError& e) {
    return e.what();
  }
  if (scene.test) scene.test->start(sim);
  return "";
}

// A run directory's files: claimed (OutputDir) before anything is written, summary.json saying
// "running" until the run ends, run.h5 / series.csv / run.xdmf (RunWriter), checkpoint.h5.
class RunOutputs {
 public:
  // `earlier_series`: a continued run's rows (series.csv or series.continuing.csv), kept through the
  // claim as series.continuing.csv until they are written again (earlier_rows).
  RunOutputs(const Scene& scene, const Simulation& sim, const RunOptions& options, const std::filesystem::path& restart_file,
             const LabTest* test, double prior_wall_s, const std::filesystem::path& earlier_series)
      : claim_(options.out, kOutputs, options.overwrite, {restart_file, earlier_series}),
        dir_(options.out),
        test_(test),
        identity_(scene_identity(scene.text, scene.path)),
        prior_wall_s_(prior_wall_s),
        start_(clock::now()),
        last_checkpoint_(start_) {
    if (!earlier_series.empty() && earlier_series != continuing()) {
      std::filesystem::rename(earlier_series, continuing());
      porelab::sync_path(dir_);
    }
    // until the run ends, the summary says it is running (a killed run leaves it so)
    nlohmann::json j;
    j["status"] = "running";
    j["scene"] = scene.path;
    j["name"] = scene.run.name;
    j["porelab_version"] = PORELAB_VERSION;
    j["pid"] = static_cast<long>(::getpid());
    j["steps"] = sim.steps();
    if (!restart_file.empty()) j["restart"] = restart_file.string();
    write_json(summary(), j);
    writer_ = std::make_unique<RunWriter>(options.out, scene.text);
    writer_->set_series_columns(series_columns(sim, test));
  }
  std::filesystem::path summary() const { return dir_ / "summary.json"; }
  std::filesystem::path continuing() const { return dir_ / "series.continuing.csv"; }
  std::filesystem::path run_file() const { return dir_ / "run.h5"; }

  void row(const Simulation& sim) { writer_->append_series(series_row(sim, test_)); }
  // A continued run's earlier rows, written again, then its series.continuing.csv removed.
  void earlier_rows(const std::vector<std::vector<double>>& rows) {
    for (const auto& r : rows) writer_->append_series(r, false);
    writer_->flush();
    std::filesystem::remove(continuing());
  }
  // a frame, with the intact bonds and the broken ones so far when the scene has bonds (the run's
  // whole break record, bond_breaks, is written once at the end: breaks())
  void frame(const Simulation& sim) { writer_->write_frame(sim); }
  void breaks(const Simulation& sim) {
    if (const BondModel* b = sim.bond_model()) write_bond_breaks(writer_->file(), "bond_breaks", b->breaks());
  }
  void checkpoint(const Simulation& sim) {
    write_checkpoint(dir_ / "checkpoint.h5", sim, [&](porelab::h5::Group& c) {
      c.set_attribute(kSceneHash, identity_);
      c.set_attribute(kRunWall, wall_total_s());
      c.set_attribute(kSeriesRows, static_cast<int64_t>(writer_->series_rows()));
      if (test_) c.set_attribute(kLabState, test_->state().dump());
    });
    last_checkpoint_ = clock::now();
  }
  double seconds_since_checkpoint() const { return std::chrono::duration<double>(clock::now() - last_checkpoint_).count(); }
  double wall_total_s() const { return prior_wall_s_ + std::chrono::duration<double>(clock::now() - start_).count(); }
  void flush() { writer_->flush(); }

 private:
  const porelab::OutputDir claim_;
  std::filesystem::path dir_;
  const LabTest* test_;
  std::string identity_;
  using clock = std::chrono::steady_clock;
  double prior_wall_s_;
  clock::time_point start_, last_checkpoint_;
  std::unique_ptr<RunWriter> writer_;
};

// The progress line on stderr (runs longer than 3 s, at most once a second).
class ProgressLine {
 public:
  explicit ProgressLine(bool on) : on_(on), t0_(clock::now()), last_(t0_) {}
  double elapsed_s() const { return std::chrono::duration<double>(clock::now() - t0_).count(); }
  void update(const Simulation& sim, const LabTest* test, long steps_run, long target) {
    if (!on_ || (sim.steps() & 63) != 0) return;
    const auto now = clock::now();
    const double el = std::chrono::duration<double>(now - t0_).count();
    if (el <= 3.0 || std::chrono::duration<double>(now - last_).count() <= 1.0) return;
    const double rate = static_cast<double>(steps_run) / el;
    const long s = sim.steps();
    if (test)
      fmt::print(stderr, "\r{}  step {}  t = {:.4g} s  {:.0f} steps/s   ", test->progress(), s, sim.time(), rate);
    else
      fmt::print(stderr, "\r{:5.1f}%  t = {:.4g} s  {:.0f} steps/s  ETA {}   ", 100.0 * s / std::max(1L, target), sim.time(), rate,
                 format_seconds(static_cast<double>(target - s) / rate));
    last_ = now;
    printed_ = true;
  }
  ~ProgressLine() {
    if (printed_) fmt::print(stderr, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  bool on_, printed_ = false;
  clock::time_point t0_, last_;
};

}  // namespace

RunResult run_scene(Scene& scene, Simulation& sim, const RunOptions& options) {
  const porelab::InterruptGuard guard(options.install_signal_handlers);
  // An unfinished run of this scene in `out` goes on from its own checkpoint; one that cannot is
  // replaced (it is unfinished: nothing completed is lost).
  RunOptions opt = options;
  std::optional<Continuation> cont;
  if (options.continue_in_place && options.restart.empty()) {
    cont = continuation(scene, options.out);
    if (cont) opt.restart = cont->checkpoint;
    if (cont || unfinished(options.out)) opt.overwrite = true;
  }
  // The checkpoint is read into memory before anything in the output directory is touched (it
  // may be that directory's own checkpoint, which then stays until a new one replaces it).
  const std::filesystem::path restart_file = opt.restart.empty() ? std::filesystem::path() : checkpoint_of(opt.restart);
  const std::string initial_error = prepare(scene, sim, opt);
  LabTest* test = scene.test.get();
  finalize_run_control(scene.run, sim, test ? test->expected_steps(sim) : 0);
  const RunControl& rc = scene.run;
  long target = rc.steps;
  if (!opt.restart.empty() && opt.extra_steps >= 0) target = sim.steps() + opt.extra_steps;

  // an earlier series whose columns are not this run's (it cannot be: same scene) is not kept
  const bool rows_again = cont && !cont->series.rows.empty() && cont->series.columns == series_columns(sim, test);
  RunOutputs out(scene, sim, opt, restart_file, test, cont ? cont->wall_s : 0.0, rows_again ? cont->series_file : std::filesystem::path());
  RunResult res;
  res.summary = out.summary();
  long last_row_step = sim.steps();
  if (rows_again) {
    // the earlier rows again, and not the checkpoint's state as a row of its own: an uninterrupted
    // run has a row there only if the earlier attempt wrote one
    out.earlier_rows(cont->series.rows);
    last_row_step = cont->last_row_step;
  } else {
    out.row(sim);
  }
  if (cont) res.continued_from_step = cont->step;
  if (rc.frame_every > 0 || !initial_error.empty()) out.frame(sim);

  // the last good state, restored when the run goes unstable
  ParticleStore last_good = std::as_const(sim).particles();
  double last_good_time = sim.time();
  long last_good_step = sim.steps();
  const long snapshot_every = 100;

  std::string error = initial_error, output_error;  // output_error: an output that could not be written
  bool test_done = false;
  {
    ProgressLine progress(options.progress);
    try {
      while (initial_error.empty() && sim.steps() < target) {
        if (test && !test->control(sim)) {
          test_done = true;
          break;
        }
        sim.step();  // (this loop reads through const access, so threaded steps stay fused)
        if (test) test->observe(sim);
        ++res.steps;
        const long s = sim.steps();
        try {
          if (s % rc.series_every == 0 || s == target || (test && test->wants_row())) {
            out.row(sim);
            last_row_step = s;
          }
          if (rc.frame_every > 0 && (s % rc.frame_every == 0 || s == target)) out.frame(sim);
          if (rc.checkpoint_every > 0 && s % rc.checkpoint_every == 0 && s != target) out.checkpoint(sim);
          else if (opt.checkpoint_interval_s > 0 && (s & 63) == 0 && s != target && out.seconds_since_checkpoint() >= opt.checkpoint_interval_s)
            out.checkpoint(sim);
        } catch (const Error& e) {
          throw OutputFailure(e.what());
        }
        if (s % snapshot_every == 0) {
          last_good = std::as_const(sim).particles();
          last_good_time = sim.time();
          last_good_step = s;
        }
        if (porelab::interrupt_requested()) break;
        progress.update(sim, test, res.steps, target);
      }
      res.status = !initial_error.empty() ? "unstable" : porelab::interrupt_requested() ? "interrupted" : "completed";
    } catch (const OutputFailure& e) {
      res.status = "failed";
      error = output_error = e.what();
    } catch (const InstabilityError& e) {
      res.status = "unstable";
      error = e.what();
      sim.particles() = last_good;
      if (BondModel* b = sim.bond_model()) b->reindex(sim.particles());  // the snapshot may predate a re-sort
      sim.set_clock(last_good_time, last_good_step);
    } catch (const Error& e) {
      // a lab test that cannot go on (a stage that does not equilibrate): the state is good, the
      // outputs are written with status "failed" and the error, then it is rethrown
      res.status = "failed";
      error = e.what();
    }
    res.wall_s = progress.elapsed_s();
  }
  // The final outputs.  One that cannot be written (a full disk) fails the run: the summary
  // still gets a last try, the checkpoint too (a small file), and the write error is reported.
  auto attempt = [&](const auto& write) {
    try {
      write();
    } catch (const Error& e) {
      if (output_error.empty()) output_error = e.what();
    }
  };
  attempt([&] {
    if (test_done && rc.frame_every > 0 && sim.steps() % rc.frame_every != 0) out.frame(sim);  // the test's final state
    if (test_done && last_row_step != sim.steps()) out.row(sim);
    if (res.status != "completed" && initial_error.empty()) out.frame(sim);  // the last (good) state
    out.breaks(sim);
  });
  if (res.status != "unstable") attempt([&] { out.checkpoint(sim); });  // also "failed": a good state to inspect or continue
  res.wall_total_s = out.wall_total_s();
  attempt([&] { out.flush(); });
  if (!output_error.empty()) {
    res.status = "failed";
    if (error.empty()) error = output_error;
  }
  write_json(res.summary, summary_json(scene, sim, res, error));
  const std::string run_file = out.run_file().string();
  if (!output_error.empty())
    throw Error(output_error + fmt::format(" (the run stopped at t = {:.6g} s; the frames and the checkpoint written before are intact)", sim.time()));
  if (!initial_error.empty())
    throw InstabilityError(error + fmt::format(" (at the start, no step taken; the initial state is written to {})", run_file));
  if (res.status == "failed") throw Error(error + fmt::format(" (state at t = {:.6g} s written to {})", sim.time(), run_file));
  if (res.status == "unstable") throw InstabilityError(error + fmt::format(" (last good state, t = {:.6g} s, written to {})", last_good_time, run_file));
  return res;
}

}  // namespace porescale

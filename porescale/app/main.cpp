// porescale: run, check and benchmark pore-scale DEM scenes.
//   porescale run SCENE.toml --out DIR [--overwrite] [--restart OLD [--allow-scene-change]] [--steps N] [--threads N]
//                 [--continue] [--checkpoint-interval SECONDS]
//   porescale check SCENE.toml
//   porescale bench [--threads 1,2] [--peers] [--bonded]
//   porescale accuracy [--csv FILE]
//   porescale demo [--out DIR]
// Exit status: 0 completed (check: the scene is valid), 2 bad input or another error, 3 the run
// went unstable, 130 interrupted (SIGINT/SIGTERM; outputs and checkpoint written).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <omp.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "porelab/cli.h"
#include "porelab/key_catalogue.h"
#include "porelab/resources.h"
#include "porelab/text_file.h"
#include "app/demo_scene.h"
#include "engine/simulation.h"
#include "lab/lab_test.h"
#include "porelab/toml_reader.h"
#include "run/runner.h"
#include "scene/scene.h"

using namespace porescale;

namespace {

void print_summary(const std::filesystem::path& summary) {
  std::ifstream in(summary);
  const nlohmann::json j = nlohmann::json::parse(in);
  fmt::print("status            {}\n", j["status"].get<std::string>());
  fmt::print("modules           {}\n", j["modules"].dump());
  fmt::print("particles         {}\n", j["particles"].get<long>());
  fmt::print("steps             {} (t = {:.6g} s)\n", j["steps"].get<long>(), j["time_s"].get<double>());
  fmt::print("time step         {:.4g} s = {} x {:.4g} s ({})\n", j["dt_s"].get<double>(), j["safety"].get<double>(),
             j["contact_time_scale_s"].get<double>(), j["dt_limit"].get<std::string>());
  fmt::print("contacts/particle {:.3f}\n", j["contacts_per_particle"].get<double>());
  fmt::print("wall time         {:.2f} s ({:.3g} particle-steps/s, {} threads)\n", j["wall_s"].get<double>(),
             j["particle_steps_per_s"].get<double>(), j["threads"].get<int>());
  if (j.contains("walls"))
    for (const auto& [name, w] : j["walls"].items())
      if (name.rfind("membrane_", 0) != 0)  // a lab membrane's segments are summarised by the test
      fmt::print("wall {:12s} stress {:.4g} Pa, displacement {:.4g} m, {} contacts\n", name, w["stress_Pa"].get<double>(),
                 w["displacement_m"].get<double>(), w["contacts"].get<int>());
  if (j.contains("test")) {
    const auto& t = j["test"];
    for (const char* k : {"youngs_Pa", "poisson", "peak_Pa", "strain_at_peak", "residual_Pa", "BI_p"})
      if (t.contains(k)) fmt::print("test {:22s} {:.4g}\n", k, t[k].get<double>());
    if (t.contains("sigma3_deviation"))
      fmt::print("test sigma3 deviation   mean {:.3g}, p95 {:.3g}, max {:.3g}\n", t["sigma3_deviation"]["mean"].get<double>(),
                 t["sigma3_deviation"]["p95"].get<double>(), t["sigma3_deviation"]["max"].get<double>());
    if (t.contains("end")) fmt::print("test end               {}\n", t["end"].get<std::string>());
  }
  fmt::print("summary           {}\n", summary.string());
  const std::string dir = std::filesystem::absolute(summary.parent_path()).lexically_normal().string();
  fmt::print("plot              ./porelab plot {}\n", dir);
  fmt::print("paraview          pvpython tools/paraview_run.py {}\n", dir);
}

// The scene's text with the --set overrides applied.
std::string scene_text_with(const std::string& path, const std::vector<std::string>& sets) {
  return porelab::apply_toml_sets(porelab::read_text_file(path, "scene file"), sets);
}

int run_command(const std::string& scene_path, const std::string& scene_text, const RunOptions& o, int threads) {
  // --threads also bounds the packing the scene builds while loading (OpenMP's default otherwise:
  // more threads than free cores makes libgomp's waiting threads spin against the busy ones)
  if (threads > 0) omp_set_num_threads(threads);
  Simulation sim;
  Scene scene = scene_text.empty() ? load_scene(scene_path, sim) : load_scene_text(scene_text, scene_path, sim);
  if (threads > 0) sim.settings().threads = threads;  // the command line over the scene
  const RunResult r = run_scene(scene, sim, o);
  print_summary(r.summary);
  return r.status == "completed" ? 0 : r.status == "interrupted" ? 130 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  porelab::tune_allocator();
  CLI::App app{"porescale: pore-scale DEM engine of porelab " PORELAB_VERSION};
  app.require_subcommand(1);

  std::string scene_path, out = "out", restart;
  long steps = -1;
  int threads = 0;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "Run a scene: writes DIR/run.h5, run.xdmf, series.csv, summary.json");
  run->add_option("scene", scene_path, "Scene file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", out, "Output directory")->capture_default_str();
  auto* restart_option =
      run->add_option("--restart", restart, "Continue from the checkpoint of an earlier run of the same scene (its DIR, DIR/checkpoint.h5 or DIR/run.h5)")->check(CLI::ExistingPath);
  run->add_option("--steps", steps, "With --restart: number of steps to run (default: to the scene's end)")->needs(restart_option)->check(CLI::NonNegativeNumber);
  run->add_option("--threads,-j", threads, "OpenMP threads (default: the scene's, else all cores)")->check(CLI::Range(1L, kMaxThreads));
  run->add_flag("--quiet,-q", quiet, "No progress line");
  bool overwrite = false, allow_scene_change = false;
  run->add_flag("--overwrite", overwrite, "Replace the outputs of an earlier run in --out (else refused)");
  run->add_flag("--allow-scene-change", allow_scene_change, "With --restart: continue although the scene differs from the checkpoint's")
      ->needs(restart_option);
  bool continue_run = false;
  double checkpoint_interval = 0;
  run->add_flag("--continue", continue_run,
                "An unfinished run of this scene in --out (killed, or interrupted) goes on from its last checkpoint, keeping its "
                "series; without a checkpoint it starts again")
      ->excludes(restart_option);
  run->add_option("--checkpoint-interval", checkpoint_interval, "Also write a checkpoint each time this many seconds of wall time have passed")
      ->check(CLI::Range(1e-3, 1e9));
  std::vector<std::string> sets;
  run->add_option("--set", sets, "Override a scene key: section.key=value (TOML value, e.g. test.confining_stress='\"6.9 MPa\"'); repeatable");

  auto* check = app.add_subcommand("check", "Validate a scene and build it (time step, particles, walls) without running");
  check->add_option("scene", scene_path, "Scene file (TOML)")->required()->check(CLI::ExistingFile);
  std::vector<std::string> check_sets;
  check->add_option("--set", check_sets, "Override a scene key: section.key=value; repeatable");

  std::vector<std::string> key_files;
  std::string keys_out;
  auto* keys = app.add_subcommand("keys", "Print the scene-key reference (Markdown) recorded from the reader while it reads the given scenes");
  keys->add_option("scenes", key_files, "Scene files (TOML) to read")->required()->check(CLI::ExistingFile);
  keys->add_option("--out,-o", keys_out, "Write the page to this file instead of standard output");

  app::BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "Throughput benchmark (particle-steps/s) on data/bench scenes");
  bench->add_option("--scene", bo.scene, "Benchmark scene (default data/bench/packing10k.toml)");
  bench->add_option("--threads", bo.threads, "Thread counts to measure")->delimiter(',')->capture_default_str();
  bench->add_option("--settle-steps", bo.settle_steps, "Steps of the settling phase")->capture_default_str();
  bench->add_option("--dense-steps", bo.dense_steps, "Steps on the settled pile")->capture_default_str();
  bench->add_flag("--peers", bo.peers, "Also run the peer code on the same scene, same run: LIGGGHTS (Debian liggghts); with --bonded YADE (Debian yade)");
  bench->add_option("--rounds", bo.rounds, "Repetitions (with --peers: porelab and LIGGGHTS back to back per thread count in each; median ratio)")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  bench->add_option("--csv", bo.csv, "Write the figures as CSV");
  bench->add_flag("--bonded", bo.bonded, "Benchmark B: the bonded sample data/bench/bonded8k.toml (particle- and bond-steps/s)");
  bench->add_option("--bonded-steps", bo.bonded_steps, "Steps of the bonded benchmark")->capture_default_str();

  app::AccuracyOptions ao;
  auto* acc = app.add_subcommand("accuracy", "Error-versus-wall-time tables for the engine's accuracy knobs");
  acc->add_option("--csv", ao.csv, "CSV output")->capture_default_str();
  acc->add_flag("--quick", ao.quick, "Fewer points");
  acc->add_flag("--lab", ao.lab, "Also the virtual lab's knobs: triaxial peak and E at 0.69 MPa vs loading rate, density scaling, local damping, time-step "
                "safety and sample size (several minutes)");
  bool lab_only = false;
  acc->add_flag("--lab-only", lab_only, "Only the virtual lab's knobs");

  std::string demo_out = "out/demo";
  auto* demo = app.add_subcommand("demo", "Run the embedded demo scene and print its summary");
  demo->add_option("--out,-o", demo_out, "Output directory")->capture_default_str();

  if (const auto rc = porelab::parse_command_line(app, argc, argv, "porescale")) return *rc;
  try {
    if (*run) {
      RunOptions o;
      o.out = out;
      o.restart = restart;
      o.extra_steps = steps;
      o.progress = !quiet;
      o.overwrite = overwrite;
      o.allow_scene_change = allow_scene_change;
      o.continue_in_place = continue_run;
      o.checkpoint_interval_s = checkpoint_interval;
      return run_command(scene_path, sets.empty() ? "" : scene_text_with(scene_path, sets), o, threads);
    }
    if (*check) {
      Simulation sim;
      Scene scene = load_scene_text(scene_text_with(scene_path, check_sets), scene_path, sim);
      initialize_scene(scene, sim);
      finalize_run_control(scene.run, sim);
      fmt::print("{}: OK\n  particles {}, walls {}, modules {}\n  time step {:.4g} s ({} x {:.4g} s: {})\n", scene_path,
                 sim.particles().size(), sim.walls().size(), fmt::join(sim.modules(), ", "), sim.dt(), sim.settings().safety,
                 sim.time_scale().time, sim.time_scale().limit);
      if (scene.test && scene.run.steps == std::numeric_limits<long>::max())
        fmt::print("  lab test '{}': runs until the test ends\n", scene.test->kind());
      else
        fmt::print("  steps {} (t_end = {:.6g} s)\n", scene.run.steps, static_cast<double>(scene.run.steps) * sim.dt());
      return 0;
    }
    if (*keys) {
      const std::string page = porelab::key_reference(
          "Scene keys",
          "Every section and key of a porescale scene that the scene reader looks up, as recorded from the reader itself "
          "(`porescale keys`) while it read the scenes listed at the end; `./porelab keys` regenerates this page, and the test "
          "`Docs.KeyReferenceUpToDate` fails when it no longer matches the reader. Unknown keys are refused with the allowed ones "
          "listed. A `[test]` table's keys depend on its `kind`; the lab tests are described in physics.md.",
          key_files, [](const std::string& f) {
            Simulation sim;
            Scene scene = load_scene(f, sim);
            initialize_scene(scene, sim);
            finalize_run_control(scene.run, sim);
          });
      if (keys_out.empty()) fmt::print("{}", page);
      else {
        std::ofstream o(keys_out);
        o << page;
        if (!o.flush()) throw Error(fmt::format("--out '{}': cannot write the page", keys_out));
      }
      return 0;
    }
    if (*bench) return app::bench(bo);
    if (*acc) {
      if (lab_only) {
        ao.lab = true;
        ao.engine = false;
      }
      return app::accuracy(ao);
    }
    if (*demo) {
      RunOptions o;
      o.out = demo_out;
      o.overwrite = true;  // the demo's own directory
      return run_command("<embedded demo scene>", app::demo_scene(), o, 0);
    }
  } catch (const InstabilityError& e) {
    fmt::print(stderr, "porescale: unstable: {}\n", e.what());
    return 3;
  } catch (const Error& e) {
    fmt::print(stderr, "porescale: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "porescale: error: {}\n", e.what());
    return 2;
  }
  return 0;
}

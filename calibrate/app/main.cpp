// calibrate: fitting scene keys (DEM micro-parameters) to lab data with NLopt (docs/calibration.md).
//   calibrate run CALIB.toml --out DIR [--jobs K] [--threads T] [--cache DIR2] [--from NAME] [--level NAME]
//                 [--max-evaluations N] [--initial-step F] [--overwrite] [--quiet] [--no-plots]
//   calibrate check CALIB.toml     reads the file and loads every scene at the bounds, runs nothing
//   calibrate compare DIR...       one table row per calibration: what each level cost, the optimum
// Calibration files: calibrate/calibration_file.h; DIR layout and resume: calibrate/calibration.h.
// Exit status: 0 done; 2 bad input (the message names file, line and key) or a DIR that cannot be
// used; 130 interrupted (rerun the same command to resume: finished runs are reused).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "calibration.h"
#include "calibration_file.h"
#include "porelab/cli.h"

namespace {

// The figures of a finished calibration through the plot tool, when it and its Python are there.
void draw(const std::filesystem::path& out) {
#ifdef PORELAB_PLOT_TOOL
  const char* python = "/usr/bin/python3";
  if (!std::filesystem::exists(PORELAB_PLOT_TOOL) || !std::filesystem::exists(python)) return;
  const std::string cmd = fmt::format("'{}' '{}' '{}' > /dev/null", python, PORELAB_PLOT_TOOL, out.string());
  if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "calibrate: the figures could not be drawn (./porelab plot {} says why)\n", out.string());
#else
  (void)out;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"calibrate: fits scene keys to lab data with NLopt, porelab " PORELAB_VERSION};
  app.require_subcommand(1);
  std::string path, out = "out/calibration", cache;
  calibrate::RunCalibrationOptions o;
  bool quiet = false, no_plots = false;
  auto* run = app.add_subcommand("run", "Run a calibration: DIR/report.md, report.json, best.toml, trajectory.csv, sensitivity.csv, runs/");
  run->add_option("calibration", path, "Calibration file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", out, "Output directory (a rerun into it resumes)")->capture_default_str();
  run->add_option("--jobs,-j", o.jobs, "Lab runs at once (default: [calibration] jobs)")->check(CLI::Range(1, 256));
  run->add_option("--threads", o.threads, "Engine threads per run (default: [calibration] threads; 0: cores / jobs)")->check(CLI::Range(0, 1024));
  run->add_option("--cache", cache, "Run store shared between calibrations (default: DIR/runs)");
  run->add_flag("--overwrite", o.overwrite, "Use a DIR that holds other files");
  run->add_flag("--quiet,-q", quiet, "No line per evaluation");
  run->add_flag("--no-plots", no_plots, "Do not draw the figures");
  run->add_option("--from", o.from, "Start at this level from the parameters' start values, the coarser levels skipped (full: single-fidelity)");
  run->add_option("--max-evaluations", o.max_evaluations, "The full level's budget (default: [calibration] max_evaluations)")->check(CLI::Range(1L, 1000000L));
  run->add_option("--initial-step", o.initial_step, "The full level's first step, a fraction of each range (default: [calibration] initial_step)")
      ->check(CLI::Range(1e-9, 0.5));
  run->add_option("--checkpoint-interval", o.checkpoint_interval_s,
                  "Seconds of wall time between a lab run's checkpoints (default 300; a killed calibration continues its runs from them)")
      ->check(CLI::Range(1e-3, 1e9));
  run->add_option("--level", o.level, "Stop after this level (a [[fidelity]] name, or full); a later run to the full level reuses its runs");
  auto* check = app.add_subcommand("check", "Validate a calibration file and load its scenes at the bounds (runs nothing)");
  check->add_option("calibration", path, "Calibration file (TOML)")->required()->check(CLI::ExistingFile);
  std::vector<std::string> compared;
  auto* compare = app.add_subcommand("compare", "One table row per calibration output directory: what each level cost, objective, optimum");
  compare->add_option("dirs", compared, "Output directories of calibrate run")->required();
  if (const auto rc = porelab::parse_command_line(app, argc, argv, "calibrate")) return *rc;
  try {
    if (*compare) {
      std::vector<std::filesystem::path> dirs(compared.begin(), compared.end());
      std::cout << calibrate::compare_reports(dirs);
      return 0;
    }
    const calibrate::CalibrationFile c = calibrate::read_calibration(path);
    calibrate::check_scenes(c);
    if (*check) {
      fmt::print("{}: valid ({} parameters, {} tests, {} targets, {} curves, {} level(s))\n", path, c.parameters.size(), c.tests.size(),
                 c.targets.size(), c.curves.size(), c.levels());
      return 0;
    }
    o.out = out;
    o.cache = cache;
    o.progress = !quiet;
    const calibrate::CalibrationOutcome r = calibrate::run_calibration(c, o);
    std::ifstream md(std::filesystem::path(out) / "report.md");
    std::cout << md.rdbuf();
    if (r.status == "interrupted") {
      std::cerr << "calibrate: interrupted; rerun the same command to go on (finished runs are reused)\n";
      return 130;
    }
    if (!no_plots) draw(out);
    fmt::print("\noutputs {}\n", out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "calibrate: " << e.what() << "\n";
    return 2;
  }
}

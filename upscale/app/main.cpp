// upscale: virtual-lab sweeps of porescale scenes into constitutive tables (docs/tables.md).
//   upscale run SWEEP.toml --out DIR [--jobs K] [--threads T] [--overwrite] [--progress]
//   upscale table ewing-bank --out DIR   the closed-form Ewing Bank table (closed_form_table.h), CSV + HDF5
//   upscale export TABLES [--table NAME] --rocktab FILE --overburden P --biot A [--initial-effective-stress S]
//                  an ECLIPSE/OPM ROCKTAB include (METRIC) of a uniaxial_strain table (table_io.h write_rocktab);
//                  with S the multipliers are 1 at S, else the table's own multipliers
// Sweep files: upscale/sweep/sweep_file.h; DIR layout and resume: upscale/sweep/sweep_runner.h;
// tables: upscale/sweep/sweep_tables.h.
// Exit status: 0 every point completed and every table written; 2 bad input (the message names
// file, line and key), a DIR that cannot be used, or a table that cannot be built; 3 one or more
// points failed (named on stderr; the tables are built from the others); 130 interrupted
// (rerun the same command to resume).
// MPI: `mpirun -n R upscale run SWEEP.toml --out DIR [--jobs K]` spreads the points over R ranks
// (K at once on each; rank 0 writes the manifest and the tables, which are the serial ones).
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include "closed_form_table.h"
#include "porelab/cli.h"
#include "porelab/types.h"
#include "porelab/units.h"
#include "sweep/mpi_ranks.h"
#include "sweep/sweep_file.h"
#include "sweep/sweep_runner.h"
#include "table_io.h"

namespace {

// The exit status of `upscale ...` (see the top).
int run_upscale(int argc, char** argv, const upscale::sweep::MpiRanks& mpi);

}  // namespace

int main(int argc, char** argv) {
  std::optional<upscale::sweep::MpiRanks> mpi;
  try {
    mpi.emplace(&argc, &argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "upscale: error: {}\n", e.what());
    return 2;
  }
  const int rc = run_upscale(argc, argv, *mpi);
  // an error on one rank of an mpirun job ends the others (they would wait for it forever)
  if (rc != 0 && mpi->size() > 1 && rc != 3 && rc != 130) mpi->abort(rc);
  return rc;
}

namespace {

int run_upscale(int argc, char** argv, const upscale::sweep::MpiRanks& mpi) {
  CLI::App app{"upscale: virtual-lab sweeps to constitutive tables, porelab " PORELAB_VERSION};
  app.require_subcommand(1);
  std::string sweep_path, out;
  upscale::sweep::RunnerOptions o;
  bool progress = false;
  auto* run = app.add_subcommand("run", "Run a sweep of lab scenes: writes DIR/manifest.json, DIR/points/NNNN/, DIR/tables.h5 and DIR/<table>.csv");
  run->add_option("sweep", sweep_path, "Sweep file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", out, "Output directory (an earlier run of the same sweep there is resumed)")->required();
  run->add_option("--jobs,-j", o.jobs, "Points run at once")->check(CLI::Range(1, 256))->capture_default_str();
  run->add_option("--threads,-t", o.threads, "Engine threads per point (default: the scene's [run] threads, else cores / jobs)")
      ->check(CLI::Range(1, 4096));
  run->add_flag("--overwrite", o.overwrite, "Replace the outputs of another (or the same) sweep in --out instead of refusing (resuming)");
  run->add_flag("--progress", progress, "Progress line on stderr even when it is not a terminal");
  run->add_option("--checkpoint-interval", o.checkpoint_interval_s,
                  "Seconds of wall time between a point's checkpoints (a killed sweep continues its points from them)")
      ->check(CLI::Range(1e-3, 1e9))
      ->capture_default_str();
  std::string which, table_out = "data/tables";
  auto* table = app.add_subcommand("table", "Write a closed-form table in the table schema of docs/tables.md (CSV + HDF5)");
  table->add_option("which", which, "ewing-bank")->required()->check(CLI::IsMember({"ewing-bank"}));
  table->add_option("--out,-o", table_out, "Output directory")->capture_default_str();
  std::string tables_path, table_name, rocktab, overburden, initial;
  double biot = 1.0;
  auto* exp = app.add_subcommand("export", "Write a uniaxial_strain table as an ECLIPSE/OPM ROCKTAB include (METRIC, absolute pressure)");
  exp->add_option("tables", tables_path, "Table file (.h5 or .csv)")->required()->check(CLI::ExistingFile);
  exp->add_option("--table", table_name, "Table name in an HDF5 file with several (default: its only table)");
  exp->add_option("--rocktab", rocktab, "ROCKTAB include to write")->required();
  exp->add_option("--overburden", overburden, "Vertical (overburden) stress, e.g. \"76 MPa\"")->required();
  exp->add_option("--biot", biot, "Biot coefficient alpha: p = (sigma_v - sigma'_v) / alpha")->check(CLI::Range(1e-6, 1.0))->capture_default_str();
  exp->add_option("--initial-effective-stress", initial, "Vertical effective stress where the multipliers are 1 (default: the table's own multipliers)");
  if (const auto rc = porelab::parse_command_line(app, argc, argv, "upscale")) return *rc;
  try {
    if (*exp) {
      auto stress = [](const std::string& option, const std::string& text) {
        try {
          const double v = porelab::parse_quantity(text, porelab::dim::pressure);
          if (!(v > 0)) throw porelab::Error("must be > 0");
          return v;
        } catch (const std::exception& e) {
          throw porelab::Error(fmt::format("{} '{}': {}", option, text, e.what()));
        }
      };
      const double sigma_v = stress("--overburden", overburden);
      upscale::TableData t = upscale::read_table(tables_path, table_name);
      if (t.kind() != "uniaxial_strain")
        throw porelab::Error(fmt::format("{}: kind '{}', a ROCKTAB needs a uniaxial_strain table", t.source, t.kind()));
      double s_i = 0.0;
      if (!initial.empty()) {
        s_i = stress("--initial-effective-stress", initial);
        t.columns.erase("pv_multiplier");  // normalised at s_i from porosity and permeability instead
        t.columns.erase("trans_multiplier");
      }
      upscale::write_rocktab(t, sigma_v, biot, s_i, rocktab);
      fmt::print("wrote {} ({} rows of {}, overburden {:g} Pa, biot {:g})\n", rocktab, t.column("effective_stress_Pa").size(), t.source, sigma_v, biot);
      return 0;
    }
    if (*table) {
      std::filesystem::create_directories(table_out);
      const upscale::TableData t = upscale::ewing_bank_closed_form_table();
      upscale::write_table_csv(t, std::filesystem::path(table_out) / (t.name + ".csv"));
      upscale::write_table_h5(t, std::filesystem::path(table_out) / (t.name + ".h5"));
      fmt::print("wrote {}/{}.csv and .h5\n", table_out, t.name);
      return 0;
    }
    o.out = out;
    o.progress = mpi.rank() == 0 && (progress || ::isatty(STDERR_FILENO));
    o.mpi = &mpi;
    upscale::sweep::Sweep sweep = upscale::sweep::read_sweep(sweep_path);
    if (mpi.rank() == 0) upscale::sweep::check_points_load(sweep);
    upscale::sweep::SweepRunner runner(std::move(sweep), o);
    const upscale::sweep::SweepOutcome r = runner.run();
    if (mpi.rank() > 0) return 0;  // rank 0 reports
    for (const auto& f : r.failed) fmt::print(stderr, "upscale: failed: {}\n", f);
    if (r.interrupted) {
      fmt::print(stderr, "upscale: interrupted: {} of {} points completed; run the same command again to resume\n", r.completed, r.points);
      return 130;
    }
    for (const auto& e : r.table_errors) fmt::print(stderr, "upscale: error: {}\n", e);
    fmt::print("points            {} completed{} of {}{}\n", r.completed, r.kept ? fmt::format(" ({} from an earlier run)", r.kept) : "",
               r.points, r.failed.empty() ? "" : fmt::format(", {} failed", r.failed.size()));
    for (const auto& t : r.tables) fmt::print("table             {}/{}.csv (and tables.h5)\n", out, t);
    fmt::print("manifest          {}/manifest.json\n", out);
    if (!r.failed.empty()) {
      std::string names;
      for (const auto& f : r.failed) names += (names.empty() ? "" : ", ") + f.substr(0, f.find(' ', 6));
      fmt::print(stderr, "upscale: {} of {} points failed ({}); the tables are built from the others\n", r.failed.size(), r.points, names);
      return 3;
    }
    return r.table_errors.empty() ? 0 : 2;
  } catch (const porelab::Error& e) {
    fmt::print(stderr, "upscale: error: {}\n", e.what());
    return 2;
  } catch (const upscale::TableError& e) {
    fmt::print(stderr, "upscale: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "upscale: error: {}\n", e.what());
    return 2;
  }
}

}  // namespace

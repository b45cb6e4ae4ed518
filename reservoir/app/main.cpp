// reservoir: depletion, compaction, permeability-decline and stress-transfer forecasts.
//   reservoir run FIELD.toml --out DIR [--set section.key=value ...]
//                                          forecast.csv/.h5, profiles.csv, summary.json (forecast.h)
//   reservoir check FIELD.toml             validate a field file
//   reservoir accuracy [--csv FILE] [--quick]  error vs cells and vs CVODE rtol against the analytic solutions,
//                                          the transport front and the load-path cycle
//   reservoir bench [--cells N] [--years Y] [--field F ...] [--jacobian analytic|difference_quotient|dense]
//                                          1,000 cells, 30 years, monthly output: the whole forecast of the
//                                          Ewing Bank field and of the Decatur-like coupled injection
// Exit status: 0 done, 2 bad input, 3 the solver failed (outputs written, summary status "failed"),
// 130 interrupted by SIGINT/SIGTERM (outputs written, status "interrupted").
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "porelab/cli.h"
#include "porelab/key_catalogue.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"
#include "porelab/types.h"

#include "forecast.h"
#include "verification.h"

using namespace reservoir;

namespace {

void print_forecast(const nlohmann::json& j) {
  fmt::print("status              {}\n", j["status"].get<std::string>());
  if (j.contains("cumulative_m3")) {
    fmt::print("cells               {} ({})\n", j["cells"].get<int>(), j["geometry"].get<std::string>());
    fmt::print("final time          {:.4g} yr\n", j["final_time_s"].get<double>() / (365.25 * 86400));
    fmt::print("cumulative          {:.6g} m^3 ({:.6g} kg)\n", j["cumulative_m3"].get<double>(), j["cumulative_kg"].get<double>());
    fmt::print("final rate          {:.6g} m^3/d\n", j["final_rate_m3_per_s"].get<double>() * 86400);
    fmt::print("mean pressure       {:.6g} MPa\n", j["final_mean_pressure_Pa"].get<double>() / 1e6);
    fmt::print("k/k0 at well, mean  {:.4f}, {:.4f}\n", j["final_k_over_k0_well"].get<double>(), j["final_k_over_k0_mean"].get<double>());
    fmt::print("compaction mean/max {:.4g} / {:.4g} m\n", j["final_compaction_mean_m"].get<double>(),
               j["final_compaction_max_m"].get<double>());
    if (j.contains("final_subsidence_m")) fmt::print("subsidence          {:.4g} m\n", j["final_subsidence_m"].get<double>());
    fmt::print("mass balance        {:.3e} (relative)\n", j["mass_balance_relative_error"].get<double>());
    const auto& c = j["cvode"];
    fmt::print("CVODE               {} steps, {} Newton iterations, {} Jacobians ({})\n", c["steps"].get<long>(),
               c["newton_iters"].get<long>(), c["jac_evals"].get<long>(), c["jacobian"].get<std::string>());
  }
  if (j.contains("stress_transfer"))
    for (const auto& [name, l] : j["stress_transfer"]["layers"].items())
      fmt::print("stress transfer     {:10s} max dCFS {:.4g} MPa{}\n", name, l["max_dcfs_Pa"].get<double>() / 1e6,
                 l["threshold_crossed"].get<bool>() ? "  (threshold crossed)" : "");
  fmt::print("wall time           {:.3f} s\n", j["wall_s"].get<double>());
}

int accuracy(const std::string& csv_path, bool quick) {
  std::ofstream csv(csv_path);
  // the CSV layout of `porescale accuracy` (knob, its value, the metric), so `porelab plot` draws both
  csv << "knob,value,metric,relative_error_1,wall_s,cells_1,rtol_1,steps_1,rhs_evals_1,newton_iters_1,jac_evals_1\n";
  fmt::print("{:8s} {:>6s} {:>8s} {:>12s} {:>9s} {:>7s} {:>8s} {:>7s} {:>5s}\n", "case", "cells", "rtol", "rel. error", "wall s",
             "steps", "rhs", "newton", "jac");
  auto row = [&](const char* name, bool by_cells, int cells, double rtol, const verification::CaseResult& r,
                 const char* metric = "pressure vs analytic") {
    const auto& s = r.solve.stats;
    fmt::print("{:8s} {:6d} {:8.0e} {:12.4e} {:9.4f} {:7d} {:8d} {:7d} {:5d}\n", name, cells, rtol, r.error, r.solve.wall_s, s.steps,
               s.rhs_evals, s.newton_iters, s.jac_evals);
    csv << fmt::format("{},{},{} {},{:.6e},{:.6f},{},{:g},{},{},{},{}\n", by_cells ? "cells" : "rtol",
                       by_cells ? fmt::format("{}", cells) : fmt::format("{:g}", rtol), name, metric, r.error, r.solve.wall_s, cells, rtol, s.steps,
                       s.rhs_evals, s.newton_iters, s.jac_evals);
  };
  // --quick: the coarser half of every series (a smoke run of the whole table)
  auto pick = [&](std::vector<double> v) {
    if (quick) v.resize((v.size() + 1) / 2);
    return v;
  };
  for (double n : pick({25, 50, 100, 200, 400})) row("linear", true, int(n), 1e-10, verification::run_linear(int(n), 1e-10));
  for (double rtol : pick({1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10})) row("linear", false, 400, rtol, verification::run_linear(400, rtol));
  for (double n : pick({50, 100, 200, 400, 800})) row("radial", true, int(n), 1e-10, verification::run_radial(int(n), 1e-10));
  for (double rtol : pick({1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10})) row("radial", false, 800, rtol, verification::run_radial(800, rtol));
  // transport: the front against the advection-dispersion solution with D_num = v dx/2, and its
  // L1 distance from plug flow (the numerical dispersion itself, falling as sqrt(dx))
  auto transport = [&](bool by_cells, int n, double rtol) {
    const auto t = verification::run_transport(n, rtol);
    row("front", by_cells, n, rtol, {t.dispersion_error, t.solve}, "concentration vs advection-dispersion (D_num)");
    csv << fmt::format("{},{},front L1 from plug flow (m),{:.6e},{:.6f},{},{:g},{},{},{},{}\n", by_cells ? "cells" : "rtol",
                       by_cells ? fmt::format("{}", n) : fmt::format("{:g}", rtol), t.plug_l1_m, t.solve.wall_s, n, rtol,
                       t.solve.stats.steps, t.solve.stats.rhs_evals, t.solve.stats.newton_iters, t.solve.stats.jac_evals);
    fmt::print("{:8s} {:6d} {:8.0e}   front L1 from plug flow {:.4f} m (2 sqrt(D_num t / pi) = {:.4f} m)\n", "", n, rtol, t.plug_l1_m,
               t.predicted_l1_m);
  };
  for (double n : pick({50, 100, 200, 400, 800})) transport(true, int(n), 1e-8);
  for (double rtol : pick({1e-4, 1e-5, 1e-6, 1e-7, 1e-8})) transport(false, 400, rtol);
  // load-path cycle: the compaction a produce-inject cycle leaves, against the finest run
  const int ref_cells = quick ? 400 : 1600;
  const double ref = verification::run_load_path_cycle(ref_cells, quick ? 1e-8 : 1e-10).residual_compaction_m;
  auto cycle = [&](bool by_cells, int n, double rtol) {
    const auto c = verification::run_load_path_cycle(n, rtol);
    row("cycle", by_cells, n, rtol, {std::abs(c.residual_compaction_m - ref) / std::abs(ref), c.solve}, "residual compaction vs finest");
  };
  fmt::print("cycle: residual compaction {:.6e} m at {} cells, rtol {:g} (the reference)\n", ref, ref_cells, quick ? 1e-8 : 1e-10);
  for (double n : pick({25, 50, 100, 200, 400, 800})) cycle(true, int(n), quick ? 1e-8 : 1e-10);
  for (double rtol : pick({1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8})) cycle(false, ref_cells, rtol);
  fmt::print("csv: {}\n", csv_path);
  return 0;
}

// The whole forecast (files written to a scratch directory, as a user's run) of a field on N cells
// for Y years with monthly output, best of 3.
int bench(int cells, double years, const std::vector<std::string>& fields, const std::string& jacobian) {
  bool all_met = true;
  for (const std::string& field_path : fields) {
    Field f = load_field_text(porelab::read_text_file(field_path, "bench field"), field_path);
    f.depletion->grid.cells = cells;
    f.end_s = years * 365.25 * 86400;
    f.output_interval_s = 365.25 * 86400 / 12;
    f.solver.jacobian = jacobian == "analytic"              ? SolveOptions::Jacobian::analytic
                        : jacobian == "difference_quotient" ? SolveOptions::Jacobian::difference_quotient
                                                            : SolveOptions::Jacobian::dense;
    std::string with = f.depletion->rock.has_memory() ? "load-path memory" : "no load-path memory";
    if (f.depletion->transport) with += ", transport";
    if (f.dissolution) with += ", exposure-driven dissolution";
    if (f.stress_transfer) with += f.stress_transfer->coupled ? ", coupled stress transfer" : ", stress transfer";
    fmt::print("bench: {} ({} cells, {:.0f} years, {} monthly outputs, rtol {:g}, {} Jacobian, one core; {})\n", field_path, cells,
               years, f.output_times().size(), f.solver.rtol, jacobian, with);
    // the model alone: every output taken (a snapshot per month), no files
    double best_model = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
      Depletion model(*f.depletion);
      double sink = 0;
      const SolveResult r = model.run(f.output_times(), f.solver, [&](const Snapshot& o) { sink += o.pressure_Pa.back(); });
      best_model = std::min(best_model, r.wall_s);
      if (!(sink > 0)) throw porelab::Error("bench: no pressures");
    }
    fmt::print("model alone (every monthly state, no files), best of 3: {:.4f} s\n", best_model);
    const auto dir = std::filesystem::temp_directory_path() / fmt::format("porelab_reservoir_bench_{}", ::getpid());
    nlohmann::json s;
    // best of 3 whole forecasts: wall time and the solve's share
    auto forecast = [&](const Field& field) {
      double best = 1e300, best_solver = 0;
      for (int rep = 0; rep < 3; ++rep) {
        s = run_forecast(field, dir, /*quiet=*/true, /*overwrite=*/true);
        if (s["wall_s"].get<double>() < best) {
          best = s["wall_s"].get<double>();
          best_solver = s["solver_wall_s"].get<double>();
        }
      }
      return std::pair{best, best_solver};
    };
    const auto [best, best_solver] = forecast(f);
    const double text_every = f.profile_every * f.output_interval_s / (365.25 * 86400);
    fmt::print("whole forecast (series and every cell at every output in forecast.h5, profiles.csv every {:g} yr, stress column, "
               "summary), best of 3: {:.4f} s, of which the solve with its outputs {:.4f} s {}\n",
               text_every, best, best_solver, best < 1 ? "(< 1 s target met)" : "(over the 1 s target)");
    if (f.profile_every > 1) {
      Field every = f;
      every.profile_every = 1;
      const auto [all, all_solver] = forecast(every);
      fmt::print("  with profiles.csv at every output as well ({:.0f} MB of text), best of 3: {:.4f} s\n",
                 static_cast<double>(std::filesystem::file_size(dir / "profiles.csv")) / 1e6, all);
    }
    std::filesystem::remove_all(dir);
    const auto& c = s["cvode"];
    fmt::print("CVODE: {} steps, {} rhs evaluations (+{} for Jacobians), {} Newton iterations ({} convergence failures), "
               "{} Jacobian evaluations, {} error-test failures; mass balance {:.1e}\n",
               c["steps"].get<long>(), c["rhs_evals"].get<long>(), c["jac_rhs_evals"].get<long>(), c["newton_iters"].get<long>(),
               c["newton_conv_fails"].get<long>(), c["jac_evals"].get<long>(), c["error_test_fails"].get<long>(),
               s["mass_balance_relative_error"].get<double>());
    all_met = all_met && best < 1;
  }
  return all_met ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reservoir: depletion / compaction / stress-transfer forecasts of porelab " PORELAB_VERSION};
  app.require_subcommand(1);
  std::string field_path, out = "out/reservoir", csv = "accuracy.csv";
  bool quiet = false;
  auto* run = app.add_subcommand("run", "Run a field: writes DIR/forecast.csv, .h5, profiles.csv, summary.json (./porelab plot DIR draws them)");
  run->add_option("field", field_path, "Field file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", out, "Output directory")->capture_default_str();
  run->add_flag("--quiet,-q", quiet, "No progress lines");
  bool overwrite = false;
  run->add_flag("--overwrite", overwrite, "Replace the outputs of an earlier run in --out (else refused)");
  std::vector<std::string> sets;
  run->add_option("--set", sets, "Override a field key: section.key=value (TOML value, e.g. rock.table='\"DIR/tables.h5\"'; relative paths from the field file)");
  auto* check = app.add_subcommand("check", "Validate a field file");
  check->add_option("field", field_path, "Field file (TOML)")->required()->check(CLI::ExistingFile);
  std::vector<std::string> key_files;
  std::string keys_out;
  auto* keys = app.add_subcommand("keys", "Print the field-key reference (Markdown) recorded from the reader while it reads the given fields");
  keys->add_option("fields", key_files, "Field files (TOML) to read")->required()->check(CLI::ExistingFile);
  keys->add_option("--out,-o", keys_out, "Write the page to this file instead of standard output");
  auto* acc = app.add_subcommand("accuracy", "Error vs cells and CVODE rtol against the analytic solutions (table + CSV)");
  acc->add_option("--csv", csv, "CSV file")->capture_default_str();
  bool quick = false;
  acc->add_flag("--quick", quick, "The coarser half of every series");
  int cells = 1000;
  double years = 30;
  std::vector<std::string> bench_fields{std::string(PORELAB_DATA_DIR) + "/fields/ewing_bank.toml",
                                        std::string(PORELAB_DATA_DIR) + "/fields/decatur_co2_injection.toml"};
  auto* b = app.add_subcommand("bench", "1,000 cells, 30 years, monthly output, the whole forecast (target < 1 s on one core)");
  b->add_option("--cells", cells)->check(CLI::Range(1, 10'000'000))->capture_default_str();
  b->add_option("--years", years)->check(CLI::Range(1e-6, 1e4))->capture_default_str();
  b->add_option("--field", bench_fields, "Field file(s); default: Ewing Bank (depletion) and the Decatur-like injection (transport, dissolution, coupled column)")
      ->capture_default_str();
  std::string jacobian = "analytic";
  b->add_option("--jacobian", jacobian, "analytic (banded), difference_quotient (banded) or dense")
      ->check(CLI::IsMember({"analytic", "difference_quotient", "dense"}))
      ->capture_default_str();
  if (const auto rc = porelab::parse_command_line(app, argc, argv, "reservoir")) return *rc;
  try {
    if (*run) {
      const Field f = load_field_text(porelab::apply_toml_sets(porelab::read_text_file(field_path, "field file"), sets), field_path);
      try {
        print_forecast(run_forecast(f, out, quiet, overwrite));
      } catch (const SolverError& e) {
        std::cerr << "reservoir: " << e.what() << "\n(outputs up to the failure are in " << out << ")\n";
        return 3;
      } catch (const RunInterrupted& e) {
        std::cerr << "reservoir: " << e.what() << " (outputs up to there are in " << out << ")\n";
        return 130;
      }
      fmt::print("outputs             {}\n", out);
      fmt::print("plot                ./porelab plot {}\n", std::filesystem::absolute(out).lexically_normal().string());
      return 0;
    }
    if (*check) {
      const Field f = load_field(field_path);
      fmt::print("{}: valid ({} outputs{}{})\n", field_path, f.output_times().size(), f.depletion ? ", depletion" : "",
                 f.stress_transfer ? ", stress transfer" : "");
      return 0;
    }
    if (*keys) {
      const std::string page = porelab::key_reference(
          "Field keys",
          "Every section and key of a reservoir field file that the field reader looks up, as recorded from the reader itself "
          "(`reservoir keys`) while it read the fields listed at the end; `./porelab keys` regenerates this page, and the test "
          "`Docs.KeyReferenceUpToDate` fails when it no longer matches the reader. Unknown keys are refused with the allowed ones "
          "listed. The model behind the keys is described in reservoir.md, the tables a field reads in tables.md.",
          key_files, [](const std::string& f) { (void)load_field(f); });
      if (keys_out.empty()) fmt::print("{}", page);
      else {
        std::ofstream o(keys_out);
        o << page;
        if (!o.flush()) throw std::runtime_error(fmt::format("--out '{}': cannot write the page", keys_out));
      }
      return 0;
    }
    if (*acc) return accuracy(csv, quick);
    if (*b) return bench(cells, years, bench_fields, jacobian);
  } catch (const std::exception& e) {
    std::cerr << "reservoir: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

#include "forecast.h"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "porelab/interrupt.h"
#include "porelab/series.h"
#include "porelab/h5.h"
#include "porelab/output_dir.h"

namespace reservoir {
namespace {

// SIGINT/SIGTERM during a run (porelab/interrupt.h): stop after the current output, write
// everything, status "interrupted".
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

namespace {

// The depletion run: forecast.csv and profiles.csv written as the solver reports each output time
// (kept in memory for forecast.h5 and the summary).
struct DepletionRun {
  std::optional<Depletion> model;
  std::unique_ptr<porelab::SeriesWriter> series;
  std::vector<std::vector<double>> prof_p, prof_s, prof_smax, prof_phi, prof_k, prof_dh;
  SolveResult solve;
  double switch_time = -1, max_mass_error = 0, mass_scale = 0;
  std::vector<double> switch_times;
  std::string error;
  bool interrupted = false;
};

void run_depletion(const Field& f, const std::filesystem::path& out, bool quiet, const std::vector<double>& times, DepletionRun& r) {
  std::optional<Depletion>& model = r.model;
  model.emplace(*f.depletion);
  const DepletionSetup& s = model->setup();
  r.series = std::make_unique<porelab::SeriesWriter>(
      out / "forecast.csv",
      std::vector<std::string>{"time_s", "time_yr", "well_rate_kg_per_s", "rate_m3_per_s", "bhp_Pa", "on_pressure_limit_1",
                               "cumulative_kg", "cumulative_m3", "influx_kg", "stored_change_kg", "mean_pressure_Pa", "depletion_Pa",
                               "well_cell_pressure_Pa", "k_over_k0_well_1", "k_over_k0_mean_1", "porosity_well_1", "porosity_mean_1",
                               "compaction_mean_m", "compaction_max_m", "subsidence_m"},
      std::nullopt, /*keep=*/true);
  porelab::SeriesWriter profiles(out / "profiles.csv", {"time_s", "cell_1", "position_m", "pressure_Pa", "effective_stress_Pa",
                                                        "max_effective_stress_Pa", "porosity_1", "k_over_k0_1", "compaction_m"});
  const Grid& g = s.grid;
  const double vt = g.total_volume();
  auto& series = r.series;
  auto& max_mass_error = r.max_mass_error;
  auto& prof_p = r.prof_p;
  auto& prof_s = r.prof_s;
  auto& prof_phi = r.prof_phi;
  auto& prof_k = r.prof_k;
  auto& prof_dh = r.prof_dh;
  auto report = [&](const Snapshot& o) {
    double kmean = 0, phimean = 0, subs = 0;
    for (size_t i = 0; i < o.k_over_k0.size(); ++i) {
      kmean += o.k_over_k0[i] * g.volume[i] / vt;
      phimean += o.porosity[i] * g.volume[i] / vt;
    }
    if (f.subsidence) {
      const SubsidenceConfig& c = *f.subsidence;
      if (g.geometry == Geometry::radial) {
        for (size_t i = 0; i < o.compaction_m.size(); ++i)
          subs += geertsma_ring_subsidence(g.face[i], g.face[i + 1], o.compaction_m[i], c.depth_m, c.poisson);
      } else {
        subs = geertsma_ring_subsidence(0, c.radius_m, o.compaction_mean_m, c.depth_m, c.poisson);
      }
    }
    const double rate_m3 = o.well_rate_kg_per_s / s.fluid.reference_density;
    series->row({o.time_s, o.time_s / (365.25 * 86400), o.well_rate_kg_per_s, rate_m3, o.bhp_Pa, o.on_pressure_limit ? 1.0 : 0.0,
                 o.produced_kg, o.produced_kg / s.fluid.reference_density, o.influx_kg, o.stored_change_kg, o.mean_pressure_Pa,
                 s.initial_pressure_Pa - o.mean_pressure_Pa,
                 o.pressure_Pa[0], o.k_over_k0[0], kmean, o.porosity[0], phimean, o.compaction_mean_m, o.compaction_max_m, subs});
    // relative to the largest mass moved so far (net production passes 0 when a well injects back)
    r.mass_scale = std::max({r.mass_scale, std::abs(o.produced_kg), std::abs(o.influx_kg)});
    if (r.mass_scale > 0)
      max_mass_error = std::max(max_mass_error, std::abs(o.produced_kg - o.influx_kg - o.stored_change_kg) / r.mass_scale);
    for (size_t i = 0; i < o.pressure_Pa.size(); ++i)
      profiles.row({o.time_s, static_cast<double>(i), g.centre[i], o.pressure_Pa[i], o.effective_stress_Pa[i], o.max_effective_stress_Pa[i],
                    o.porosity[i], o.k_over_k0[i], o.compaction_m[i]});
    prof_p.push_back(o.pressure_Pa);
    prof_s.push_back(o.effective_stress_Pa);
    r.prof_smax.push_back(o.max_effective_stress_Pa);
    prof_phi.push_back(o.porosity);
    prof_k.push_back(o.k_over_k0);
    prof_dh.push_back(o.compaction_m);
    if (porelab::interrupt_requested()) throw Interrupted("interrupted at t = " + std::to_string(o.time_s) + " s");
    if (!quiet && times.size() >= 10 && series->rows() % (times.size() / 10) == 0)
      std::fprintf(stderr, "reservoir: %3.0f%%  t = %.4g yr\n", 100.0 * o.time_s / f.end_s, o.time_s / (365.25 * 86400));
  };
  try {
    r.solve = model->run(times, f.solver, report);
  } catch (const Interrupted& e) {
    r.interrupted = true;
    r.error = e.what();
    r.solve = model->last_result();
  } catch (const std::exception& e) {
    r.error = e.what();
    r.solve = model->last_result();
  }
  r.switch_time = model->switch_time();
  r.switch_times = model->switch_times();
}

// Stress transfer on the output times (and t = 0): stress_transfer.csv and its summary.
std::unique_ptr<porelab::SeriesWriter> run_stress_transfer(const Field& f, const std::filesystem::path& out, const std::vector<double>& times,
                                                           nlohmann::json& st_summary) {
  std::unique_ptr<porelab::SeriesWriter> stress;
  const StressTransferConfig& c = *f.stress_transfer;
  const StressTransfer column(c.layers, c.table, c.lambda.initial, c.friction);
  std::vector<std::string> cols{"time_s", "lambda_1", "strain_increment_1", "force_N_per_m"};
  for (const Layer& l : c.layers)
    for (const char* q : {"_sigma_h_Pa", "_dsigma_h_Pa", "_dcfs_Pa"}) cols.push_back(l.name + q);
  stress = std::make_unique<porelab::SeriesWriter>(out / "stress_transfer.csv", cols, std::nullopt, /*keep=*/true);
  std::vector<double> first_cross(c.layers.size(), -1), max_dcfs(c.layers.size(), -1e300);
  std::vector<double> all{0.0};
  all.insert(all.end(), times.begin(), times.end());
  double max_force_error = 0;
  for (double t : all) {
    const ColumnState cs = column.at(c.lambda(t));
    std::vector<double> row{t, cs.lambda, cs.strain_increment, cs.force_N_per_m};
    for (size_t j = 0; j < c.layers.size(); ++j) {
      row.insert(row.end(), {cs.sigma_h_Pa[j], cs.dsigma_h_Pa[j], cs.dcfs_Pa[j]});
      max_dcfs[j] = std::max(max_dcfs[j], cs.dcfs_Pa[j]);
      if (cs.dcfs_Pa[j] >= c.threshold_Pa && first_cross[j] < 0) first_cross[j] = t;
    }
    max_force_error = std::max(max_force_error, std::abs(cs.force_N_per_m - column.initial_force()) / column.initial_force());
    stress->row(row);
  }
  st_summary["friction"] = c.friction;
  st_summary["threshold_Pa"] = c.threshold_Pa;
  st_summary["table"] = c.table_source;
  st_summary["force_relative_change"] = max_force_error;
  bool flagged = false;
  for (size_t j = 0; j < c.layers.size(); ++j) {
    nlohmann::json l;
    l["max_dcfs_Pa"] = max_dcfs[j];
    l["threshold_crossed"] = first_cross[j] >= 0;
    l["crossing_time_s"] = first_cross[j] >= 0 ? nlohmann::json(first_cross[j]) : nlohmann::json(nullptr);
    flagged = flagged || first_cross[j] >= 0;
    st_summary["layers"][c.layers[j].name] = l;
  }
  st_summary["reactivation_flagged"] = flagged;
  return stress;
}

// forecast.h5 (series, profiles, stress transfer).
void write_forecast_files(const Field& f, const std::filesystem::path& out, const DepletionRun& d, const porelab::SeriesWriter* stress) {
  porelab::h5::File h5 = porelab::h5::File::create(out / "forecast.h5");
  h5.set_attribute("field_text", f.text);
  h5.set_attribute("version", std::string(PORELAB_VERSION));
  if (const porelab::SeriesWriter* series = d.series.get()) {
    porelab::h5::Group sg = h5.create_group("series");
    series->write_h5(sg);
    porelab::h5::Group pg = h5.create_group("profiles");
    const auto& centre = d.model->setup().grid.centre;
    pg.write("position_m", centre).set_attribute("unit", std::string("m"));
    auto write2d = [&](const std::string& name, const std::vector<std::vector<double>>& rows, const char* unit) {
      std::vector<double> flat;
      for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
      pg.write(name, flat, rows.size(), centre.size()).set_attribute("unit", std::string(unit));
    };
    write2d("pressure_Pa", d.prof_p, "Pa");
    write2d("effective_stress_Pa", d.prof_s, "Pa");
    write2d("max_effective_stress_Pa", d.prof_smax, "Pa");
    write2d("porosity", d.prof_phi, "1");
    write2d("k_over_k0", d.prof_k, "1");
    write2d("compaction_m", d.prof_dh, "m");
  }
  if (stress) {
    porelab::h5::Group tg = h5.create_group("stress_transfer");
    stress->write_h5(tg);
  }
  h5.close();
}

// The depletion part of summary.json.
void summarise_depletion(const Field& f, const DepletionRun& d, nlohmann::json& summary) {
  const porelab::SeriesWriter& series = *d.series;
  const DepletionSetup& s = d.model->setup();
  const SolveResult& solve = d.solve;
  auto last = [&](const char* c) { return series.column(c).back(); };
  summary["geometry"] = s.grid.geometry == Geometry::linear ? "linear" : "radial";
  summary["cells"] = s.grid.cells;
  summary["rock"] = s.rock.description();
  summary["initial_pressure_Pa"] = s.initial_pressure_Pa;
  summary["vertical_stress_Pa"] = s.vertical_stress_Pa;
  summary["initial_effective_stress_Pa"] = s.rock.initial_effective_stress();
  summary["initial_porosity_1"] = s.rock.porosity(s.rock.initial_effective_stress());
  summary["initial_permeability_m2"] = s.rock.permeability(s.rock.initial_effective_stress());
  summary["final_time_s"] = last("time_s");
  summary["cumulative_kg"] = last("cumulative_kg");
  summary["cumulative_m3"] = last("cumulative_m3");
  summary["final_rate_m3_per_s"] = last("rate_m3_per_s");
  summary["final_bhp_Pa"] = last("bhp_Pa");
  summary["final_mean_pressure_Pa"] = last("mean_pressure_Pa");
  summary["final_k_over_k0_well"] = last("k_over_k0_well_1");
  summary["final_k_over_k0_mean"] = last("k_over_k0_mean_1");
  summary["final_porosity_mean"] = last("porosity_mean_1");
  summary["final_compaction_mean_m"] = last("compaction_mean_m");
  summary["final_compaction_max_m"] = last("compaction_max_m");
  if (f.subsidence) summary["final_subsidence_m"] = last("subsidence_m");
  summary["switch_to_pressure_limit_s"] = d.switch_time >= 0 ? nlohmann::json(d.switch_time) : nlohmann::json(nullptr);
  summary["pressure_limit_switches_s"] = d.switch_times;  // every period's switch to its limit
  summary["mass_balance_relative_error"] = d.max_mass_error;
  summary["outputs"] = series.rows();
  summary["cvode"] = {{"steps", solve.stats.steps},           {"rhs_evals", solve.stats.rhs_evals},
                      {"newton_iters", solve.stats.newton_iters}, {"newton_conv_fails", solve.stats.newton_conv_fails},
                      {"jac_evals", solve.stats.jac_evals},     {"jac_rhs_evals", solve.stats.jac_rhs_evals},
                      {"error_test_fails", solve.stats.error_test_fails}, {"rtol", f.solver.rtol},
                      {"jacobian", f.solver.jacobian == SolveOptions::Jacobian::analytic              ? "analytic (banded)"
                                   : f.solver.jacobian == SolveOptions::Jacobian::difference_quotient ? "difference quotient (banded)"
                                                                                                       : "difference quotient (dense)"}};
  summary["solver_wall_s"] = solve.wall_s;
}

}  // namespace

nlohmann::json run_forecast(const Field& f, const std::filesystem::path& out, bool quiet, bool overwrite) {
  const porelab::OutputDir claim(out, {"forecast.csv", "forecast.h5", "profiles.csv", "stress_transfer.csv", "summary.json", "rocktab.inc"}, overwrite);
  porelab::write_file_atomic(out / "summary.json", nlohmann::json{{"status", "running"}, {"field", f.path}}.dump(2) + "\n");
  nlohmann::json summary;
  summary["field"] = f.path;
  summary["title"] = f.title;
  summary["version"] = PORELAB_VERSION;
  summary["status"] = "ok";
  const std::vector<double> times = f.output_times();
  const porelab::InterruptGuard interrupt_guard;
  const auto start = std::chrono::steady_clock::now();

  DepletionRun depletion;
  if (f.depletion) run_depletion(f, out, quiet, times, depletion);
  std::unique_ptr<porelab::SeriesWriter> stress;
  if (f.stress_transfer) {
    nlohmann::json st_summary;
    stress = run_stress_transfer(f, out, times, st_summary);
    summary["stress_transfer"] = st_summary;
  }

  // HDF5, ROCKTAB and summary: written whether or not the run finished.
  write_forecast_files(f, out, depletion, stress.get());
  if (f.export_rocktab && f.depletion)
    upscale::write_rocktab(*f.rock_table, f.depletion->vertical_stress_Pa, f.depletion->biot,
                           f.depletion->rock.initial_effective_stress(), out / "rocktab.inc");
  if (depletion.series && depletion.series->rows() > 0) summarise_depletion(f, depletion, summary);
  summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string& error = depletion.error;
  if (!error.empty()) {
    summary["status"] = depletion.interrupted ? "interrupted" : "failed";
    summary["error"] = error;
  }
  porelab::write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
  if (depletion.interrupted) throw RunInterrupted(error);
  if (!error.empty()) throw SolverError(error);
  return summary;
}

}  // namespace reservoir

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
  double switch_time = -1, max_mass_error = 0, mass_scale = 0, max_tracer_error = 0;
  std::vector<double> switch_times;
  // the column's drivers at each output (t = 0 first): its cell's effective stress change, pore
  // pressure change and lambda
  struct Drivers {
    double time_s, dsigma_v_Pa, dp_Pa, sigma_v_Pa, lambda;
  };
  std::vector<Drivers> column;
  std::vector<std::vector<double>> prof_c, prof_lambda, prof_branch, prof_exposure, prof_e_ratio, prof_dh_diss, prof_strength;
  std::string error;
  bool interrupted = false;
};

void run_depletion(const Field& f, const std::filesystem::path& out, bool quiet, const std::vector<double>& times, DepletionRun& r) {
  std::optional<Depletion>& model = r.model;
  model.emplace(*f.depletion);
  const DepletionSetup& s = model->setup();
  std::vector<std::string> series_cols{"time_s", "time_yr", "well_rate_kg_per_s", "rate_m3_per_s", "bhp_Pa", "on_pressure_limit_1",
                                       "cumulative_kg", "cumulative_m3", "influx_kg", "stored_change_kg", "mean_pressure_Pa", "depletion_Pa",
                                       "well_cell_pressure_Pa", "k_over_k0_well_1", "k_over_k0_mean_1", "porosity_well_1", "porosity_mean_1",
                                       "compaction_mean_m", "compaction_max_m", "subsidence_m"};
  std::vector<std::string> profile_cols{"time_s", "cell_1", "position_m", "pressure_Pa", "effective_stress_Pa",
                                        "max_effective_stress_Pa", "unloading_branch_1", "porosity_1", "k_over_k0_1", "compaction_m"};
  const bool transport = s.transport, dissolution = f.dissolution.has_value();
  if (transport) {
    series_cols.insert(series_cols.end(), {"front_position_m", "tracer_injected_kg", "tracer_in_place_kg"});
    profile_cols.insert(profile_cols.end(), {"concentration_1", "exposure_s"});
  }
  if (dissolution) {
    series_cols.insert(series_cols.end(), {"lambda_well_1", "dissolution_compaction_mean_m"});
    profile_cols.insert(profile_cols.end(), {"lambda_1", "youngs_over_initial_1", "dissolution_compaction_m"});
    if (f.dissolution->table.strength) profile_cols.push_back("strength_over_initial_1");
  }
  r.series = std::make_unique<porelab::SeriesWriter>(out / "forecast.csv", series_cols, std::nullopt, /*keep=*/true);
  porelab::SeriesWriter profiles(out / "profiles.csv", profile_cols);
  // Dissolution per cell from its exposure: lambda, E/E(lambda_0), compaction strain added.
  auto lambda_of = [&](double exposure) { return f.dissolution->law(exposure); };
  auto dissolution_strain = [&](double lambda) {
    const auto& e = f.dissolution->strain;
    if (!e) return 0.0;
    const double e0 = (*e)(f.dissolution->law.initial);
    return ((*e)(lambda) - e0) / (1 - e0);
  };
  const Grid& g = s.grid;
  const double vt = g.total_volume();
  auto& series = r.series;
  auto& max_mass_error = r.max_mass_error;
  auto& prof_p = r.prof_p;
  auto& prof_s = r.prof_s;
  auto& prof_phi = r.prof_phi;
  auto& prof_k = r.prof_k;
  auto& prof_dh = r.prof_dh;
  std::vector<double> profile_row;
  auto report = [&](const Snapshot& snap) {
    Snapshot o = snap;
    std::vector<double> lambda, e_ratio, dh_diss;
    double dh_diss_mean = 0;
    if (dissolution) {
      const WeakeningTable& w = f.dissolution->table;
      const double e0 = (*w.youngs)(f.dissolution->law.initial);
      o.compaction_mean_m = o.compaction_max_m = 0;
      for (size_t i = 0; i < o.compaction_m.size(); ++i) {
        lambda.push_back(lambda_of(o.exposure_s[i]));
        e_ratio.push_back((*w.youngs)(lambda.back()) / e0);
        dh_diss.push_back(g.thickness * dissolution_strain(lambda.back()));
        o.compaction_m[i] += dh_diss.back();
        dh_diss_mean += dh_diss.back() * g.volume[i] / vt;
        o.compaction_mean_m += o.compaction_m[i] * g.volume[i] / vt;
        o.compaction_max_m = std::max(o.compaction_max_m, o.compaction_m[i]);
      }
      r.prof_lambda.push_back(lambda);
      r.prof_e_ratio.push_back(e_ratio);
      r.prof_dh_diss.push_back(dh_diss);
      if (const auto& st = f.dissolution->table.strength) {
        std::vector<double> ratio(lambda.size());
        const double s0 = (*st)(f.dissolution->law.initial);
        for (size_t i = 0; i < lambda.size(); ++i) ratio[i] = (*st)(lambda[i]) / s0;
        r.prof_strength.push_back(std::move(ratio));
      }
    }
    if (transport) {
      r.prof_c.push_back(o.concentration);
      r.prof_exposure.push_back(o.exposure_s);
    }
    r.prof_branch.push_back(o.unloading_branch);
    if (f.stress_transfer && f.stress_transfer->coupled) {
      const size_t c = f.stress_transfer->cell;
      const StressTransferConfig& st = *f.stress_transfer;
      const double lam = st.lambda_from_dissolution ? lambda_of(o.exposure_s[c]) : st.lambda(o.time_s);
      r.column.push_back({o.time_s, o.effective_stress_Pa[c] - s.rock.initial_effective_stress(), o.pressure_Pa[c] - s.initial_pressure_Pa,
                          o.effective_stress_Pa[c], lam});
    }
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
    std::vector<double> row{o.time_s, o.time_s / (365.25 * 86400), o.well_rate_kg_per_s, rate_m3, o.bhp_Pa, o.on_pressure_limit ? 1.0 : 0.0,
                            o.produced_kg, o.produced_kg / s.fluid.reference_density, o.influx_kg, o.stored_change_kg, o.mean_pressure_Pa,
                            s.initial_pressure_Pa - o.mean_pressure_Pa,
                            o.pressure_Pa[0], o.k_over_k0[0], kmean, o.porosity[0], phimean, o.compaction_mean_m, o.compaction_max_m, subs};
    if (transport) {
      const double injected = o.tracer_influx_kg - o.tracer_produced_kg;
      row.insert(row.end(), {o.front_position_m, injected, o.tracer_stored_kg});
      if (std::abs(injected) > 0) r.max_tracer_error = std::max(r.max_tracer_error, std::abs(o.tracer_stored_kg - injected) / std::abs(injected));
    }
    if (dissolution) row.insert(row.end(), {lambda[0], dh_diss_mean});
    series->row(row);
    // relative to the largest mass moved so far (net production passes 0 when a well injects back)
    r.mass_scale = std::max({r.mass_scale, std::abs(o.produced_kg), std::abs(o.influx_kg)});
    if (r.mass_scale > 0)
      max_mass_error = std::max(max_mass_error, std::abs(o.produced_kg - o.influx_kg - o.stored_change_kg) / r.mass_scale);
    // profiles.csv at every profile_every-th output (forecast.h5 has them all)
    const long k = series->rows() - 1;  // this output's index, t = 0 being 0
    const bool text_profile = k % f.profile_every == 0 || o.time_s >= times.back();
    std::vector<double>& prow = profile_row;  // reused: one row per cell
    for (size_t i = 0; text_profile && i < o.pressure_Pa.size(); ++i) {
      prow.assign({o.time_s, static_cast<double>(i), g.centre[i], o.pressure_Pa[i], o.effective_stress_Pa[i], o.max_effective_stress_Pa[i],
                   o.unloading_branch[i], o.porosity[i], o.k_over_k0[i], o.compaction_m[i]});
      if (transport) prow.insert(prow.end(), {o.concentration[i], o.exposure_s[i]});
      if (dissolution) {
        prow.insert(prow.end(), {lambda[i], e_ratio[i], dh_diss[i]});
        if (f.dissolution->table.strength) prow.push_back(r.prof_strength.back()[i]);
      }
      profiles.row(prow, /*flush=*/false);
    }
    if (text_profile) profiles.flush();  // one output time at once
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

// Stress transfer on the output times (and t = 0): stress_transfer.csv and its summary.  Coupled to
// the depletion model, the column is driven at each output by its cell's pressure and effective
// stress (the uniaxial-strain path) and lambda, and also by each cause alone: dCFS from the pressure
// change at lambda_0 (`_dcfs_pressure_Pa`), from dissolution at the initial pressure
// (`_dcfs_dissolution_Pa`) and from both (`_dcfs_Pa`).
std::unique_ptr<porelab::SeriesWriter> run_stress_transfer(const Field& f, const std::filesystem::path& out, const std::vector<double>& times,
                                                           const DepletionRun& d, nlohmann::json& st_summary) {
  std::unique_ptr<porelab::SeriesWriter> stress;
  const StressTransferConfig& c = *f.stress_transfer;
  const StressTransfer column(c.layers, c.table, c.lambda.initial, c.friction);
  std::vector<std::string> cols{"time_s", "lambda_1", "strain_increment_1", "force_N_per_m"};
  if (c.coupled) cols.insert(cols.end(), {"pressure_change_Pa", "dsigma_v_Pa", "dsigma_h_path_Pa"});
  std::vector<std::string> mechanisms{""};
  if (c.coupled) mechanisms = {"", "_pressure", "_dissolution"};
  for (const Layer& l : c.layers) {
    for (const char* q : {"_sigma_h_Pa", "_dsigma_h_Pa"}) cols.push_back(l.name + q);
    for (const auto& m : mechanisms) cols.push_back(l.name + "_dcfs" + m + "_Pa");
  }
  stress = std::make_unique<porelab::SeriesWriter>(out / "stress_transfer.csv", cols, std::nullopt, /*keep=*/true);
  const size_t nm = mechanisms.size();
  std::vector<std::vector<double>> first_cross(nm, std::vector<double>(c.layers.size(), -1)),
      max_dcfs(nm, std::vector<double>(c.layers.size(), -1e300));
  // the drivers at each time
  std::vector<DepletionRun::Drivers> drivers = d.column;
  if (!c.coupled) {
    drivers.push_back({0.0, 0, 0, 0, c.lambda(0.0)});
    for (double t : times) drivers.push_back({t, 0, 0, 0, c.lambda(t)});
  }
  const double biot = f.depletion ? f.depletion->biot : 1.0;
  const Layer* reservoir = nullptr;
  for (const Layer& l : c.layers)
    if (l.weakens) reservoir = &l;
  double max_force_error = 0;
  for (const auto& dr : drivers) {
    ColumnDrivers both{dr.lambda};
    if (c.coupled) {
      // the uniaxial-strain path of the reservoir's horizontal effective stress
      const double s_i = f.depletion->rock.initial_effective_stress();
      const double path = c.k0_ratio ? (*c.k0_ratio)(dr.sigma_v_Pa) * dr.sigma_v_Pa - (*c.k0_ratio)(s_i) * s_i
                                     : reservoir->poisson / (1 - reservoir->poisson) * dr.dsigma_v_Pa;
      both = {dr.lambda, dr.dsigma_v_Pa, path, dr.dp_Pa, biot};
    }
    const ColumnState cs = column.at(both);
    std::vector<const ColumnState*> states{&cs};
    ColumnState pressure_only, dissolution_only;
    if (c.coupled) {
      ColumnDrivers p = both;
      p.lambda = column.lambda0();
      pressure_only = column.at(p);
      dissolution_only = column.at(ColumnDrivers{dr.lambda});
      states = {&cs, &pressure_only, &dissolution_only};
    }
    std::vector<double> row{dr.time_s, cs.lambda, cs.strain_increment, cs.force_N_per_m};
    if (c.coupled) row.insert(row.end(), {dr.dp_Pa, both.dsigma_v_Pa, both.dsigma_h_path_Pa});
    for (size_t j = 0; j < c.layers.size(); ++j) {
      row.insert(row.end(), {cs.sigma_h_Pa[j], cs.dsigma_h_Pa[j]});
      for (size_t m = 0; m < nm; ++m) {
        const double v = states[m]->dcfs_Pa[j];
        row.push_back(v);
        max_dcfs[m][j] = std::max(max_dcfs[m][j], v);
        if (v >= c.threshold_Pa && first_cross[m][j] < 0) first_cross[m][j] = dr.time_s;
      }
    }
    for (const ColumnState* st : states)
      max_force_error = std::max(max_force_error, std::abs(st->force_N_per_m - column.initial_force()) / column.initial_force());
    stress->row(row);
  }
  st_summary["friction"] = c.friction;
  st_summary["threshold_Pa"] = c.threshold_Pa;
  st_summary["table"] = c.table_source;
  st_summary["force_relative_change"] = max_force_error;
  st_summary["coupled"] = c.coupled;
  if (c.coupled) {
    st_summary["cell"] = c.cell;
    st_summary["k0"] = c.k0_ratio ? "table k0_ratio" : "poroelastic nu/(1 - nu)";
    st_summary["lambda"] = c.lambda_from_dissolution ? "exposure-driven ([dissolution])" : "prescribed ([stress_transfer.lambda])";
  }
  bool flagged = false;
  for (size_t j = 0; j < c.layers.size(); ++j) {
    nlohmann::json l;
    for (size_t m = 0; m < nm; ++m) {
      const std::string tag = m == 0 ? "" : mechanisms[m];
      l["max_dcfs" + tag + "_Pa"] = max_dcfs[m][j];
      l["crossing_time" + tag + "_s"] = first_cross[m][j] >= 0 ? nlohmann::json(first_cross[m][j]) : nlohmann::json(nullptr);
    }
    l["threshold_crossed"] = first_cross[0][j] >= 0;
    flagged = flagged || first_cross[0][j] >= 0;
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
    if (!d.prof_c.empty()) write2d("concentration", d.prof_c, "1");
    if (!d.prof_lambda.empty()) write2d("lambda", d.prof_lambda, "1");
    write2d("unloading_branch", d.prof_branch, "1");
    if (!d.prof_exposure.empty()) write2d("exposure_s", d.prof_exposure, "s");
    if (!d.prof_e_ratio.empty()) write2d("youngs_over_initial", d.prof_e_ratio, "1");
    if (!d.prof_dh_diss.empty()) write2d("dissolution_compaction_m", d.prof_dh_diss, "m");
    if (!d.prof_strength.empty()) write2d("strength_over_initial", d.prof_strength, "1");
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
  if (s.transport) {
    summary["tracer_balance_relative_error"] = d.max_tracer_error;
    summary["final_front_position_m"] = last("front_position_m");
    summary["tracer_injected_kg"] = last("tracer_injected_kg");
  }
  if (f.dissolution) {
    summary["final_lambda_well"] = last("lambda_well_1");
    summary["final_dissolution_compaction_mean_m"] = last("dissolution_compaction_mean_m");
  }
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
    stress = run_stress_transfer(f, out, times, depletion, st_summary);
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

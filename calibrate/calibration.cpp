#include "calibration.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <random>
#include <sstream>
#include <tuple>

#include "gauss_newton.h"
#include "minimize.h"
#include "objective.h"
#include "porelab/interrupt.h"
#include "porelab/output_dir.h"
#include "porelab/series.h"
#include "porelab/types.h"
#include "run_store.h"
#include "sweep/scene_run.h"

namespace calibrate {

namespace fs = std::filesystem;
using nlohmann::json;
using porelab::Error;

namespace {

struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One point's outcome: the residuals and misfits of every test it ran.
struct Evaluation {
  std::vector<double> x;  // SI
  double objective = 0;
  std::vector<double> residuals;
  std::vector<TestMisfit> tests;  // per test of the calibration (empty for the ones not run)
  std::vector<fs::path> dirs;     // per test: the run directory (empty when not run)
  bool failed = false;
  std::string failure;
  long new_runs = 0, failed_runs = 0;
  double corrected = NAN;  // space mapping: the objective of the residuals plus the correction
};

// What a set of distinct lab runs cost: how many, their own wall times summed (what they took when
// they were made, also when this invocation took them from the store), their particle-steps.
struct RunCost {
  long runs = 0;
  double wall_s = 0, particle_steps = 0;
  RunCost& operator+=(const RunCost& o) {
    runs += o.runs;
    wall_s += o.wall_s;
    particle_steps += o.particle_steps;
    return *this;
  }
};

json cost_json(const RunCost& r) { return {{"distinct_runs", r.runs}, {"run_wall_s", r.wall_s}, {"particle_steps", r.particle_steps}}; }

class Calibrator {
 public:
  Calibrator(const CalibrationFile& c, const RunCalibrationOptions& o, RunStore& store)
      : c_(c), o_(o), store_(store) {
    std::vector<std::string> cols{"evaluation_1", "level_1", "start_1", "phase_1"};
    for (const auto& p : c_.parameters) cols.push_back(p.column);
    cols.insert(cols.end(), {"objective_1", "new_runs_1", "failed_runs_1", "wall_s"});
    for (size_t n = 0; n < c_.targets.size(); ++n) cols.push_back(fmt::format("target_{}_{}", n + 1, c_.targets[n].quantity));
    for (size_t n = 0; n < c_.curves.size(); ++n) cols.push_back(fmt::format("curve_{}_rms_1", n + 1));
    trajectory_ = std::make_unique<porelab::SeriesWriter>(o_.out / "trajectory.csv", cols);
  }

  // Runs the tests (fit ones, or the predict ones) of each point at a level, all at once.
  // `correction` (space mapping): added to each point's residuals for Evaluation::corrected.
  std::vector<Evaluation> evaluate(size_t level, const std::vector<std::vector<double>>& xs, int phase, long start, bool predict = false,
                                   const std::vector<double>* correction = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<SceneRequest> requests;
    std::vector<std::pair<size_t, size_t>> which;  // (point, test)
    for (size_t n = 0; n < xs.size(); ++n)
      for (size_t k = 0; k < c_.tests.size(); ++k) {
        if (c_.tests[k].predict != predict) continue;
        const auto known = last_wall_.find({level, k});  // the test's last run time at this level
        requests.push_back({c_.scene_text(k, level, xs[n]), c_.scene_path(k, level), known == last_wall_.end() ? 0.0 : known->second});
        which.emplace_back(n, k);
      }
    const std::vector<StoredRun> runs = store_.run(requests, stop_);
    if (porelab::interrupt_requested()) throw Interrupted("interrupted");
    std::vector<Evaluation> out(xs.size());
    for (size_t n = 0; n < xs.size(); ++n) {
      out[n].x = xs[n];
      out[n].tests.resize(c_.tests.size());
      out[n].dirs.resize(c_.tests.size());
    }
    for (size_t r = 0; r < runs.size(); ++r) {
      Evaluation& e = out[which[r].first];
      const size_t k = which[r].second;
      e.new_runs += !runs[r].cached;
      e.dirs[k] = runs[r].dir;
      if (runs[r].status == "interrupted") throw Interrupted("interrupted");
      if (runs[r].status != "completed") {
        e.failed = true;
        ++e.failed_runs;
        if (e.failure.empty()) e.failure = fmt::format("test '{}': {} ({})", c_.tests[k].name, runs[r].message, runs[r].dir.string());
        continue;
      }
      e.tests[k] = test_misfit(c_, k, runs[r].dir);
      if (e.tests[k].run_wall_s > 0) last_wall_[{level, k}] = e.tests[k].run_wall_s;
      if (level_runs_[level].emplace(runs[r].sha256).second) {
        level_cost_[level].wall_s += e.tests[k].run_wall_s;
        level_cost_[level].particle_steps += e.tests[k].run_particle_steps;
      }
    }
    const double wall = seconds_since(t0) / static_cast<double>(std::max<size_t>(1, xs.size()));
    for (Evaluation& e : out) {
      if (!e.failed)
        for (size_t k = 0; k < c_.tests.size(); ++k)
          if (c_.tests[k].predict == predict) e.residuals.insert(e.residuals.end(), e.tests[k].residuals.begin(), e.tests[k].residuals.end());
      e.objective = 0;
      for (double r : e.residuals) e.objective += r * r;
      if (e.failed) e.objective = kFailedObjective;
      if (correction && !e.failed) {
        e.corrected = 0;
        for (size_t i = 0; i < e.residuals.size(); ++i) e.corrected += (e.residuals[i] + (*correction)[i]) * (e.residuals[i] + (*correction)[i]);
      }
      record(level, start, phase, e, wall);
    }
    return out;
  }

  void record(size_t level, long start, int phase, const Evaluation& e, double wall) {
    ++evaluations_;
    std::vector<double> row{static_cast<double>(evaluations_), static_cast<double>(level), static_cast<double>(start), static_cast<double>(phase)};
    row.insert(row.end(), e.x.begin(), e.x.end());
    row.insert(row.end(), {e.objective, static_cast<double>(e.new_runs), static_cast<double>(e.failed_runs), wall});
    // each target's simulated value and each curve's misfit, NaN where not run
    std::vector<size_t> seen(c_.tests.size(), 0);
    std::vector<double> target_values(c_.targets.size(), NAN), curve_values(c_.curves.size(), NAN);
    for (size_t n = 0; n < c_.targets.size(); ++n) {
      const TestMisfit& m = e.tests[c_.targets[n].test];
      const size_t at = seen[c_.targets[n].test]++;
      if (at < m.simulated.size()) target_values[n] = m.simulated[at];
    }
    for (size_t n = 0; n < c_.curves.size(); ++n) {
      const TestMisfit& m = e.tests[c_.curves[n].test];
      const size_t at = seen[c_.curves[n].test]++;
      if (at < m.misfit.size()) curve_values[n] = m.misfit[at];
    }
    row.insert(row.end(), target_values.begin(), target_values.end());
    row.insert(row.end(), curve_values.begin(), curve_values.end());
    trajectory_->row(row);
    if (o_.progress)
      fmt::print(stderr, "calibrate: {} evaluation {} ({}): objective {:.6g}{}{}, {} new run(s)\n", c_.level_name(level), evaluations_,
                 phase == 0 ? "search" : phase == 1 ? "Jacobian" : phase == 2 ? "prediction" : "surrogate", e.objective,
                 std::isnan(e.corrected) ? "" : fmt::format(" (corrected {:.6g})", e.corrected), e.failed ? " (a run failed)" : "", e.new_runs);
  }

  long evaluations() const { return evaluations_; }
  // per level: what the distinct lab runs since the last call cost
  std::map<size_t, RunCost> take_level_runs() {
    std::map<size_t, RunCost> r;
    for (const auto& [level, runs] : level_runs_) {
      r[level] = level_cost_[level];
      r[level].runs = static_cast<long>(runs.size());
    }
    level_runs_.clear();
    level_cost_.clear();
    return r;
  }

 private:
  std::map<size_t, std::set<std::string>> level_runs_;
  std::map<std::pair<size_t, size_t>, double> last_wall_;  // (level, test): the wall time of its last run
  std::map<size_t, RunCost> level_cost_;
  const CalibrationFile& c_;
  const RunCalibrationOptions& o_;
  RunStore& store_;
  std::unique_ptr<porelab::SeriesWriter> trajectory_;
  std::atomic<bool> stop_{false};
  long evaluations_ = 0;
};

// A Latin hypercube of n points in [0, 1]^p (seeded), centred in its cells.
std::vector<std::vector<double>> latin_hypercube(size_t n, size_t p, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> pts(n, std::vector<double>(p));
  for (size_t j = 0; j < p; ++j) {
    std::vector<size_t> perm(n);
    for (size_t i = 0; i < n; ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    for (size_t i = 0; i < n; ++i) pts[i][j] = (static_cast<double>(perm[i]) + 0.5) / static_cast<double>(n);
  }
  return pts;
}

struct LevelResult {
  std::string name, method = "local";  // local | space_mapping
  std::vector<double> best_x;
  double best = HUGE_VAL;
  long evaluations = 0, runs = 0;
  double wall_s = 0;
  RunCost cost;                 // the distinct runs at this level
  long own_evaluations = 0;     // space mapping: the evaluations at this level
  RunCost surrogate;            // space mapping: the distinct coarse runs
  std::vector<std::string> status;  // per start
};

json x_json(const CalibrationFile& c, const std::vector<double>& x) {
  json j = json::object();
  for (size_t k = 0; k < c.parameters.size(); ++k) j[c.parameters[k].key] = x[k];
  return j;
}

// The fit (or prediction) of each target and curve at one evaluation.
json fit_table(const CalibrationFile& c, const Evaluation& e, bool predict) {
  json rows = json::array();
  std::vector<size_t> seen(c.tests.size(), 0);
  auto add = [&](size_t test, const std::string& what, size_t line, const std::string& source) {
    if (c.tests[test].predict != predict) {
      ++seen[test];
      return;
    }
    const TestMisfit& m = e.tests[test];
    const size_t at = seen[test]++;
    json r{{"test", c.tests[test].name}, {"quantity", what}, {"line", line}, {"source", source}};
    if (at < m.simulated.size()) {
      r["simulated"] = m.simulated[at];
      r["data"] = m.data[at];
      r["misfit"] = m.misfit[at];
    } else {
      r["simulated"] = nullptr;
    }
    rows.push_back(r);
  };
  for (const auto& g : c.targets) add(g.test, g.quantity, g.line, g.source);
  for (const auto& cv : c.curves) add(cv.test, "curve " + cv.lab_y, cv.line, cv.source);
  return rows;
}

// Sensitivities, covariance and intervals from central differences around the optimum.
json jacobian_report(const CalibrationFile& c, const Evaluation& best, const std::vector<Evaluation>& plus, const std::vector<Evaluation>& minus,
                     const std::vector<double>& step, std::vector<std::string>& flags) {
  const size_t p = c.parameters.size(), m = best.residuals.size();
  json j;
  for (const auto* set : {&plus, &minus})
    for (const auto& e : *set)
      if (e.failed) {
        j["error"] = "a run of the Jacobian failed: " + e.failure;
        flags.push_back("no intervals: " + j["error"].get<std::string>());
        return j;
      }
  Eigen::MatrixXd J(m, p);
  for (size_t k = 0; k < p; ++k)
    for (size_t i = 0; i < m; ++i) J(static_cast<long>(i), static_cast<long>(k)) = (plus[k].residuals[i] - minus[k].residuals[i]) / step[k];
  // normalised sensitivities of every simulated quantity: d ln s / d ln theta
  json sens = json::array();
  std::vector<size_t> seen(c.tests.size(), 0);
  auto add = [&](size_t test, const std::string& what) {
    if (c.tests[test].predict) return;
    const size_t at = seen[test]++;
    json row{{"test", c.tests[test].name}, {"quantity", what}};
    for (size_t k = 0; k < p; ++k) {
      const double s0 = best.tests[test].simulated[at];
      const double ds = (plus[k].tests[test].simulated[at] - minus[k].tests[test].simulated[at]) / step[k];
      row[c.parameters[k].key] = s0 != 0 ? ds * best.x[k] / s0 : NAN;
    }
    sens.push_back(row);
  };
  for (const auto& g : c.targets) add(g.test, g.quantity);
  for (const auto& cv : c.curves) add(cv.test, "curve " + cv.lab_y + " (mean)");
  j["sensitivity"] = sens;
  j["step_SI"] = step;
  Eigen::VectorXd theta(static_cast<long>(p)), range(static_cast<long>(p));
  for (size_t k = 0; k < p; ++k) {
    theta(static_cast<long>(k)) = best.x[k];
    range(static_cast<long>(k)) = c.parameters[k].upper - c.parameters[k].lower;
  }
  const GaussNewton gn = gauss_newton(J, theta, range, Eigen::Map<const Eigen::VectorXd>(best.residuals.data(), static_cast<long>(m)));
  j["jtj_condition"] = gn.condition;
  if (gn.singular) {
    std::string combos;
    for (size_t f = 0; f < gn.free.size(); ++f) {
      std::string combo;
      for (size_t k = 0; k < p; ++k) combo += fmt::format("{}{:+.3f} {}", k ? " " : "", gn.free[f](static_cast<long>(k)), c.parameters[k].key);
      combos += (f ? "; " : "") + combo;
    }
    j["error"] = fmt::format("J^T J is singular: the data ({} residuals) fix {} of the {} parameter directions; free: {}", m, p - gn.free.size(), p, combos);
    flags.push_back("no intervals: " + j["error"].get<std::string>());
    return j;
  }
  const Eigen::MatrixXd& C = gn.covariance;
  json params = json::array();
  for (size_t k = 0; k < p; ++k) {
    const Parameter& pa = c.parameters[k];
    const double x = best.x[k], sd = std::sqrt(C(static_cast<long>(k), static_cast<long>(k)));
    double lo, hi;
    if (pa.log && x > 0) {  // symmetric in ln theta
      lo = x * std::exp(-1.96 * sd / x);
      hi = x * std::exp(1.96 * sd / x);
    } else {
      lo = x - 1.96 * sd;
      hi = x + 1.96 * sd;
    }
    const double step = gn.step(static_cast<long>(k));
    params.push_back({{"key", pa.key}, {"value", x}, {"std", sd}, {"lower_95", lo}, {"upper_95", hi}, {"relative_std", x != 0 ? sd / std::abs(x) : NAN},
                      {"gauss_newton_step", step}});
    // the linearised misfit's minimum lies farther than the uncertainty: the search stopped short
    // (or the misfit is rough at the Jacobian's step)
    if (std::abs(step) > 1.96 * sd)
      flags.push_back(fmt::format("a Gauss-Newton step from the optimum moves {} by {:+.3g} ({:+.1f}%), more than its 95% half-interval: the search "
                                  "may have stopped short of the minimum",
                                  pa.key, step, x != 0 ? 100 * step / x : NAN));
  }
  j["parameters"] = params;
  json corr = json::array();
  for (size_t a = 0; a < p; ++a) {
    json row = json::array();
    for (size_t b = 0; b < p; ++b) {
      const double rho = C(static_cast<long>(a), static_cast<long>(b)) /
                         std::sqrt(C(static_cast<long>(a), static_cast<long>(a)) * C(static_cast<long>(b), static_cast<long>(b)));
      row.push_back(rho);
      if (b > a && std::abs(rho) > kFlagCorrelation)
        flags.push_back(fmt::format("{} and {} are correlated (rho = {:+.3f}): the data fix a combination of them better than each", c.parameters[a].key,
                                    c.parameters[b].key, rho));
    }
    corr.push_back(row);
  }
  j["correlation"] = corr;
  const double chi2 = best.objective;
  j["chi2"] = chi2;
  j["residuals"] = m;
  j["reduced_chi2"] = m > p ? json(chi2 / static_cast<double>(m - p)) : json(nullptr);
  return j;
}

// best.toml: the optimum as scene keys grouped by section.
std::string best_fragment(const CalibrationFile& c, const std::vector<double>& x, const json& jac, const json& report) {
  std::string s = fmt::format("# porelab calibrate: the optimum of '{}' ({}), objective {:.6g} after {} evaluations, {}\n", c.name, c.path.string(),
                              report["objective"].get<double>(), report["evaluations"].get<long>(), report["finished"].get<std::string>());
  s += "# fixed in the calibration:";
  for (const auto& f : c.fixed) s += fmt::format(" {} = {};", f.key, f.toml);
  s += c.fixed.empty() ? " nothing besides the scene\n" : "\n";
  std::map<std::string, std::vector<size_t>> by_section;
  std::vector<std::string> order;
  for (size_t k = 0; k < c.parameters.size(); ++k) {
    const std::string section = c.parameters[k].key.substr(0, c.parameters[k].key.find('.'));
    if (!by_section.count(section)) order.push_back(section);
    by_section[section].push_back(k);
  }
  for (const auto& section : order) {
    s += fmt::format("[{}]\n", section);
    for (size_t k : by_section[section]) {
      const Parameter& p = c.parameters[k];
      const std::string unit = p.unit == "1" ? "dimensionless" : p.unit;
      std::string note = fmt::format("# {} (bounds {:.4g} .. {:.4g})", unit, p.lower, p.upper);
      if (jac.contains("parameters"))
        note = fmt::format("# {}, 95%: {:.4g} .. {:.4g} (bounds {:.4g} .. {:.4g})", unit, jac["parameters"][k]["lower_95"].get<double>(),
                           jac["parameters"][k]["upper_95"].get<double>(), p.lower, p.upper);
      s += fmt::format("{} = {}    {}\n", p.key.substr(p.key.find('.') + 1), toml_number(x[k]), note);
    }
  }
  return s;
}

std::string percent(double v) { return std::isfinite(v) ? fmt::format("{:+.1f}%", 100 * v) : "—"; }

std::string report_markdown(const CalibrationFile& c, const json& r) {
  std::string s = fmt::format("# Calibration: {}\n\n{} ({}), {} evaluations, {} lab runs made here, status {}, {} .. {}; the optimum, "
                              "intervals and predictions are those of level {}\n\n",
                              c.name, c.path.string(), r["algorithm"].get<std::string>(), r["evaluations"].get<long>(), r["runs_made"].get<long>(),
                              r["status"].get<std::string>(), r["started"].get<std::string>(), r["finished"].get<std::string>(),
                              r["last_level"].get<std::string>());
  std::string given;  // the command-line options that change the search
  for (const char* k : {"from", "level", "max_evaluations", "initial_step"}) {
    const json& v = r["command_line"][k];
    if (v.is_null() || (v.is_string() && v.get<std::string>().empty())) continue;
    std::string name = k;
    std::replace(name.begin(), name.end(), '_', '-');
    given += fmt::format(" --{} {}", name, v.is_string() ? v.get<std::string>() : v.dump());
  }
  if (!given.empty()) s += "Command-line options:" + given + "\n\n";
  // a table header: the leading columns, then one per parameter
  auto header = [&](const std::vector<std::string>& lead) {
    std::string h = "|", rule = "|";
    for (const auto& l : lead) {
      h += " " + l + " |";
      rule += "---|";
    }
    for (const auto& p : c.parameters) {
      h += " " + p.key + " |";
      rule += "---|";
    }
    return h + "\n" + rule + "\n";
  };
  s += "## Levels\n\n" + header({"level", "evaluations", "lab runs", "made here", "lab-run time s", "particle-steps", "wall s here", "objective"});
  for (const auto& l : r["levels"]) {
    s += fmt::format("| {} | {} | {} | {} | {:.1f} | {:.3g} | {:.1f} | {} |", l["name"].get<std::string>(), l["evaluations"].get<long>(),
                     l["distinct_runs"].get<long>(), l["runs"].get<long>(), l["run_wall_s"].get<double>(), l.value("particle_steps", 0.0),
                     l["wall_s"].get<double>(),
                     l["objective"].is_number() ? fmt::format("{:.6g}", l["objective"].get<double>()) : "—");
    for (const auto& p : c.parameters) s += fmt::format(" {:.6g} |", l["optimum"][p.key].get<double>());
    s += "\n";
  }
  for (const auto& l : r["levels"])
    if (l.value("method", "local") == "space_mapping")
      s += fmt::format("\nLevel {} by space mapping: {} evaluations of its own ({} lab runs, {:.1f} s of lab-run time, {:.3g} particle-steps), {} "
                       "of the corrected coarse model ({} coarse lab runs, {:.1f} s, {:.3g} particle-steps); stopped: {}.\n",
                       l["name"].get<std::string>(), l["own_evaluations"].get<long>(), l["distinct_runs"].get<long>(), l["run_wall_s"].get<double>(),
                       l["particle_steps"].get<double>(), l["surrogate_evaluations"].get<long>(), l["surrogate_distinct_runs"].get<long>(),
                       l["surrogate_run_wall_s"].get<double>(), l["surrogate_particle_steps"].get<double>(), l["nlopt_status"].back().get<std::string>());
  if (const json& a = r["jacobian_and_prediction_runs"]; a.is_object())
    s += fmt::format("\nAfter the search, the Jacobian and the predictions: {} lab runs, {:.1f} s of lab-run time, {:.3g} particle-steps.\n",
                     a["distinct_runs"].get<long>(), a["run_wall_s"].get<double>(), a.value("particle_steps", 0.0));
  if (r.contains("level_differences") && !r["level_differences"].empty()) {
    s += "\nOptimum of each coarse level against the full one (relative difference):\n\n";
    for (const auto& d : r["level_differences"]) {
      s += fmt::format("- {}:", d["level"].get<std::string>());
      for (const auto& p : c.parameters) s += fmt::format(" {} {};", p.key, percent(d["relative"][p.key].get<double>()));
      s += "\n";
    }
  }
  s += "\n## Optimum\n\n| parameter | value | 95% interval | relative std | Gauss-Newton step |\n|---|---|---|---|---|\n";
  const json& jac = r["jacobian"];
  for (size_t k = 0; k < c.parameters.size(); ++k) {
    const double v = r["optimum"][c.parameters[k].key].get<double>();
    if (jac.contains("parameters")) {
      const json& q = jac["parameters"][k];
      s += fmt::format("| {} | {:.6g} {} | {:.4g} .. {:.4g} | {:.2g} | {:+.3g} |\n", c.parameters[k].key, v, c.parameters[k].unit, q["lower_95"].get<double>(),
                       q["upper_95"].get<double>(), q["relative_std"].get<double>(), q.value("gauss_newton_step", NAN));
    } else {
      s += fmt::format("| {} | {:.6g} {} | — | — | — |\n", c.parameters[k].key, v, c.parameters[k].unit);
    }
  }
  if (jac.contains("sensitivity")) {
    s += "\n## Normalised sensitivity d ln s / d ln θ at the optimum\n\n" + header({"test", "quantity"});
    for (const auto& row : jac["sensitivity"]) {
      s += fmt::format("| {} | {} |", row["test"].get<std::string>(), row["quantity"].get<std::string>());
      for (const auto& p : c.parameters) s += row[p.key].is_number() ? fmt::format(" {:+.3f} |", row[p.key].get<double>()) : " — |";
      s += "\n";
    }
  }
  auto table = [&](const char* title, const json& rows) {
    if (rows.empty()) return;
    s += fmt::format("\n## {}\n\n| test | quantity | simulated | data | misfit | data source |\n|---|---|---|---|---|---|\n", title);
    for (const auto& row : rows) {
      if (row["simulated"].is_null()) {
        s += fmt::format("| {} | {} | (not run) | | | {} |\n", row["test"].get<std::string>(), row["quantity"].get<std::string>(),
                         row["source"].get<std::string>());
        continue;
      }
      const bool curve = row["quantity"].get<std::string>().rfind("curve ", 0) == 0;
      s += fmt::format("| {} | {} | {:.6g} | {:.6g} | {}{} | {} |\n", row["test"].get<std::string>(), row["quantity"].get<std::string>(),
                       row["simulated"].get<double>(), row["data"].get<double>(), curve ? "RMS " : "",
                       curve ? fmt::format("{:.3f}", row["misfit"].get<double>()) : percent(row["misfit"].get<double>()), row["source"].get<std::string>());
    }
  };
  table("Fit at the optimum", r["fit"]);
  table("Blind prediction at the optimum (held-out tests)", r["prediction"]);
  if (!r["flags"].empty()) {
    s += "\n## Flags\n\n";
    for (const auto& f : r["flags"]) s += "- " + f.get<std::string>() + "\n";
  }
  return s;
}

}  // namespace

CalibrationOutcome run_calibration(const CalibrationFile& c, const RunCalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const porelab::InterruptGuard guard(true);
  RunCalibrationOptions o = options;
  // the levels run: from the coarsest (or --from's) to the full one (or --level's)
  std::string names;
  for (size_t l = 0; l < c.levels(); ++l) names += (l ? ", " : "") + c.level_name(l);
  auto level_index = [&](const std::string& option, const std::string& name) {
    for (size_t l = 0; l < c.levels(); ++l)
      if (c.level_name(l) == name) return l;
    throw Error(fmt::format("{} '{}': {} has no such level (levels: {})", option, name, c.path.string(), names));
  };
  const size_t last = o.level.empty() ? c.levels() - 1 : level_index("--level", o.level);
  const size_t first = o.from.empty() ? 0 : level_index("--from", o.from);
  if (first > last) throw Error(fmt::format("--from '{}' is finer than --level '{}' (levels, coarse to full: {})", o.from, o.level, names));
  const porelab::OutputDir claim(o.out, {}, false);  // the lock; what is there is judged here
  const bool ours = fs::exists(o.out / "report.json") || fs::exists(o.out / "trajectory.csv");
  if (!ours && !o.overwrite)
    for (const auto& entry : fs::directory_iterator(o.out)) {
      const std::string name = entry.path().filename().string();
      if (name != ".porelab.lock" && name != "runs")
        throw Error(fmt::format("output directory '{}' holds '{}' and no calibration report; give --overwrite to use it anyway, or choose another "
                                "--out",
                                o.out.string(), name));
    }
  const long jobs = o.jobs > 0 ? o.jobs : c.options.jobs;
  const long threads = o.threads >= 0 ? o.threads : c.options.threads;
  RunStore store(o.cache.empty() ? o.out / "runs" : o.cache, static_cast<int>(jobs), static_cast<int>(threads),
                 o.checkpoint_interval_s > 0 ? o.checkpoint_interval_s : upscale::sweep::kCheckpointInterval_s);
  json report;
  report["format"] = "porelab calibration report 1";
  report["name"] = c.name;
  report["calibration_path"] = c.path.string();
  report["calibration_text"] = c.text;
  report["porelab_version"] = PORELAB_VERSION;
  report["algorithm"] = c.options.algorithm;
  const long full_budget = o.max_evaluations > 0 ? o.max_evaluations : c.options.max_evaluations;
  const double full_step = o.initial_step > 0 ? o.initial_step : c.options.initial_step;
  report["command_line"] = {{"from", o.from}, {"level", o.level}, {"max_evaluations", o.max_evaluations > 0 ? json(o.max_evaluations) : json(nullptr)},
                            {"initial_step", o.initial_step > 0 ? json(o.initial_step) : json(nullptr)}};
  report["first_level"] = c.level_name(first);
  report["last_level"] = c.level_name(last);
  report["started"] = porelab::utc_now();
  report["run_store"] = store.dir().string();
  report["status"] = "running";
  porelab::write_file_atomic(o.out / "report.json", report.dump(1) + "\n");
  Calibrator cal(c, o, store);
  std::vector<LevelResult> levels;
  std::vector<std::string> flags;
  Evaluation best_eval;
  std::vector<double> x_best = c.starts();
  json jac = json::object();
  json prediction = json::array();
  std::map<size_t, fs::path> optimum_dirs;
  std::string status = "completed";
  std::function<void()> finish_level;  // closes the level being searched (also when it is cut short)
  try {
    for (size_t level = first; level <= last; ++level) {
      LevelResult& L = levels.emplace_back();  // a level cut short by Ctrl-C stays in the report with what it did
      L.name = c.level_name(level);
      const auto tl = std::chrono::steady_clock::now();
      const long runs_before = store.runs_made(), evals_before = cal.evaluations();
      finish_level = [&, tl, runs_before, evals_before, level] {
        L.evaluations = cal.evaluations() - evals_before;
        L.runs = store.runs_made() - runs_before;
        L.wall_s = seconds_since(tl);
        for (const auto& [at, runs] : cal.take_level_runs()) (at == level ? L.cost : L.surrogate) += runs;  // else: space mapping's coarse runs
      };
      const long budget = level < c.fidelities.size() ? c.fidelities[level].max_evaluations : full_budget;
      auto to_x = [&](const std::vector<double>& u) {
        std::vector<double> x(u.size());
        for (size_t k = 0; k < u.size(); ++k) x[k] = c.parameters[k].from_unit(u[k]);
        return x;
      };
      auto to_u = [&](const std::vector<double>& x) {
        std::vector<double> u(x.size());
        for (size_t k = 0; k < x.size(); ++k) u[k] = c.parameters[k].to_unit(x[k]);
        return u;
      };
      // the local search's options from u0 in [0, 1]^p
      auto local_options = [&](const std::vector<double>& u0, long evaluations, double step) {
        MinimizeOptions mo;
        mo.algorithm = c.options.algorithm;
        mo.lower.assign(c.parameters.size(), 0.0);
        mo.upper.assign(c.parameters.size(), 1.0);
        mo.initial_step.assign(c.parameters.size(), step);
        for (size_t k = 0; k < c.parameters.size(); ++k) {  // a first step that stays inside the box
          const double room = std::max(u0[k], 1 - u0[k]);
          mo.initial_step[k] = std::min(step, 0.5 * room);
        }
        mo.xtol_rel = 0;
        mo.xtol_abs = c.options.xtol;
        mo.ftol_abs = c.options.ftol_abs;
        if (c.options.stop_objective > 0) mo.stop_value = c.options.stop_objective;
        mo.max_evaluations = static_cast<int>(evaluations);
        mo.seed = static_cast<unsigned long>(c.options.seed);
        return mo;
      };
      const double first_step = level < c.fidelities.size() ? c.fidelities[level].initial_step : full_step;
      const std::vector<double> x0 = level == first ? c.starts() : x_best;
      if (level == c.fidelities.size() && level > first && c.options.refine == "space_mapping") {  // --from full: local
        // output space mapping: the coarse model, corrected by the residual difference at the
        // latest full evaluation, stands in for the full model
        L.method = "space_mapping";
        const size_t coarse = level - 1;
        // the point in the unit box, and in SI through it (as the local search writes its points:
        // the first full evaluation is the same scene as a local refinement's first)
        std::vector<double> ux = to_u(x0), x = to_x(ux);
        std::vector<std::vector<double>> visited;
        std::string stop = "MAXEVAL";
        while (L.own_evaluations < budget) {
          const Evaluation F = cal.evaluate(level, {x}, 0, L.own_evaluations).front();
          ++L.own_evaluations;
          visited.push_back(ux);
          if (F.objective < L.best) {
            L.best = F.objective;
            L.best_x = F.x;
            if (level == last) best_eval = F;
          }
          if (F.failed) {
            stop = "FULL_RUN_FAILED";
            break;
          }
          if (c.options.stop_objective > 0 && F.objective <= c.options.stop_objective) {
            stop = "STOPVAL_REACHED";
            break;
          }
          const Evaluation C = cal.evaluate(coarse, {x}, 3, L.own_evaluations - 1).front();
          if (C.failed) {
            stop = "COARSE_RUN_FAILED";
            break;
          }
          std::vector<double> d(F.residuals.size());
          for (size_t i = 0; i < d.size(); ++i) d[i] = F.residuals[i] - C.residuals[i];
          auto corrected = [&](const std::vector<double>& u) {
            const Evaluation e = cal.evaluate(coarse, {to_x(u)}, 3, L.own_evaluations - 1, false, &d).front();
            return e.failed ? kFailedObjective : e.corrected;
          };
          const MinimizeResult r = minimize(corrected, ux, local_options(ux, c.fidelities[coarse].max_evaluations, first_step));
          double moved = 0;
          for (size_t k = 0; k < ux.size(); ++k) moved = std::max(moved, std::abs(r.x[k] - ux[k]));
          if (moved <= c.options.xtol) {
            stop = "XTOL_REACHED";
            break;
          }
          if (std::any_of(visited.begin(), visited.end(), [&](const std::vector<double>& v) { return v == r.x; })) {
            stop = "CYCLE";
            break;
          }
          ux = r.x;
          x = to_x(ux);
        }
        L.status.push_back("SPACE_MAPPING_" + stop);
      } else {
        // starts in [0, 1]^p: the file's (or the previous level's optimum), then a Latin hypercube
        std::vector<std::vector<double>> starts{to_u(x0)};
        if (level == first && c.options.starts > 1)
          for (auto& u : latin_hypercube(static_cast<size_t>(c.options.starts - 1), c.parameters.size(), static_cast<uint64_t>(c.options.seed)))
            starts.push_back(u);
        const long per_start = std::max(1L, budget / static_cast<long>(starts.size()));
        for (size_t s = 0; s < starts.size(); ++s) {
          auto f = [&](const std::vector<double>& u) {
            Evaluation e = cal.evaluate(level, {to_x(u)}, 0, static_cast<long>(s)).front();
            if (e.objective < L.best) {
              L.best = e.objective;
              L.best_x = e.x;
              if (level == last) best_eval = e;
            }
            return e.objective;
          };
          const MinimizeResult r = minimize(f, starts[s], local_options(starts[s], per_start, first_step));
          L.status.push_back(r.status);
        }
      }
      x_best = L.best_x;
      finish_level();
      finish_level = nullptr;
    }
    // the residual Jacobian at the optimum: central differences (one-sided at a bound)
    if (best_eval.failed) flags.push_back("every evaluation failed: " + best_eval.failure);
    const size_t p = c.parameters.size();
    std::vector<std::vector<double>> xs;
    std::vector<double> step(p);
    for (size_t k = 0; k < p; ++k) {
      const Parameter& pa = c.parameters[k];
      double h = c.options.jacobian_step * (x_best[k] != 0 ? std::abs(x_best[k]) : pa.upper - pa.lower);
      std::vector<double> up = x_best, down = x_best;
      up[k] = std::min(pa.upper, x_best[k] + h);
      down[k] = std::max(pa.lower, x_best[k] - h);
      step[k] = up[k] - down[k];
      xs.push_back(up);
      xs.push_back(down);
    }
    const std::vector<Evaluation> around = cal.evaluate(last, xs, 1, -1);
    std::vector<Evaluation> plus, minus;
    for (size_t k = 0; k < p; ++k) {
      plus.push_back(around[2 * k]);
      minus.push_back(around[2 * k + 1]);
    }
    if (!best_eval.failed) jac = jacobian_report(c, best_eval, plus, minus, step, flags);
    for (size_t k = 0; k < c.tests.size(); ++k)
      if (!c.tests[k].predict) optimum_dirs[k] = best_eval.dirs[k];
    // the held-out tests at the optimum
    if (std::any_of(c.tests.begin(), c.tests.end(), [](const Test& t) { return t.predict; })) {
      const Evaluation pe = cal.evaluate(last, {x_best}, 2, -1, /*predict=*/true).front();
      if (pe.failed) flags.push_back("prediction failed: " + pe.failure);
      prediction = fit_table(c, pe, true);
      for (size_t k = 0; k < c.tests.size(); ++k)
        if (c.tests[k].predict) optimum_dirs[k] = pe.dirs[k];
    }
  } catch (const Interrupted&) {
    status = "interrupted";
    if (finish_level) {
      finish_level();
      levels.back().status.push_back("INTERRUPTED");
    }
  }
  RunCost after;  // the Jacobian's and the predictions' runs
  for (const auto& [at, runs] : cal.take_level_runs()) after += runs;
  // the report, from what was done
  report["status"] = status;
  report["finished"] = porelab::utc_now();
  report["wall_s"] = seconds_since(t0);
  report["evaluations"] = cal.evaluations();
  report["runs_made"] = store.runs_made();
  report["objective"] = best_eval.x.empty() ? NAN : best_eval.objective;
  report["optimum"] = x_json(c, best_eval.x.empty() ? x_best : best_eval.x);
  json lv = json::array();
  for (const auto& L : levels) {
    json l = cost_json(L.cost);
    l.update({{"name", L.name}, {"evaluations", L.evaluations}, {"runs", L.runs}, {"wall_s", L.wall_s},
              {"objective", std::isfinite(L.best) ? json(L.best) : json(nullptr)}, {"optimum", x_json(c, L.best_x.empty() ? x_best : L.best_x)},
              {"nlopt_status", L.status}, {"method", L.method}});
    if (L.method == "space_mapping") {
      l["own_evaluations"] = L.own_evaluations;
      l["surrogate_evaluations"] = L.evaluations - L.own_evaluations;
      const json surrogate = cost_json(L.surrogate);
      for (const auto& [k, v] : surrogate.items()) l["surrogate_" + k] = v;
    }
    lv.push_back(l);
  }
  report["levels"] = lv;
  json diffs = json::array();
  if (status == "completed" && levels.size() == last - first + 1 && levels.size() > 1)
    for (size_t l = 0; l + 1 < levels.size(); ++l) {
      json rel = json::object();
      for (size_t k = 0; k < c.parameters.size(); ++k)
        rel[c.parameters[k].key] = (levels[l].best_x[k] - levels.back().best_x[k]) / std::abs(levels.back().best_x[k]);
      diffs.push_back({{"level", levels[l].name}, {"relative", rel}});
    }
  report["level_differences"] = diffs;
  report["jacobian_and_prediction_runs"] = cost_json(after);
  report["jacobian"] = jac;
  report["fit"] = best_eval.x.empty() ? json::array() : fit_table(c, best_eval, false);
  report["prediction"] = prediction;
  report["flags"] = flags;
  json dirs = json::object();
  for (const auto& [k, d] : optimum_dirs) dirs[c.tests[k].name] = {{"dir", d.string()}, {"role", c.tests[k].predict ? "predict" : "fit"}};
  report["runs_at_optimum"] = dirs;
  json curves = json::array();
  for (const auto& cv : c.curves)
    curves.push_back({{"test", c.tests[cv.test].name}, {"file", fs::absolute(cv.source).lexically_normal().string()}, {"x", cv.lab_x}, {"y", cv.lab_y},
                      {"series_x", cv.series_x}, {"series_y", cv.series_y}});
  report["curves"] = curves;
  porelab::write_file_atomic(o.out / "report.json", report.dump(1) + "\n");
  porelab::write_file_atomic(o.out / "report.md", report_markdown(c, report));
  if (!best_eval.x.empty()) porelab::write_file_atomic(o.out / "best.toml", best_fragment(c, best_eval.x, jac, report));
  if (jac.contains("sensitivity")) {
    std::string csv = "# d ln(simulated) / d ln(parameter) at the optimum, central differences (porelab calibrate)\ntest,quantity";
    for (const auto& p : c.parameters) csv += ",dln_" + p.column.substr(0, p.column.rfind('_')) + "_1";
    csv += "\n";
    for (const auto& row : jac["sensitivity"]) {
      csv += fmt::format("\"{}\",{}", row["test"].get<std::string>(), row["quantity"].get<std::string>());
      for (const auto& p : c.parameters) csv += row[p.key].is_number() ? fmt::format(",{}", row[p.key].get<double>()) : ",nan";
      csv += "\n";
    }
    porelab::write_file_atomic(o.out / "sensitivity.csv", csv);
  }
  return {status, report};
}

std::string compare_reports(const std::vector<fs::path>& dirs) {
  std::vector<json> reports;
  std::vector<std::string> keys;  // every optimum key, in first-seen order
  for (const auto& d : dirs) {
    json r;
    try {
      std::ifstream in(d / "report.json");
      if (!in) throw std::runtime_error("cannot open it");
      r = json::parse(in);
      if (!r.contains("levels") || !r["levels"].is_array() || !r.contains("optimum")) throw std::runtime_error("not a calibration report");
    } catch (const std::exception& e) {
      throw Error(fmt::format("'{}': {}", (d / "report.json").string(), e.what()));
    }
    for (const auto& [k, v] : r["optimum"].items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    reports.push_back(std::move(r));
  }
  std::string s = "| calibration | status | levels | evaluations last / coarse | lab runs last / coarse / Jacobian+predictions | particle-steps last / "
                  "coarse / Jacobian+predictions | lab-run time s | objective |";
  std::string rule = "|---|---|---|---|---|---|---|---|";
  for (const auto& k : keys) {
    s += " " + k + " |";
    rule += "---|";
  }
  s += "\n" + rule + "\n";
  for (size_t n = 0; n < dirs.size(); ++n) {
    const json& r = reports[n];
    const json& levels = r["levels"];
    long evals_last = 0, evals_coarse = 0, runs_last = 0, runs_coarse = 0;
    double ps_last = 0, ps_coarse = 0, wall = 0;
    std::string names;
    for (size_t l = 0; l < levels.size(); ++l) {
      const json& L = levels[l];
      const bool last = l + 1 == levels.size();
      const bool sm = L.value("method", "local") == "space_mapping";
      names += fmt::format("{}{}{}", l ? " → " : "", L.value("name", "?"), sm ? " (space mapping)" : "");
      const long own = sm ? L.value("own_evaluations", 0L) : L.value("evaluations", 0L);
      (last ? evals_last : evals_coarse) += own;
      (last ? runs_last : runs_coarse) += L.value("distinct_runs", 0L);
      (last ? ps_last : ps_coarse) += L.value("particle_steps", 0.0);
      wall += L.value("run_wall_s", 0.0);
      if (sm) {
        evals_coarse += L.value("surrogate_evaluations", 0L);
        runs_coarse += L.value("surrogate_distinct_runs", 0L);
        ps_coarse += L.value("surrogate_particle_steps", 0.0);
        wall += L.value("surrogate_run_wall_s", 0.0);
      }
    }
    const json after = r.value("jacobian_and_prediction_runs", json::object());
    wall += after.value("run_wall_s", 0.0);
    const json objective = r.value("objective", json());
    s += fmt::format("| {} | {} | {} | {} / {} | {} / {} / {} | {:.3g} / {:.3g} / {:.3g} | {:.0f} | {} |", dirs[n].string(), r.value("status", "?"), names,
                     evals_last, evals_coarse, runs_last, runs_coarse, after.value("distinct_runs", 0L), ps_last, ps_coarse,
                     after.value("particle_steps", 0.0), wall, objective.is_number() ? fmt::format("{:.6g}", objective.get<double>()) : "—");
    for (const auto& k : keys) {
      const json& v = r["optimum"].contains(k) ? r["optimum"][k] : json();
      s += v.is_number() ? fmt::format(" {:.6g} |", v.get<double>()) : " — |";
    }
    s += "\n";
  }
  return s;
}

}  // namespace calibrate

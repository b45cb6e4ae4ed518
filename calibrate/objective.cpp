#include "objective.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "porelab/h5.h"
#include "porelab/types.h"

namespace calibrate {

using porelab::Error;

size_t residual_count(const CalibrationFile& c, size_t k) {
  size_t n = 0;
  for (const auto& g : c.targets) n += g.test == k;
  for (const auto& cv : c.curves)
    if (cv.test == k) n += cv.x.size();
  return n;
}

double envelope_at(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return NAN;
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const size_t i = static_cast<size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  const double t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return ys[i - 1] + t * (ys[i] - ys[i - 1]);
}

TestMisfit test_misfit(const CalibrationFile& c, size_t k, const std::filesystem::path& dir) {
  TestMisfit m;
  nlohmann::json summary;
  {
    std::ifstream in(dir / "summary.json");
    if (!in) throw Error(fmt::format("run '{}': no summary.json", dir.string()));
    summary = nlohmann::json::parse(in);
  }
  const nlohmann::json test = summary.value("test", nlohmann::json::object());
  m.run_wall_s = summary.value("wall_total_s", summary.value("wall_s", 0.0));  // a continued run's attempts together
  m.run_particle_steps = summary.value("particles", 0.0) * summary.value("steps", 0.0);
  for (const auto& g : c.targets) {
    if (g.test != k) continue;
    if (!test.contains(g.quantity) || !test[g.quantity].is_number()) {
      std::string have;
      for (const auto& [key, v] : test.items())
        if (v.is_number()) have += (have.empty() ? "" : ", ") + key;
      throw Error(fmt::format("{}:{}: [[target]] quantity '{}': the run '{}' of test '{}' has no such number in its summary's test block "
                              "(it has: {})",
                              c.path.string(), g.line, g.quantity, dir.string(), c.tests[k].name, have));
    }
    const double s = test[g.quantity].get<double>();
    m.residuals.push_back(std::sqrt(g.weight) * (s - g.value) / (g.uncertainty * std::abs(g.value)));
    m.simulated.push_back(s);
    m.data.push_back(g.value);
    m.misfit.push_back((s - g.value) / std::abs(g.value));
    m.labels.push_back(g.quantity);
  }
  bool any_curve = false;
  for (const auto& cv : c.curves) any_curve = any_curve || cv.test == k;
  if (!any_curve) return m;
  const porelab::h5::File h5 = porelab::h5::File::open(dir / "run.h5");
  const porelab::h5::Group series = h5.group("series");
  const std::vector<std::string> names = series.children();
  auto column = [&](const Curve& cv, const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string have;
      for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
      throw Error(fmt::format("{}:{}: [[curve]] series column '{}': the run '{}' of test '{}' has no such series (it has: {})", c.path.string(),
                              cv.line, name, dir.string(), c.tests[k].name, have));
    }
    return series.read<double>(name);
  };
  for (const auto& cv : c.curves) {
    if (cv.test != k) continue;
    const std::vector<double> sx = column(cv, cv.series_x), sy = column(cv, cv.series_y);
    std::vector<double> ex, ey;  // the rising envelope
    for (size_t i = 0; i < sx.size() && i < sy.size(); ++i)
      if (std::isfinite(sx[i]) && std::isfinite(sy[i]) && (ex.empty() || sx[i] > ex.back())) {
        ex.push_back(sx[i]);
        ey.push_back(sy[i]);
      }
    if (ex.empty()) throw Error(fmt::format("run '{}': series '{}' is empty", dir.string(), cv.series_x));
    double ymax = 0;
    for (double y : cv.y) ymax = std::max(ymax, std::abs(y));
    const double n = static_cast<double>(cv.x.size());
    double sq = 0, mean_s = 0, mean_d = 0;
    for (size_t i = 0; i < cv.x.size(); ++i) {
      const double s = envelope_at(ex, ey, cv.x[i]);
      const double e = (s - cv.y[i]) / ymax;
      mean_s += s / n;
      mean_d += cv.y[i] / n;
      sq += e * e;
      m.residuals.push_back(std::sqrt(cv.weight / n) * e / cv.uncertainty);
    }
    m.simulated.push_back(mean_s);
    m.data.push_back(mean_d);
    m.misfit.push_back(std::sqrt(sq / n));
    m.labels.push_back("curve " + cv.lab_y);
  }
  return m;
}

}  // namespace calibrate

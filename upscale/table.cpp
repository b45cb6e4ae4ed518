#include "table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace upscale {
namespace {
std::string num(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}
}  // namespace

Table1D::Table1D(std::string name, std::vector<double> axis, std::vector<double> values, bool extrapolate,
                 Interpolation interpolation, bool log_values)
    : name_(std::move(name)),
      axis_(std::move(axis)),
      values_(std::move(values)),
      extrapolate_(extrapolate),
      interpolation_(interpolation),
      log_values_(log_values) {
  if (axis_.size() != values_.size())
    throw TableError("table '" + name_ + "': axis has " + std::to_string(axis_.size()) + " points but values " +
                     std::to_string(values_.size()));
  if (axis_.size() < 2) throw TableError("table '" + name_ + "': needs at least 2 points");
  for (size_t k = 0; k < axis_.size(); ++k)
    if (!std::isfinite(axis_[k])) throw TableError("table '" + name_ + "': axis point " + std::to_string(k) + " is not finite");
  for (size_t k = 0; k + 1 < axis_.size(); ++k)
    if (!(axis_[k + 1] > axis_[k]))
      throw TableError("table '" + name_ + "': axis must increase strictly (point " + std::to_string(k + 1) + ")");
  for (size_t k = 0; k < values_.size(); ++k) {
    if (!std::isfinite(values_[k])) throw TableError("table '" + name_ + "': value " + std::to_string(k) + " is not finite");
    if (log_values_ && !(values_[k] > 0))
      throw TableError("table '" + name_ + "': value " + std::to_string(k) + " = " + num(values_[k]) +
                       " must be > 0 (interpolated in log space)");
  }
  nodes_ = values_;
  if (log_values_)
    for (double& v : nodes_) v = std::log(v);
  const size_t n = axis_.size();
  slopes_.assign(n, 0.0);
  if (interpolation_ == Interpolation::monotone_cubic) {
    std::vector<double> h(n - 1), d(n - 1);
    for (size_t k = 0; k + 1 < n; ++k) {
      h[k] = axis_[k + 1] - axis_[k];
      d[k] = (nodes_[k + 1] - nodes_[k]) / h[k];
    }
    if (n == 2) {
      slopes_[0] = slopes_[1] = d[0];
    } else {
      // Interior: weighted harmonic mean of the neighbouring secants (zero at a local extremum).
      for (size_t k = 1; k + 1 < n; ++k) {
        if (d[k - 1] * d[k] <= 0) continue;
        const double w1 = 2 * h[k] + h[k - 1], w2 = h[k] + 2 * h[k - 1];
        slopes_[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
      }
      // Ends: three-point shape-preserving formula, limited so the end segment stays monotone.
      auto end_slope = [](double h0, double h1, double d0, double d1) {
        double m = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if (m * d0 <= 0) m = 0;
        else if (d0 * d1 <= 0 && std::abs(m) > 3 * std::abs(d0)) m = 3 * d0;
        return m;
      };
      slopes_[0] = end_slope(h[0], h[1], d[0], d[1]);
      slopes_[n - 1] = end_slope(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
    }
  }
}

size_t Table1D::segment(double x) const {
  const double edge = kEdgeTolerance * (axis_.back() - axis_.front());
  if (!extrapolate_ && !(x >= axis_.front() - edge && x <= axis_.back() + edge))
    throw TableError("table '" + name_ + "': " + num(x) + " is outside the axis range [" + num(axis_.front()) + ", " +
                     num(axis_.back()) + "] (extrapolation not enabled)");
  const auto it = std::upper_bound(axis_.begin() + 1, axis_.end() - 1, x);
  return static_cast<size_t>(it - axis_.begin()) - 1;
}

void Table1D::eval(size_t k, double x, double& f, double& dfdx) const {
  const double h = axis_[k + 1] - axis_[k];
  const double s = (x - axis_[k]) / h;
  const double f0 = nodes_[k], f1 = nodes_[k + 1];
  if (interpolation_ == Interpolation::linear || s < 0 || s > 1) {
    // Linear inside (linear mode); outside (extrapolation) along the end segment's secant.
    f = f0 + s * (f1 - f0);
    dfdx = (f1 - f0) / h;
    return;
  }
  const double m0 = slopes_[k] * h, m1 = slopes_[k + 1] * h;
  const double s2 = s * s, s3 = s2 * s;
  f = (2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * f1 + (s3 - s2) * m1;
  dfdx = ((6 * s2 - 6 * s) * f0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * f1 + (3 * s2 - 2 * s) * m1) / h;
}

double Table1D::operator()(double x) const {
  const size_t k = segment(x);
  if (interpolation_ == Interpolation::linear && !log_values_) {
    // Exactly the historical formula (bit-identical for linear tables).
    const double s = (x - axis_[k]) / (axis_[k + 1] - axis_[k]);
    return values_[k] + s * (values_[k + 1] - values_[k]);
  }
  double f, d;
  eval(k, x, f, d);
  if (log_values_) {
    // Exact at nodes: exp(ln v) may differ from v in the last bit.
    if (x == axis_[k]) return values_[k];
    if (x == axis_[k + 1]) return values_[k + 1];
    return std::exp(f);
  }
  return f;
}

void Table1D::value_and_derivative(double x, double& value, double& dvdx) const {
  const size_t k = segment(x);
  double f, d;
  eval(k, x, f, d);
  if (log_values_) {
    value = (x == axis_[k]) ? values_[k] : (x == axis_[k + 1]) ? values_[k + 1] : std::exp(f);
    dvdx = value * d;
  } else {
    value = f;
    dvdx = d;
  }
}

double Table1D::derivative(double x) const {
  const size_t k = segment(x);
  double f, d;
  eval(k, x, f, d);
  return log_values_ ? std::exp(f) * d : d;
}

}  // namespace upscale

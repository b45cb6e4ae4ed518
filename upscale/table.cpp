#include "table.h"

#include <algorithm>
#include <cmath>

namespace upscale {

Table1D::Table1D(std::string name, std::vector<double> axis, std::vector<double> values, bool extrapolate)
    : name_(std::move(name)), axis_(std::move(axis)), values_(std::move(values)), extrapolate_(extrapolate) {
  if (axis_.size() != values_.size())
    throw TableError("table '" + name_ + "': axis has " + std::to_string(axis_.size()) + " points but values " +
                     std::to_string(values_.size()));
  if (axis_.size() < 2) throw TableError("table '" + name_ + "': needs at least 2 points");
  for (size_t k = 0; k + 1 < axis_.size(); ++k)
    if (!(axis_[k + 1] > axis_[k]))
      throw TableError("table '" + name_ + "': axis must increase strictly (point " + std::to_string(k + 1) + ")");
  for (size_t k = 0; k < values_.size(); ++k)
    if (!std::isfinite(values_[k])) throw TableError("table '" + name_ + "': value " + std::to_string(k) + " is not finite");
}

double Table1D::operator()(double x) const {
  if (!extrapolate_ && (x < axis_.front() || x > axis_.back()))
    throw TableError("table '" + name_ + "': " + std::to_string(x) + " is outside the axis range [" +
                     std::to_string(axis_.front()) + ", " + std::to_string(axis_.back()) + "]");
  const auto it = std::upper_bound(axis_.begin() + 1, axis_.end() - 1, x);
  const size_t k = static_cast<size_t>(it - axis_.begin()) - 1;
  const double s = (x - axis_[k]) / (axis_[k + 1] - axis_[k]);
  return values_[k] + s * (values_[k + 1] - values_[k]);
}

}  // namespace upscale

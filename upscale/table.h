// One-axis constitutive table (DESIGN.md "Table schema"): values over a strictly increasing axis,
// interpolated piecewise-linearly (monotone between nodes, exact at nodes).  Outside the axis range
// evaluation is an error naming the table, the value and the range, unless extrapolation was asked
// for (then the end segments are extended linearly).
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace upscale {

class TableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Table1D {
 public:
  Table1D(std::string name, std::vector<double> axis, std::vector<double> values, bool extrapolate = false);
  double operator()(double x) const;
  const std::string& name() const { return name_; }
  const std::vector<double>& axis() const { return axis_; }
  const std::vector<double>& values() const { return values_; }

 private:
  std::string name_;
  std::vector<double> axis_, values_;
  bool extrapolate_;
};

}  // namespace upscale

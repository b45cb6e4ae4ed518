// One-axis constitutive table (docs/tables.md): values over a strictly increasing axis.
//
// Interpolation (chosen per table):
//   linear          v(x) = v_k + s (v_{k+1} - v_k),  s = (x - x_k)/(x_{k+1} - x_k)
//   monotone_cubic  piecewise cubic Hermite with Fritsch-Carlson slopes (PCHIP, Fritsch & Carlson
//                   1980): C1, exact at nodes, monotone wherever the data are, no overshoot.
// With log_values the interpolant acts on ln v (for permeability: k falls by decades and must stay
// positive), so v(x) = exp(interp(ln v)); all values must then be > 0.
// Outside the axis range evaluation is an error naming the table, the value and the range, unless
// extrapolation was asked for (then along the end segment's secant, in ln v if log_values).
// The ends are the same for every caller: within kEdgeTolerance of the axis span beyond an end a
// point is still inside (evaluated on the end segment's secant), so a field that starts exactly
// on a node runs (an implicit solver's trial states step a rounding error past it) and passes
// the same check it is run with.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace upscale {

class TableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Interpolation { linear, monotone_cubic };

inline constexpr double kEdgeTolerance = 1e-9;  // of the axis span (max - min)

class Table1D {
 public:
  Table1D(std::string name, std::vector<double> axis, std::vector<double> values, bool extrapolate = false,
          Interpolation interpolation = Interpolation::linear, bool log_values = false);
  double operator()(double x) const;
  // dv/dx of the same interpolant (one-sided at nodes: the right segment's slope, the left one's at
  // the last node).
  double derivative(double x) const;
  // Both at once (one search of the axis).
  void value_and_derivative(double x, double& value, double& dvdx) const;
  const std::string& name() const { return name_; }
  const std::vector<double>& axis() const { return axis_; }
  const std::vector<double>& values() const { return values_; }

 private:
  size_t segment(double x) const;  // checks the range; index k of [x_k, x_{k+1}]
  // Interpolated (ln) value and its derivative in segment k.
  void eval(size_t k, double x, double& f, double& dfdx) const;

  std::string name_;
  std::vector<double> axis_, values_;
  std::vector<double> nodes_;   // values_ or ln(values_)
  std::vector<double> slopes_;  // Hermite slopes at nodes (monotone_cubic)
  bool extrapolate_;
  Interpolation interpolation_;
  bool log_values_;
};

}  // namespace upscale

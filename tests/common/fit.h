// Least-squares fits shared by the tests.
#pragma once
#include <vector>

namespace porelab_test {

// Slope of the least-squares line through the points (t[k], y[k]).
inline double fitted_slope(const std::vector<double>& t, const std::vector<double>& y) {
  double st = 0, sy = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    st += t[k];
    sy += y[k];
  }
  const double mt = st / static_cast<double>(t.size()), my = sy / static_cast<double>(t.size());
  double num = 0, den = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    num += (t[k] - mt) * (y[k] - my);
    den += (t[k] - mt) * (t[k] - mt);
  }
  return num / den;
}

}  // namespace porelab_test

#include "band_lu.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace reservoir {

// d = cols[j] + smu points at A(j, j); d[i - j] = A(i, j) for j - smu <= i <= j + ml.
long band_lu_factor(double* const* cols, std::int64_t n, std::int64_t mu, std::int64_t ml, std::int64_t smu, std::int64_t* pivots) {
  // the fill-in rows above each column's upper band start as zeros
  for (std::int64_t j = 0; j < n; ++j)
    for (std::int64_t i = 0; i < smu - mu; ++i) cols[j][i] = 0;
  for (std::int64_t k = 0; k + 1 < n; ++k) {
    double* dk = cols[k] + smu;
    const std::int64_t below = std::min(n - 1 - k, ml);  // rows k+1 .. k+below
    std::int64_t l = 0;  // pivot row - k
    double big = std::abs(dk[0]);
    for (std::int64_t i = 1; i <= below; ++i)
      if (std::abs(dk[i]) > big) {
        big = std::abs(dk[i]);
        l = i;
      }
    pivots[k] = k + l;
    if (dk[l] == 0) return static_cast<long>(k + 1);
    if (l != 0) std::swap(dk[l], dk[0]);
    const double mult = -1.0 / dk[0];
    for (std::int64_t i = 1; i <= below; ++i) dk[i] *= mult;
    const std::int64_t last_col = std::min(k + smu, n - 1);
    for (std::int64_t j = k + 1; j <= last_col; ++j) {
      double* rk = cols[j] + smu + (k - j);  // rk[i] = A(k + i, j)
      const double a_kj = rk[l];
      if (l != 0) {
        rk[l] = rk[0];
        rk[0] = a_kj;
      }
      if (a_kj != 0)
        for (std::int64_t i = 1; i <= below; ++i) rk[i] += a_kj * dk[i];
    }
  }
  pivots[n - 1] = n - 1;
  return cols[n - 1][smu] == 0 ? static_cast<long>(n) : 0;
}

void band_lu_solve(const double* const* cols, std::int64_t n, std::int64_t ml, std::int64_t smu, const std::int64_t* pivots, double* b) {
  // L y = P b
  for (std::int64_t k = 0; k + 1 < n; ++k) {
    const std::int64_t l = pivots[k];
    const double m = b[l];
    if (l != k) {
      b[l] = b[k];
      b[k] = m;
    }
    const double* dk = cols[k] + smu;
    const std::int64_t below = std::min(n - 1 - k, ml);
    for (std::int64_t i = 1; i <= below; ++i) b[k + i] += m * dk[i];
  }
  // U x = y
  for (std::int64_t k = n - 1; k >= 0; --k) {
    const double* dk = cols[k] + smu;
    b[k] /= dk[0];
    const double m = -b[k];
    const std::int64_t above = std::min(k, smu);  // rows k-above .. k-1
    for (std::int64_t i = 1; i <= above; ++i) b[k - i] += m * dk[-i];
  }
}

}  // namespace reservoir

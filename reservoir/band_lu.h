// LU factorisation with partial pivoting of a band matrix, and the solve with its factors: the
// LINPACK dgbfa/dgbsl algorithm, on the column storage SUNDIALS' band matrices use (column j holds
// rows j - smu .. j + ml at cols[j][i - j + smu]; smu = mu + ml leaves room for the fill-in of
// row interchanges).  P A = L U with L unit lower triangular (its multipliers stored negated below
// the diagonal) and U upper triangular of bandwidth smu.
//
// Used for CVODE's Newton matrices I - gamma J (reservoir/cvode.cpp) in place of SUNLinSol_Band,
// because Debian's SUNDIALS is compiled without optimisation; results agree with SUNLinSol_Band's
// to rounding (tests/reservoir/test_cvode_smoke.cpp).  Cost: n (ml + 1)(smu + 1) multiply-adds to
// factor, n (ml + smu + 1) to solve.  Limits: dense within the band (no sparsity exploited);
// no scaling or condition estimate (a zero pivot is the only failure reported).
#pragma once
#include <cstdint>

namespace reservoir {

// Factors in place (mu, ml: the matrix's upper and lower bandwidths, smu its storage's); pivots[k] = the row exchanged with row k.  Returns 0, or k + 1 when U(k, k)
// is exactly zero (the factors are then unusable).
long band_lu_factor(double* const* cols, std::int64_t n, std::int64_t mu, std::int64_t ml, std::int64_t smu, std::int64_t* pivots);

// Overwrites b with the solution of A x = b from band_lu_factor's factors and pivots.
void band_lu_solve(const double* const* cols, std::int64_t n, std::int64_t ml, std::int64_t smu, const std::int64_t* pivots, double* b);

}  // namespace reservoir

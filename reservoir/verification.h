// The verification cases shared by the tests and `reservoir accuracy`: constant-property depletion
// whose exact solution is known (analytic.h).  Properties make the PDE exactly linear: incompressible
// fluid (c_f = 0) and phi linear in effective stress, so d(rho phi)/dp = rho phi_i alpha c_phi and
// eta = k / (mu phi_i alpha c_phi).
//
// linear: L = 100 m, k = 100 mD-ish (1e-13 m^2), mu = 1 mPa s, phi_i = 0.25, c_phi = 1e-9 1/Pa,
//   eta = 0.4 m^2/s, p_i = 30 MPa, BHP 20 MPa at x = 0, closed at x = L; error = max over cells and
//   over t = (0.02, 0.1, 0.5) L^2/eta of |p - p_exact| / (p_i - p_w).
// radial: r_w = 0.1 m, r_e = 20 km (never reached), h = 10 m, q = 0.01 m^3/s, same rock; error =
//   max over r in [1, 100] m and t in (1e3, 1e4, 1e5) s where r^2/(4 eta t) <= 1 of
//   |dp - dp_Theis| / dp_Theis; with injection q = -0.01 m^3/s and the pressure rise against the
//   same line source with the sign reversed.
#pragma once
#include "depletion.h"

namespace reservoir::verification {

struct CaseResult {
  double error = 0;  // relative, as above
  SolveResult solve;
};

DepletionSetup linear_case(int cells);
DepletionSetup radial_case(int cells, bool injection = false);
CaseResult run_linear(int cells, double rtol);
CaseResult run_radial(int cells, double rtol, bool injection = false);

}  // namespace reservoir::verification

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
// transport: a step front of injected brine (c = 1) in uniform flow, v = 1 m/day through a linear
//   column of L = 100 m (face well injecting 0.25 m^3/day into A = 1 m^2 at phi = 0.25, the far
//   end held at the initial pressure; a nearly incompressible brine, c_f = 1e-10 1/Pa, so the
//   pressure settles in minutes).  At t = 50 days (the plug-flow front at 50 m): the front's L1
//   distance from plug flow, int |c - H(x_f - x)| dx, against the numerical dispersion's
//   prediction 2 sqrt(D_num t / pi), D_num = v dx / 2; the largest difference from the
//   advection-dispersion solution with D_num; the c = 1/2 position; the tracer balance.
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

struct TransportResult {
  double plug_l1_m = 0, predicted_l1_m = 0;  // int |c - plug flow| dx, and 2 sqrt(D_num t / pi)
  double dispersion_error = 0;               // max |c - c_AD(D_num)| over cells
  double front_m = 0, plug_front_m = 0;      // c = 1/2, and v t
  double tracer_balance_error = 0;           // |stored - injected| / injected
  SolveResult solve;
};
DepletionSetup transport_case(int cells);
TransportResult run_transport(int cells, double rtol);

// load-path cycle: the linear case's rock with a closed-form unloading branch (c_u = c_phi / 5),
// produced at 20 MPa BHP for 0.2 L^2/eta, then injected at 40 MPa (above the initial 30 MPa) as
// long again: the mean compaction left at the end (m) and the largest past stress reached.
struct CycleResult {
  double residual_compaction_m = 0, max_past_stress_Pa = 0;
  SolveResult solve;
};
DepletionSetup load_path_case(int cells);
CycleResult run_load_path_cycle(int cells, double rtol);

}  // namespace reservoir::verification

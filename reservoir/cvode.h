// The one thin wrapper over SUNDIALS CVODES (6.x; CVODE with quadratures) used by the reservoir
// model: y' = f(t, y), integrated by variable-order, variable-step BDF (orders 1-5) with a
// modified Newton iteration.
// The Newton systems (I - gamma J) dx = r use a direct linear solver: dense, or banded
// (a SUNBandMatrix factored by band_lu.h: SUNDIALS' band algorithm built with the project's flags,
// as are the serial vectors' hot kernels) with either a user Jacobian (set_band_jacobian) or CVODE's
// banded difference quotients, which cost (lower + upper + 1) right-hand-side evaluations per
// Jacobian.  Optional root finding (set_roots) and restarts (reinit).  Owns the SUNContext, vectors,
// matrix, linear solver and integrator memory; every failing call becomes a
// reservoir::SolverError naming the call, its return code, CVODE's own message and the time reached.
#pragma once
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace reservoir {

class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CvodeStats {
  long steps = 0, rhs_evals = 0, newton_iters = 0, newton_conv_fails = 0, jac_evals = 0, jac_rhs_evals = 0,
       lin_setups = 0, error_test_fails = 0;
  double last_step_s = 0;
};

struct CvodeOptions {
  double rtol = 1e-6;
  std::vector<double> atol{1e-12};  // one value for every component, or one per component
  int lower_bandwidth = -1;         // -1 (either): dense Jacobian
  int upper_bandwidth = -1;
  long max_steps = 100000;          // per advance() call
  double max_step = 0;              // s; 0 = no limit
  // Re-form the Newton matrix I - gamma J whenever gamma changes (CVodeSetDeltaGammaMaxLSetup 0)
  // instead of rescaling corrections by 2/(1 + gamma/gamma_old): then every Newton iterate keeps the
  // linear invariants of f (e.g. total mass, when w^T f = 0 and so w^T J = 0) to rounding, not
  // merely to the Newton tolerance.  Costs one banded factorisation per step-size change.
  bool exact_linear_invariants = false;
};

class Cvode {
 public:
  // rhs(t, y, ydot): fills ydot; a non-zero return is a recoverable (>0) or fatal (<0) failure.
  using Rhs = std::function<int(double t, const double* y, double* ydot)>;

  Cvode(Rhs rhs, const std::vector<double>& y0, double t0, const CvodeOptions& options);
  Cvode(Rhs rhs, const std::vector<double>& y0, double t0, double rtol, double atol);  // dense
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  // An analytic banded Jacobian J = df/dy (needs lower/upper bandwidths): jac(t, y, set) calls
  // set(i, j, value) for the entries inside the band (the matrix starts zeroed).
  using BandSetter = std::function<void(long i, long j, double value)>;
  using BandJacobian = std::function<int(double t, const double* y, const BandSetter& set)>;
  void set_band_jacobian(BandJacobian jac);

  // Event functions g_k(t, y) (CVODE root finding): advance() stops where one changes sign.
  using Roots = std::function<int(double t, const double* y, double* g)>;
  void set_roots(int count, Roots roots);

  // Integrates to t_out (normal mode), or to an earlier root of the event functions, and returns
  // the state there; root_found() says which.  time() is where it stopped.
  // With after_step, CVODE returns after every internal step (one-step mode) and after_step(t, y)
  // is called there, also at a root: the place to update history variables that the right-hand
  // side reads (e.g. the largest past stress of a cell), between steps, never inside one.  The step
  // that passes t_out is not cut short (unless stop_at_t_out, CVODE's stop time): the state at
  // t_out comes from its interpolant, consistent with the history before that step, and that
  // step's after_step is deferred to the next advance() (dropped by reinit()); a root past t_out
  // is returned by the next advance().
  using StepHook = std::function<void(double t, const double* y)>;
  const std::vector<double>& advance(double t_out, const StepHook& after_step = {}, bool stop_at_t_out = false);
  bool root_found() const { return root_found_; }
  // Quadratures q' = g(t, y) (CVODE's, integrated alongside y but outside its Newton systems and,
  // here, outside its error test): quadratures() are their values wherever advance() returned.
  using QuadRhs = std::function<int(double t, const double* y, double* qdot)>;
  void set_quadratures(const std::vector<double>& q0, QuadRhs rhs);
  const std::vector<double>& quadratures() const { return q_; }
  // Restarts the integration at (t, y) (after a discontinuity, e.g. a well switching control):
  // order 1, history dropped, the quadratures kept; stats() keeps counting across restarts.
  void reinit(double t, const std::vector<double>& y);
  double time() const { return t_; }
  CvodeStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Rhs rhs_;
  Roots roots_;
  BandJacobian jac_;
  std::vector<double> y_;
  double t_;
  long max_steps_ = 100000;  // per advance() in one-step mode
  bool pending_ = false;     // a step's after_step deferred past an output
  bool pending_root_ = false;  // ... and it ended at a root
  std::vector<double> pending_q_;
  QuadRhs quad_rhs_;
  std::vector<double> q_;
  void read_quadratures(double t, bool interpolate);
  double pending_t_ = 0;
  std::vector<double> pending_y_;
  bool root_found_ = false;
  CvodeStats carried_;  // counters of the integrations before the last reinit()
};

}  // namespace reservoir

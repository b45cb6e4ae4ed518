// The one thin wrapper over SUNDIALS CVODE (BDF, Newton with a dense direct linear solver) used
// by the reservoir model: y' = f(t, y).  Owns the SUNContext, vectors, matrix, linear solver and
// integrator memory; every failing call becomes a porelab::reservoir::SolverError saying which
// call failed, its return code and the time reached.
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
  long steps = 0, rhs_evals = 0, newton_iters = 0, jac_evals = 0, error_test_fails = 0;
};

class Cvode {
 public:
  // rhs(t, y, ydot): fills ydot; a non-zero return is a recoverable (>0) or fatal (<0) failure.
  using Rhs = std::function<int(double t, const double* y, double* ydot)>;

  Cvode(Rhs rhs, const std::vector<double>& y0, double t0, double rtol, double atol);
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  // Integrates to t_out (normal mode) and returns the state there.
  const std::vector<double>& advance(double t_out);
  double time() const { return t_; }
  CvodeStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Rhs rhs_;
  std::vector<double> y_;
  double t_;
};

}  // namespace reservoir

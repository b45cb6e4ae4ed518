// The Gauss-Newton analysis of a least-squares fit at its optimum: for residuals r(theta) with the
// Jacobian J = dr/dtheta (m x p, SI per parameter), the covariance of the estimate is
//   C = (J^T J)^-1                                (residuals in standard uncertainties),
// computed in relative changes, J_s = J D with D = diag(|theta_k|) (the parameter's range where
// theta_k = 0), C = D (J_s^T J_s)^-1 D, so that parameters of different units (a modulus in Pa
// beside a friction coefficient) are compared on one scale. J_s^T J_s is singular when its least
// eigenvalue is below 1e-12 of its largest, or when there are fewer residuals than parameters;
// the directions the data leave free are then its eigenvectors of those eigenvalues, in relative
// components (unit vectors of J_s's column space).
// With the residuals r at theta, the Gauss-Newton step delta = -C J^T r is the move to the
// minimum of the linearised misfit (zero at a converged optimum; for residuals linear in theta it
// lands on the least-squares solution).
// Limits: linearisation about the optimum; no prior, no bound constraints.
#pragma once
#include <Eigen/Dense>
#include <vector>

namespace calibrate {

struct GaussNewton {
  double condition = 0;      // largest / least eigenvalue of J_s^T J_s (infinity when singular)
  bool singular = false;
  Eigen::MatrixXd covariance;             // p x p, SI; empty when singular
  std::vector<Eigen::VectorXd> free;      // relative components of the free directions
  Eigen::VectorXd step;                   // the Gauss-Newton step, SI; empty when singular or no r
};

// `scale`: per parameter, the value used for D where theta_k = 0 (its range).
// `r`: the residuals at theta (empty: no step).
GaussNewton gauss_newton(const Eigen::MatrixXd& J, const Eigen::VectorXd& theta, const Eigen::VectorXd& scale,
                         const Eigen::VectorXd& r = Eigen::VectorXd());

}  // namespace calibrate

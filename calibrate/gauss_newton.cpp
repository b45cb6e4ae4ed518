#include "gauss_newton.h"

#include <cmath>

namespace calibrate {

GaussNewton gauss_newton(const Eigen::MatrixXd& J, const Eigen::VectorXd& theta, const Eigen::VectorXd& scale, const Eigen::VectorXd& r) {
  const long m = J.rows(), p = J.cols();
  Eigen::VectorXd D(p);
  for (long k = 0; k < p; ++k) D(k) = theta(k) != 0 ? std::abs(theta(k)) : scale(k);
  const Eigen::MatrixXd Js = J * D.asDiagonal();
  const Eigen::MatrixXd A = Js.transpose() * Js;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const Eigen::VectorXd& ev = eig.eigenvalues();  // ascending
  const double emax = ev.maxCoeff(), emin = ev.minCoeff();
  GaussNewton g;
  g.condition = emin > 0 ? emax / emin : INFINITY;
  for (long e = 0; e < p; ++e)
    if (!(ev(e) > 1e-12 * emax) || (m < p && e < p - m)) g.free.push_back(eig.eigenvectors().col(e));
  g.singular = !g.free.empty();
  if (g.singular) {
    g.condition = INFINITY;
    return g;
  }
  g.covariance = D.asDiagonal() * A.inverse() * D.asDiagonal();
  if (r.size() == m) g.step = -g.covariance * (J.transpose() * r);
  return g;
}

}  // namespace calibrate

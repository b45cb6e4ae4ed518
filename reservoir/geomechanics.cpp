#include "geomechanics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace reservoir {

double geertsma_ring_subsidence(double a, double b, double dh, double D, double nu) {
  return 2 * (1 - nu) * dh * (D / std::hypot(D, a) - D / std::hypot(D, b));
}

double LambdaLaw::operator()(double t) const {
  if (kind == Kind::first_order) return final_value + (initial - final_value) * std::exp(-rate_per_s * t);
  if (t <= times_s.front()) return values.front();
  if (t >= times_s.back()) return values.back();
  const auto it = std::upper_bound(times_s.begin(), times_s.end(), t);
  const size_t k = static_cast<size_t>(it - times_s.begin()) - 1;
  const double s = (t - times_s[k]) / (times_s[k + 1] - times_s[k]);
  return values[k] + s * (values[k + 1] - values[k]);
}

StressTransfer::StressTransfer(std::vector<Layer> layers, WeakeningTable table, double lambda0, double friction)
    : layers_(std::move(layers)), table_(std::move(table)), lambda0_(lambda0), friction_(friction) {}

double StressTransfer::coulomb(double sigma_h, double sigma_v, double mu) {
  const double s1 = std::max(sigma_h, sigma_v), s3 = std::min(sigma_h, sigma_v);
  return 0.5 * (s1 - s3) * std::sqrt(1 + mu * mu) - mu * 0.5 * (s1 + s3);
}

double StressTransfer::initial_force() const {
  double f = 0;
  for (const Layer& l : layers_) f += l.thickness * l.sigma_h_Pa;
  return f;
}

ColumnState StressTransfer::at(const ColumnDrivers& d) const {
  const double e_ratio = (*table_.youngs)(d.lambda) / (*table_.youngs)(lambda0_);
  const double s_ratio = (*table_.sigma_ratio)(d.lambda) / (*table_.sigma_ratio)(lambda0_);
  const size_t n = layers_.size();
  std::vector<double> free(n), modulus(n), dp(n);  // free: effective
  double shed = 0, stiffness = 0;
  for (size_t j = 0; j < n; ++j) {
    const Layer& l = layers_[j];
    free[j] = l.weakens ? (l.sigma_h_Pa + d.dsigma_h_path_Pa) * s_ratio : l.sigma_h_Pa;
    dp[j] = l.weakens ? d.biot * d.dp_Pa : 0.0;
    modulus[j] = l.weakens ? l.modulus() * e_ratio : l.modulus();
    shed += l.thickness * (l.sigma_h_Pa - free[j] - dp[j]);
    stiffness += l.thickness * modulus[j];
  }
  ColumnState c;
  c.lambda = d.lambda;
  c.strain_increment = shed / stiffness;
  for (size_t j = 0; j < n; ++j) {
    const Layer& l = layers_[j];
    const double s = free[j] + modulus[j] * c.strain_increment;
    const double sv = l.weakens ? l.sigma_v_Pa + d.dsigma_v_Pa : l.sigma_v_Pa;
    c.sigma_h_Pa.push_back(s);
    c.dsigma_h_Pa.push_back(s - l.sigma_h_Pa);
    c.dcfs_Pa.push_back(coulomb(s, sv, friction_) - coulomb(l.sigma_h_Pa, l.sigma_v_Pa, friction_));
    c.force_N_per_m += l.thickness * (s + dp[j]);
  }
  return c;
}

}  // namespace reservoir

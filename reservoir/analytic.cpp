#include "analytic.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace reservoir::analytic {

double linear_fourier(double x, double t, double length, double eta, double p_i, double p_w) {
  const double pi = std::numbers::pi;
  double sum = 0;
  for (int n = 0; n < 100000; ++n) {
    const double m = 2 * n + 1;
    const double decay = m * m * pi * pi * eta * t / (4 * length * length);
    if (decay > 60) break;
    sum += 4 / (m * pi) * std::sin(m * pi * x / (2 * length)) * std::exp(-decay);
  }
  return p_w + (p_i - p_w) * sum;
}

double linear_erfc(double x, double t, double length, double eta, double p_i, double p_w) {
  const double d = 2 * std::sqrt(eta * t);
  double sum = 0;
  for (int n = 0; n < 100000; ++n) {
    const double a = (2 * n * length + x) / d, b = (2 * (n + 1) * length - x) / d;
    if (a > 27) break;  // erfc(27) < 1e-300
    sum += (n % 2 ? -1.0 : 1.0) * (std::erfc(a) + std::erfc(b));
  }
  return p_w + (p_i - p_w) * (1 - sum);
}

double linear_depletion(double x, double t, double length, double eta, double p_i, double p_w) {
  return eta * t / (length * length) < 0.1 ? linear_erfc(x, t, length, eta, p_i, p_w)
                                          : linear_fourier(x, t, length, eta, p_i, p_w);
}

double exponential_integral_e1(double x) {
  if (!(x > 0)) throw std::domain_error("E1(x) needs x > 0");
  const double eps = std::numeric_limits<double>::epsilon();
  if (x <= 1) {
    // E1 = -gamma - ln x - sum_{n>=1} (-x)^n / (n n!)
    double sum = 0, term = 1;
    for (int n = 1; n < 200; ++n) {
      term *= -x / n;
      const double add = term / n;
      sum += add;
      if (std::abs(add) < eps * std::abs(sum)) break;
    }
    return -std::numbers::egamma - std::log(x) - sum;
  }
  // Continued fraction (modified Lentz), as Numerical Recipes' expint for n = 1.
  double b = x + 1, c = 1 / std::numeric_limits<double>::min(), d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double a = -static_cast<double>(i) * i;
    b += 2;
    d = 1 / (a * d + b);
    c = b + a / c;
    const double del = c * d;
    h *= del;
    if (std::abs(del - 1) < eps) break;
  }
  return h * std::exp(-x);
}

double theis_drawdown(double r, double t, double q, double mu, double k, double h, double eta) {
  return q * mu / (4 * std::numbers::pi * k * h) * exponential_integral_e1(r * r / (4 * eta * t));
}

namespace {
// erfcx(z) = exp(z^2) erfc(z): directly below 25, the asymptotic series above (relative error < 1e-12).
double erfcx(double z) {
  if (z < 25) return std::exp(z * z) * std::erfc(z);
  const double y = 1 / (2 * z * z);
  return (1 - y + 3 * y * y - 15 * y * y * y) / (z * std::sqrt(std::numbers::pi));
}
}  // namespace

double advection_dispersion_step(double x, double t, double v, double D) {
  const double w = 2 * std::sqrt(D * t), z2 = (x + v * t) / w;
  return 0.5 * (std::erfc((x - v * t) / w) + std::exp(v * x / D - z2 * z2) * erfcx(z2));
}

}  // namespace reservoir::analytic

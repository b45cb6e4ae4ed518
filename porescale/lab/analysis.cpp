#include "lab/analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/types.h"

namespace porescale::lab {

Line fit_line(const double* x, const double* y, size_t n) {
  if (n < 2) throw Error("fit_line: need at least 2 points");
  double mx = 0.0, my = 0.0;
  for (size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
    syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 0.0)) throw Error("fit_line: all x values are equal");
  Line l;
  l.slope = sxy / sxx;
  l.intercept = my - l.slope * mx;
  l.r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : 1.0;
  return l;
}

namespace {

// Least-squares y = c0 + c1 (x - x0) + c2 (x - x0)^2 over the points `idx` (a straight line for
// two), by the normal equations and Cramer's rule on scaled offsets.
struct Quadratic {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
};
Quadratic fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, const std::vector<size_t>& idx, double x0) {
  Quadratic f;
  if (idx.size() == 2) {
    f.c1 = (y[idx[1]] - y[idx[0]]) / (x[idx[1]] - x[idx[0]]);
    f.c0 = y[idx[0]] + f.c1 * (x0 - x[idx[0]]);
    return f;
  }
  double scale = 0.0;
  for (size_t k : idx) scale = std::max(scale, std::abs(x[k] - x0));
  double m[5] = {0, 0, 0, 0, 0}, v[3] = {0, 0, 0};  // sums of d^0..d^4 and of y d^0..d^2
  for (size_t k : idx) {
    const double d = (x[k] - x0) / scale;
    double p = 1.0;
    for (int q = 0; q < 5; ++q, p *= d) {
      m[q] += p;
      if (q < 3) v[q] += p * y[k];
    }
  }
  const auto det3 = [](double a, double b, double c, double d, double e, double g, double h, double i, double j) {
    return a * (e * j - g * i) - b * (d * j - g * h) + c * (d * i - e * h);
  };
  const double det = det3(m[0], m[1], m[2], m[1], m[2], m[3], m[2], m[3], m[4]);
  if (!(std::abs(det) > 0.0)) throw Error("triaxial analysis: degenerate points in the modulus window");
  f.c0 = det3(v[0], m[1], m[2], v[1], m[2], m[3], v[2], m[3], m[4]) / det;
  f.c1 = det3(m[0], v[0], m[2], m[1], v[1], m[3], m[2], v[2], m[4]) / det / scale;
  f.c2 = det3(m[0], m[1], v[0], m[1], m[2], v[1], m[2], m[3], v[2]) / det / (scale * scale);
  return f;
}

}  // namespace

TriaxialResult analyse_triaxial(const TriaxialCurve& c, const TriaxialOptions& o) {
  const auto& e = c.axial_strain;
  const auto& s = c.deviatoric_stress;
  const size_t n = e.size();
  if (s.size() != n) throw Error(fmt::format("triaxial analysis: {} strains but {} stresses", n, s.size()));
  if (!c.radial_strain.empty() && c.radial_strain.size() != n)
    throw Error(fmt::format("triaxial analysis: {} axial but {} radial strains", n, c.radial_strain.size()));
  if (n < 3) throw Error(fmt::format("triaxial analysis: curve has {} points, need at least 3", n));
  for (size_t k = 1; k < n; ++k)
    if (!(e[k] > e[k - 1])) throw Error(fmt::format("triaxial analysis: axial strain does not increase at point {}", k));

  TriaxialResult r;
  const size_t ip = static_cast<size_t>(std::max_element(s.begin(), s.end()) - s.begin());
  r.peak_Pa = s[ip];
  r.strain_at_peak = e[ip];
  if (!(r.peak_Pa > 0.0)) throw Error("triaxial analysis: the deviatoric stress never becomes positive");

  // Tangent values at modulus_fraction of the peak, on the pre-peak branch: at the first crossing.
  const double target = o.modulus_fraction * r.peak_Pa;
  size_t ic = 0;
  while (ic < ip && s[ic + 1] < target) ++ic;
  if (ic >= ip) throw Error("triaxial analysis: no pre-peak point below the modulus fraction of the peak");
  const double w = (target - s[ic]) / (s[ic + 1] - s[ic]);
  const double e0 = e[ic] + w * (e[ic + 1] - e[ic]);
  std::vector<size_t> idx;
  for (size_t k = 0; k <= ip; ++k)
    if (std::abs(s[k] - target) <= o.modulus_window * r.peak_Pa) idx.push_back(k);
  if (idx.size() < 3) idx = {ic, ic + 1};
  // the crossing itself on the fitted curve (c2 d^2 + c1 d = target - c0, the root near e0)
  const Quadratic fs = fit_quadratic(e, s, idx, e0);
  const double gap = target - fs.c0, disc = fs.c1 * fs.c1 + 4.0 * fs.c2 * gap;
  const double d = disc > 0.0 && fs.c1 > 0.0 ? 2.0 * gap / (fs.c1 + std::sqrt(disc)) : 0.0;
  r.youngs_Pa = fs.c1 + 2.0 * fs.c2 * d;
  if (c.radial_strain.empty()) {
    r.poisson = std::numeric_limits<double>::quiet_NaN();
  } else {
    const Quadratic fr = fit_quadratic(e, c.radial_strain, idx, e0);
    r.poisson = -(fr.c1 + 2.0 * fr.c2 * d);
  }

  // Residual stage: the mean over the tail of the strain range, after the peak.
  const double e_tail = e[n - 1] - o.residual_tail * (e[n - 1] - e[0]);
  double sum = 0.0;
  size_t count = 0;
  for (size_t k = ip + 1; k < n; ++k)
    if (e[k] >= e_tail) {
      sum += s[k];
      ++count;
    }
  r.residual_Pa = count ? sum / static_cast<double>(count) : r.peak_Pa;
  r.strain_at_residual = r.strain_at_peak;
  const double drop = r.peak_Pa - r.residual_Pa;
  if (count == 0 || !(drop > 0.0)) return r;  // no post-peak stage: not brittle by Eq. 5.1
  size_t ir = ip + 1;
  while (ir < n - 1 && s[ir] > r.residual_Pa + o.residual_band * drop) ++ir;
  r.post_peak = true;
  r.strain_at_residual = e[ir];
  r.k_ac_Pa = std::abs((r.peak_Pa - s[ir]) / (e[ir] - e[ip]));
  r.bi_p1 = drop / r.peak_Pa;
  r.bi_p2 = std::clamp(std::log10(r.k_ac_Pa / 1e6) / 10.0, 0.0, 1.0);
  r.bi_p = r.bi_p1 * r.bi_p2;
  return r;
}

MohrCoulomb fit_mohr_coulomb(const std::vector<double>& sigma3, const std::vector<double>& sigma1) {
  if (sigma3.size() != sigma1.size()) throw Error("Mohr-Coulomb fit: sigma_3 and sigma_1 differ in length");
  if (sigma3.size() < 2) throw Error("Mohr-Coulomb fit: need peak states at two or more confinements");
  const Line l = fit_line(sigma3.data(), sigma1.data(), sigma3.size());
  if (!(l.slope > 1.0)) throw Error(fmt::format("Mohr-Coulomb fit: slope q = {:.4g} must exceed 1 (strength rising with confinement)", l.slope));
  MohrCoulomb m;
  m.q = l.slope;
  m.ucs_Pa = l.intercept;
  m.friction_angle_rad = std::asin((m.q - 1.0) / (m.q + 1.0));
  m.cohesion_Pa = m.ucs_Pa / (2.0 * std::sqrt(m.q));
  m.r2 = l.r2;
  return m;
}

double porosity_from_strain(double porosity0, double strain_zz) { return (porosity0 - strain_zz) / (1.0 - strain_zz); }

double harmonic_mean_size(const std::vector<double>& sizes, const std::vector<double>& fractions) {
  if (sizes.size() != fractions.size() || sizes.empty()) throw Error("harmonic mean size: need equal, non-empty size and fraction lists");
  double total = 0.0, sum = 0.0;
  for (size_t k = 0; k < sizes.size(); ++k) {
    if (!(sizes[k] > 0.0) || fractions[k] < 0.0) throw Error("harmonic mean size: sizes must be > 0 and fractions >= 0");
    total += fractions[k];
    sum += fractions[k] / sizes[k];
  }
  if (!(total > 0.0)) throw Error("harmonic mean size: fractions sum to zero");
  return total / sum;
}

double kozeny_carman(double size, double phi) {
  if (!(phi > 0.0 && phi < 1.0)) throw Error(fmt::format("Kozeny-Carman: porosity {} must be in (0, 1)", phi));
  return size * size / 150.0 * phi * phi * phi / ((1.0 - phi) * (1.0 - phi));
}

}  // namespace porescale::lab

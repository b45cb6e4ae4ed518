#include "bond/fragments.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace porescale {

FragmentAnalysis fragments(size_t particles, const BondModel& bonds) {
  std::vector<uint32_t> parent(particles);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (size_t b = 0; b < bonds.size(); ++b) {
    const uint32_t x = find(bonds.i()[b]), y = find(bonds.j()[b]);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  FragmentAnalysis f;
  f.label.assign(particles, 0);
  std::vector<uint32_t> id(particles, UINT32_MAX);
  for (size_t p = 0; p < particles; ++p) {
    const uint32_t root = find(static_cast<uint32_t>(p));
    if (id[root] == UINT32_MAX) {
      id[root] = static_cast<uint32_t>(f.size.size());
      f.size.push_back(0);
    }
    f.label[p] = id[root];
    ++f.size[id[root]];
  }
  return f;
}

double harmonic_mean(const std::vector<double>& diameters) {
  if (diameters.empty()) return NAN;
  double sum = 0;
  for (double d : diameters) sum += 1.0 / d;
  return static_cast<double>(diameters.size()) / sum;
}

double harmonic_mean_size(const std::vector<long>& sizes, double element_diameter) {
  std::vector<double> d;
  for (long k : sizes) d.push_back(element_diameter * std::cbrt(static_cast<double>(k)));
  return harmonic_mean(d);
}

std::vector<double> fragment_diameters(const FragmentAnalysis& f, const ParticleStore& p) {
  std::vector<double> cube(f.count(), 0.0);
  for (size_t k = 0; k < p.size(); ++k) cube[f.label[k]] += std::pow(2.0 * p.radius[k], 3);
  for (double& c : cube) c = std::cbrt(c);
  return cube;
}

FragmentDistribution fragment_distribution(const std::vector<double>& diameters, size_t max_classes) {
  FragmentDistribution out;
  out.count = diameters.size();
  out.harmonic_mean_m = harmonic_mean(diameters);
  if (diameters.empty()) return out;
  std::vector<double> sorted(diameters);
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> classes;
  for (double d : sorted)
    if (classes.empty() || d > classes.back() * (1 + 1e-9)) classes.push_back(d);
  if (classes.size() > max_classes && max_classes >= 2) {
    const double lo = sorted.front(), hi = sorted.back();
    classes.clear();
    for (size_t c = 0; c < max_classes; ++c) classes.push_back(lo * std::pow(hi / lo, static_cast<double>(c) / (max_classes - 1)));
    classes.back() = hi;
  }
  double total = 0;
  for (double d : sorted) total += d * d * d;
  double passing = 0;
  size_t next = 0;
  for (double c : classes) {
    while (next < sorted.size() && sorted[next] <= c * (1 + 1e-9)) passing += std::pow(sorted[next++], 3);
    out.size_m.push_back(c);
    out.volume_percent_passing.push_back(100.0 * passing / total);
  }
  out.volume_percent_passing.back() = 100.0;
  return out;
}

}  // namespace porescale

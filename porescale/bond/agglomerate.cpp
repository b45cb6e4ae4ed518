#include "bond/agglomerate.h"

#include <cmath>
#include <numbers>
#include <numeric>

namespace porescale {

PackingSpec hcp_agglomerate(const Vec3& centre, double diameter, int material) {
  const double d = 0.25 * diameter;
  // lattice in units of d; the agglomerate centre at the midpoint of the pair (0,0,0)-(1,0,0)
  const Vec3 offset(0.5, 0.0, 0.0);
  const int n = 4;
  PackingSpec s;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const int jm = ((j % 2) + 2) % 2, km = ((k % 2) + 2) % 2;
        const Vec3 p(i + 0.5 * jm + 0.5 * km, std::sqrt(3.0) / 2 * (j + km / 3.0), std::sqrt(2.0 / 3.0) * k);
        if ((p - offset).norm() > 2.0 + 1e-9) continue;
        s.position.push_back(centre + d * (p - offset));
        s.radius.push_back(0.5 * d);
        s.material.push_back(material);
      }
  return s;
}

PackingSpec core_shell_agglomerate(const Vec3& centre, double diameter, double size_ratio, int material) {
  // D = 2 (R_c + 2 r), r = R_c / r*  ->  R_c = D / (2 (1 + 2 / r*))
  const double core = 0.5 * diameter / (1.0 + 2.0 / size_ratio), r = core / size_ratio, orbit = core + r;
  PackingSpec s;
  s.position.push_back(centre);
  s.radius.push_back(core);
  s.material.push_back(material);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  // the largest count whose Fibonacci points keep the shell spheres apart
  std::vector<Vec3> best;
  for (int count = 1; count < 400; ++count) {
    std::vector<Vec3> pts;
    for (int k = 0; k < count; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / count, rho = std::sqrt(1.0 - z * z), phi = golden * k;
      pts.push_back(orbit * Vec3(rho * std::cos(phi), rho * std::sin(phi), z));
    }
    bool apart = true;
    for (size_t a = 0; a < pts.size() && apart; ++a)
      for (size_t b = a + 1; b < pts.size() && apart; ++b) apart = (pts[a] - pts[b]).norm() >= 2.0 * r * (1 - 1e-12);
    if (apart) best = pts;
  }
  for (const Vec3& p : best) {
    s.position.push_back(centre + p);
    s.radius.push_back(r);
    s.material.push_back(material);
  }
  return s;
}

FragmentAnalysis fragments(size_t particles, const BondModel& bonds) {
  std::vector<uint32_t> parent(particles);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (size_t b = 0; b < bonds.size(); ++b) {
    const uint32_t x = find(bonds.i[b]), y = find(bonds.j[b]);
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

}  // namespace porescale

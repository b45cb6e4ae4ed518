#include "pack/agglomerate.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace porescale {

PackingSpec hcp_agglomerate(const Vec3& centre, double diameter, int material) {
  const double d = 0.25 * diameter;
  // lattice in units of d; the agglomerate centre off the sites at (0, 5/12 sqrt(3)/2, 2/3 sqrt(2/3))
  // (5/12 of a row spacing, 2/3 of a layer spacing): 46 sites within 2, 173 nearest-neighbour pairs
  const Vec3 offset(0.0, 5.0 / 12.0 * std::sqrt(3.0) / 2, 2.0 / 3.0 * std::sqrt(2.0 / 3.0));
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

namespace {

// A ring of `count` shell centres at polar angle `polar` (rad) and azimuth `phase` + 2 pi k / count
// on the sphere of radius `orbit` about the core, in units of the shell radius.
struct ShellRing {
  int count;
  double polar, phase;
};

std::vector<Vec3> ring_centres(double orbit, const std::vector<ShellRing>& rings) {
  std::vector<Vec3> c;
  for (const ShellRing& r : rings)
    for (int k = 0; k < r.count; ++k) {
      const double phi = r.phase + 2 * std::numbers::pi * k / r.count;
      c.push_back(orbit * Vec3(std::sin(r.polar) * std::cos(phi), std::sin(r.polar) * std::sin(phi), std::cos(r.polar)));
    }
  return c;
}

// Polar angle at which `count` shell spheres of unit radius on the orbit touch their ring
// neighbours: orbit sin(polar) sin(pi / count) = 1.
double touching_ring_polar(double orbit, int count) { return std::asin(1.0 / (orbit * std::sin(std::numbers::pi / count))); }

// Table A.2 layouts, shell radius 1, core radius r*, orbit r* + 1 (every shell subgrain touches the core).
std::vector<Vec3> table_a2_shell(double ratio) {
  const double pi = std::numbers::pi, deg = pi / 180, orbit = ratio + 1;
  if (std::abs(ratio - 2) < 1e-9) {
    // 25 = 5 rings of 5; the polar rings close (5 + 5 shell-shell contacts), the rest keep a gap
    // >= 0.14 r to every neighbour -> 25 + 10 = 35 bonds
    const double t = touching_ring_polar(orbit, 5);
    return ring_centres(orbit, {{5, t, 0}, {5, 67 * deg, 36 * deg}, {5, 90 * deg, 0}, {5, 113 * deg, 36 * deg}, {5, pi - t, 0}});
  }
  if (std::abs(ratio - 4) < 1e-9) {
    // 59 = 2 poles + closed rings of 11 (11 + 11 contacts) + staggered rings of 11 + equator of 13,
    // gaps >= 0.106 r elsewhere -> 59 + 22 = 81 bonds
    const double t = touching_ring_polar(orbit, 11), s = 65.6 * deg, step = pi / 11;
    return ring_centres(orbit, {{1, 0, 0}, {1, pi, 0}, {11, t, 0}, {11, pi - t, step}, {11, s, step}, {11, pi - s, 2 * step},
                                {13, pi / 2, 0}});
  }
  // r* = 1: at most 12 equal spheres touch a third (kissing number), so 17 cannot.  Inner layer:
  // 11 icosahedron vertices on the orbit 2 (edge 2.10, none touching), the twelfth (0, 1, phi)
  // left out and two of its neighbours that are neighbours of each other turned towards it until
  // they touch (1 contact); outer layer: 6 subgrains each seated on a face of the inner layer
  // (touching its 3 vertices), faces taken in index order, a seat skipped when it would come
  // within 2 (1 + 0.02) of one taken -> 1 + 11 + 6 = 18 subgrains, 11 + 1 + 6 x 3 = 30 bonds.
  const double phi = 0.5 * (1 + std::sqrt(5.0));
  std::vector<Vec3> ico;
  for (int a : {1, -1})
    for (int b : {1, -1}) {
      ico.emplace_back(0, a, b * phi);
      ico.emplace_back(a, b * phi, 0);
      ico.emplace_back(b * phi, 0, a);
    }
  for (Vec3& v : ico) v *= orbit / v.norm();
  const Vec3 hole = ico[0];
  std::vector<Vec3> shell(ico.begin() + 1, ico.end());
  // shell[0] = (1, phi, 0) and shell[1] = (phi, 0, 1) (normalised) neighbour the hole and each other
  auto turned = [&](const Vec3& p, double angle) -> Vec3 {
    const Vec3 a = p.normalized(), towards = (hole.normalized() - a.dot(hole.normalized()) * a).normalized();
    return orbit * (std::cos(angle) * a + std::sin(angle) * towards);
  };
  double lo = 0, hi = 0.5;  // rad; bisection on |shell[0] - shell[1]| = 2
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((turned(shell[0], mid) - turned(shell[1], mid)).norm() > 2 ? lo : hi) = mid;
  }
  shell[0] = turned(shell[0], lo);
  shell[1] = turned(shell[1], lo);
  std::vector<Vec3> seats;
  const size_t n = shell.size();
  for (size_t a = 0; a < n && seats.size() < 6; ++a)
    for (size_t b = a + 1; b < n && seats.size() < 6; ++b)
      for (size_t c = b + 1; c < n && seats.size() < 6; ++c) {
        const Vec3 &A = shell[a], &B = shell[b], &C = shell[c];
        if ((A - B).norm() > 2.4 || (A - C).norm() > 2.4 || (B - C).norm() > 2.4) continue;  // not a face
        // the point at distance 2 from A, B and C outside the face: circumcentre + height x normal
        const Vec3 u = A - C, v = B - C, w = u.cross(v);
        const Vec3 circumcentre = C + (u.squaredNorm() * v - v.squaredNorm() * u).cross(w) / (2 * w.squaredNorm());
        const double height = std::sqrt(4.0 - (A - circumcentre).squaredNorm());
        const Vec3 normal = w.normalized() * (w.dot(circumcentre) > 0 ? 1.0 : -1.0), seat = circumcentre + height * normal;
        bool clear = seat.norm() >= 2;
        for (const Vec3& q : seats) clear = clear && (q - seat).norm() >= 2 * 1.02;
        for (const Vec3& q : shell) clear = clear && (q - seat).norm() >= 2 * (1 - 1e-9);
        if (clear) seats.push_back(seat);
      }
  shell.insert(shell.end(), seats.begin(), seats.end());
  return shell;
}

}  // namespace

PackingSpec core_shell_agglomerate(const Vec3& centre, double diameter, double size_ratio, int material) {
  // built in units of the shell radius r (core radius r*), then scaled so the outermost surface
  // lies at D/2
  const double orbit = size_ratio + 1;
  std::vector<Vec3> shell;
  if (std::abs(size_ratio - 1) < 1e-9 || std::abs(size_ratio - 2) < 1e-9 || std::abs(size_ratio - 4) < 1e-9) {
    shell = table_a2_shell(size_ratio);
  } else {
    // the largest count whose Fibonacci-spiral points keep the shell spheres apart
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int count = 1; count < 400; ++count) {
      std::vector<Vec3> pts;
      for (int k = 0; k < count; ++k) {
        const double z = 1.0 - 2.0 * (k + 0.5) / count, rho = std::sqrt(1.0 - z * z), phi = golden * k;
        pts.push_back(orbit * Vec3(rho * std::cos(phi), rho * std::sin(phi), z));
      }
      bool apart = true;
      for (size_t a = 0; a < pts.size() && apart; ++a)
        for (size_t b = a + 1; b < pts.size() && apart; ++b) apart = (pts[a] - pts[b]).norm() >= 2.0 * (1 - 1e-12);
      if (apart) shell = pts;
    }
  }
  double extent = size_ratio;
  for (const Vec3& p : shell) extent = std::max(extent, p.norm() + 1.0);
  const double r = 0.5 * diameter / extent;
  PackingSpec s;
  s.position.push_back(centre);
  s.radius.push_back(size_ratio * r);
  s.material.push_back(material);
  for (const Vec3& p : shell) {
    s.position.push_back(centre + r * p);
    s.radius.push_back(r);
    s.material.push_back(material);
  }
  return s;
}

}  // namespace porescale

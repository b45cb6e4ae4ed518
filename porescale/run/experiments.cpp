#include "run/experiments.h"

#include <chrono>
#include <cmath>
#include <random>

#include "core/simulation.h"
#include "wall/wall.h"

namespace porescale {

ImpactResult normal_impact(const ImpactSetup& s) {
  Simulation sim;
  const int mat = sim.materials().add(s.material);
  sim.set_contact_law(s.law);
  sim.settings().safety = s.safety;
  sim.settings().sort_interval = 0;
  const double r = s.radius, v = s.speed;
  if (s.wall) {
    sim.particles().add(Vec3(0, 0, r * 1.001), r, mat, sim.materials(), Vec3(0, 0, -v));
    auto w = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3(0, 0, 1));
    w->material = mat;
    w->name = "floor";
    sim.add_wall(std::move(w));
  } else {
    sim.particles().add(Vec3(-r * 1.001, 0, 0), r, mat, sim.materials(), Vec3(0.5 * v, 0, 0));
    sim.particles().add(Vec3(r * 1.001, 0, 0), r, mat, sim.materials(), Vec3(-0.5 * v, 0, 0));
  }
  const auto t0 = std::chrono::steady_clock::now();
  sim.initialize();
  ImpactResult res;
  res.dt = sim.dt();
  double t_start = -1, t_end = -1;
  const auto& P = sim.particles();
  for (long k = 0; k < 100000000 && t_end < 0; ++k) {
    sim.step();
    const double overlap = s.wall ? P.radius[0] - P.position[0].z() : 2 * r - (P.position[1] - P.position[0]).norm();
    if (overlap > 0 && t_start < 0) t_start = sim.time() - overlap / v;  // back to the first touch
    res.peak_overlap = std::max(res.peak_overlap, overlap);
    if (t_start >= 0 && overlap <= 0) {
      const double vs = s.wall ? P.velocity[0].z() : (P.velocity[1] - P.velocity[0]).x();
      t_end = sim.time() + overlap / vs;  // back to the separation
      res.rebound_speed = vs;
    }
  }
  res.duration = t_end - t_start;
  res.steps = sim.steps();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

GasResult wall_box_gas(const GasSetup& s) {
  Simulation sim;
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.25;
  m.friction = 0.0;
  m.restitution = 1.0;
  const int mat = sim.materials().add(m);
  sim.set_contact_law("hertz_mindlin");
  sim.settings().safety = s.safety;
  sim.settings().skin = s.skin;
  std::mt19937_64 rng(s.seed);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  auto gauss = [&] { return std::sqrt(-2.0 * std::log(1.0 - u())) * std::cos(2.0 * M_PI * u()); };
  const int n = s.per_side;
  const double half_lattice = 0.5 * (n - 1) * s.spacing;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x = Vec3(i * s.spacing, j * s.spacing, k * s.spacing) - Vec3::Constant(half_lattice) +
                       0.04 * s.spacing * Vec3(2 * u() - 1, 2 * u() - 1, 2 * u() - 1);
        const double radius = 0.9e-3 + 0.2e-3 * u();
        const Vec3 v = s.speed * Vec3(gauss(), gauss(), gauss());
        sim.particles().add(x, radius, mat, sim.materials(), v);
      }
  const double half = 0.5 * n * s.spacing;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      Vec3 normal = Vec3::Zero();
      normal[axis] = -side;
      auto w = std::make_unique<PlaneWall>(side * half * Vec3::Unit(axis), normal);
      w->material = mat;
      sim.add_wall(std::move(w));
    }
  const auto t0 = std::chrono::steady_clock::now();
  sim.initialize();
  auto energy = [&] { return sim.translational_energy() + sim.rotational_energy() + sim.elastic_energy(); };
  const double e0 = energy();
  GasResult res;
  res.dt = sim.dt();
  const long builds0 = sim.neighbor_builds();
  for (long k = 0; k < s.steps; ++k) {
    sim.step();
    if (k % 10 == 0 || k == s.steps - 1) res.max_relative_drift = std::max(res.max_relative_drift, std::abs(energy() - e0) / e0);
  }
  res.steps = s.steps;
  res.neighbour_builds = sim.neighbor_builds() - builds0;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace porescale

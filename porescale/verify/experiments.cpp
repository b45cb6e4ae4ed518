#include "verify/experiments.h"

#include <chrono>
#include <cmath>
#include <random>

#include "engine/simulation.h"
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

namespace {

// Builds the oblique impact with the sphere(s) `gap` (m) from touching.
void build_oblique(Simulation& sim, const ObliqueImpactSetup& o, double gap) {
  const ImpactSetup& s = o.impact;
  const int mat = sim.materials().add(s.material);
  sim.set_contact_law(s.law);
  sim.settings().safety = s.safety;
  sim.settings().sort_interval = 0;
  sim.settings().limit_damping = s.limit_damping;
  const double r = s.radius, th = o.angle_deg * M_PI / 180.0;
  const double vn = s.speed * std::cos(th), vt = s.speed * std::sin(th);
  if (s.wall) {
    sim.particles().add(Vec3(0, 0, r + gap), r, mat, sim.materials(), Vec3(vt, 0, -vn));
    auto w = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3(0, 0, 1));
    w->material = mat;
    w->name = "floor";
    sim.add_wall(std::move(w));
  } else {
    const Vec3 v(0.5 * vn, 0.5 * vt, 0);
    sim.particles().add(Vec3(-(r + 0.5 * gap), 0, 0), r, mat, sim.materials(), v);
    sim.particles().add(Vec3(r + 0.5 * gap, 0, 0), r, mat, sim.materials(), -v);
  }
}

// Tangential spring history rotated into the plane normal to n, its length kept (as contact_force).
Vec3 rotated_history(const Vec3& h, const Vec3& n) {
  const Vec3 p = h - h.dot(n) * n;
  const double p2 = p.squaredNorm();
  return p2 > 0.0 ? p * std::sqrt(h.squaredNorm() / p2) : p;
}

}  // namespace

ObliqueImpactResult oblique_impact(const ObliqueImpactSetup& o) {
  const ImpactSetup& s = o.impact;
  double dt;
  {
    Simulation probe;  // the time step depends on materials and radii only
    build_oblique(probe, o, s.radius);
    probe.initialize();
    dt = probe.dt();
  }
  const double th = o.angle_deg * M_PI / 180.0;
  const double vn = s.speed * std::cos(th);
  Simulation sim;
  build_oblique(sim, o, vn * dt * (1.0 + o.first_contact));
  const auto t0 = std::chrono::steady_clock::now();
  sim.initialize();
  const auto& P = sim.particles();
  const long i = sim.index_of(0), j = s.wall ? -1 : sim.index_of(1);
  // contact frame at first touch: n into sphere i, t along the relative tangential velocity
  const Vec3 n0 = s.wall ? Vec3(0, 0, 1) : Vec3(-1, 0, 0), t0v = s.wall ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 roll = n0.cross(t0v);
  const double mu = s.material.friction, r = s.radius;
  const Vec3 v0 = P.velocity[i];
  ObliqueImpactResult res;
  res.dt = sim.dt();
  const Vec3 rel0 = s.wall ? P.velocity[i] : Vec3(P.velocity[i] - P.velocity[j]);
  res.normal_before = -rel0.dot(n0);
  res.tangential_before = rel0.dot(t0v);
  res.slip_before = res.tangential_before;
  Vec3 h_prev = Vec3::Zero();
  bool touched = false;
  for (long k = 0; k < 10000000; ++k) {
    sim.step();
    // the one contact: its endpoints (i', j'), history, force on i'
    long a = i, b = j;
    const Vec3* h = nullptr;
    if (s.wall) {
      if (sim.walls()[0]->contacts > 0) h = &sim.walls()[0]->history[i];
    } else {
      const auto& pl = sim.pairs();
      for (size_t q = 0; q < pl.size(); ++q)
        if (pl.touching[q]) { a = pl.i[q]; b = pl.j[q]; h = &pl.history[q]; }
    }
    if (!h) {
      if (touched) break;
      continue;
    }
    touched = true;
    ++res.contact_steps;
    // half-step velocities (what the law saw): v - dt/2 F/m (no other force acts)
    auto half_v = [&](long p) { return Vec3(P.velocity[p] - 0.5 * sim.dt() * P.force[p] * P.inv_mass[p]); };
    auto half_w = [&](long p) { return Vec3(P.angular_velocity[p] - 0.5 * sim.dt() * P.torque[p] * P.inv_inertia[p]); };
    Vec3 n, u;
    if (s.wall) {
      n = Vec3(0, 0, 1);
      const double lever = P.radius[a] - 0.5 * (P.radius[a] - P.position[a].z());
      u = half_v(a) - lever * half_w(a).cross(n);
    } else {
      const Vec3 d = P.position[a] - P.position[b];
      n = d.normalized();
      const double overlap = P.radius[a] + P.radius[b] - d.norm();
      const double la = P.radius[a] - 0.5 * overlap, lb = P.radius[b] - 0.5 * overlap;
      u = half_v(a) - half_v(b) - (la * half_w(a) + lb * half_w(b)).cross(n);
    }
    u -= u.dot(n) * n;
    const Vec3& f = P.force[a];
    const double f_n = f.dot(n);
    const Vec3 f_t = f - f_n * n;
    const double cap = mu * std::abs(f_n);
    if (f_n < 0.0) res.tensile_impulse += sim.dt() * f_n;
    const Vec3 trial = rotated_history(h_prev, n) + u * sim.dt();
    const Vec3 slip = trial - *h;
    h_prev = *h;
    if (cap > 0.0) res.max_friction_ratio = std::max(res.max_friction_ratio, f_t.norm() / cap);
    const bool slid = slip.norm() > 1e-9 * trial.norm() && slip.norm() > 0.0;
    if (!slid && cap > 0.0 && f_t.norm() >= cap * (1.0 - 1e-12)) res.capped_stick_impulse += sim.dt() * f_t.norm();
    if (slid) {
      ++res.sliding_steps;
      if (cap > 0.0) res.max_slip_work = std::max(res.max_slip_work, f_t.dot(slip) / (cap * slip.norm()));
      if (h->norm() > 0.0) res.max_spring_slip = std::max(res.max_spring_slip, -h->dot(slip) / (h->norm() * slip.norm()));
    }
    // the slip velocity in the frame of sphere i (a == i unless the pair list holds it as j)
    const Vec3 u_i = a == i ? u : Vec3(-u);
    const Vec3 ft_i = a == i ? f_t : Vec3(-f_t);
    if (u_i.dot(t0v) > 0.0 && ft_i.norm() > 0.0)
      res.max_slip_power = std::max(res.max_slip_power, ft_i.dot(u_i) / (ft_i.norm() * u_i.norm()));
  }
  const Vec3 rel = s.wall ? P.velocity[i] : Vec3(P.velocity[i] - P.velocity[j]);
  res.normal_after = rel.dot(n0);
  res.tangential_after = rel.dot(t0v);
  res.spin_i = r * P.angular_velocity[i].dot(roll);
  res.spin_j = s.wall ? 0.0 : r * P.angular_velocity[j].dot(roll);
  res.slip_after = res.tangential_after - res.spin_i - res.spin_j;
  const Vec3 impulse = P.mass[i] * (P.velocity[i] - v0);
  res.normal_impulse = impulse.dot(n0);
  res.tangential_impulse = -impulse.dot(t0v);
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

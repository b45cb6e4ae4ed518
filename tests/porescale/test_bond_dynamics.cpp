// Bonded structures (bond/bond_model.h) in the engine.
//
// 1. Cantilever: a straight chain of 11 spheres (R = 1 mm, 10 bonds, L0 = 2 mm), sphere 0
//    clamped, tip load P.  Euler-Bernoulli: tip deflection P L^3 / (3 E_b J_b), L = 10 L0
//    (Timoshenko & Gere).  The static equilibrium K d = P is solved directly: K assembled from the
//    engine's bond pass and per-particle gather by central differences (60 degrees of freedom).
//    Tolerance 3% (the issue's).  The chain of rigid spheres with joints at the bond midpoints
//    deflects P L0^3/(E J) (N^3/3 - N/12) + N P / k_s: 0.25% below the continuum beam for N = 10.
// 2. Energy: an undamped bonded lattice (4x4x4 jittered spheres with 1% gaps, so no contact
//    touches) vibrating from random velocities; total energy kinetic + rotational + bond.  Velocity
//    Verlet is symplectic: bounded error, no drift.  Drift = |mean E over the last 1000 steps -
//    mean E over the first 1000| / E0 < 1e-4 over 10^4 steps (the issue's), automatic step.
// 3. Stiff bonds (E_b = 40 GPa, seed Table A.1) with the automatic step stay stable and bounded
//    (energy within 5% after 4000 steps); with the contact-only step (what the engine chose before
//    bonds counted) the same lattice blows up, which shows the bound is what keeps it stable.
// 4. Damping (seed Eqs. 2.55-2.56, 2.59-2.60 as c = 2 D sqrt(k m_r), 2 D sqrt(k I_r)): two free
//    bonded spheres (a 1% gap keeps the contact law out) oscillating axially, and in twist, are
//    damped oscillators of ratio D: logarithmic decrement between successive peaks
//    2 pi D / sqrt(1 - D^2) (D = 0.05), tolerance 2% (the step resolves a period in ~100 steps).
// 5. Threads: a cemented block crushed by a moving plane wall (bonds break, contacts act, spatial
//    re-sorts renumber the particles) gives bit-identical states with 1 and 2 threads.
// 6. Re-sort: the bonds follow the renumbered particles in index order, same forces (below).
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <random>

#include "bond/bond_model.h"
#include "engine/simulation.h"
#include "wall/wall.h"

using namespace porescale;

namespace {

BondValues bond_values(double youngs, double damping = 0.0) {
  BondValues v;
  v.youngs = youngs;
  v.shear_modulus = youngs;  // bond k_T/k_N = 1 (seed Table 5.1)
  v.lambda = 0.5;
  v.tensile_strength = 20e6;
  v.shear_strength = 80e6;
  v.damping = damping;
  return v;
}

Material sand(double youngs = 4e9) {
  Material m;
  m.name = "sand";
  m.density = 2650;
  m.youngs = youngs;
  m.friction = 0.5;
  m.restitution = 0.5;
  return m;
}

Quat turn(const Vec3& phi) {
  const double a = phi.norm();
  return a > 0 ? Quat(Eigen::AngleAxisd(a, phi / a)) : Quat::Identity();
}

}  // namespace

TEST(BondedStructures, CantileverTipDeflectionMatchesEulerBernoulli) {
  const int n = 11;
  const double R = 1e-3, E = 4e9, P = 1e-3;  // N
  MaterialTable mats;
  mats.add(sand());
  ParticleStore p;
  for (int k = 0; k < n; ++k) p.add(Vec3(2 * R * k, 0, 0), R, 0, mats);
  BondModel bonds;
  for (int k = 0; k + 1 < n; ++k) bonds.add(p, k, k + 1, bond_values(E));
  bonds.build_layout(n);
  // generalized forces of the free spheres 1..n-1 (6 per sphere) at displacement d
  const int dof = 6 * (n - 1);
  auto forces = [&](const Eigen::VectorXd& d) {
    ParticleStore q = p;
    for (int k = 1; k < n; ++k) {
      q.position[k] += d.segment<3>(6 * (k - 1));
      q.orientation[k] = turn(d.segment<3>(6 * (k - 1) + 3)) * q.orientation[k];
    }
    bonds.pass(q);
    Eigen::VectorXd f(dof);
    for (int k = 1; k < n; ++k) {
      Vec3 F = Vec3::Zero(), T = Vec3::Zero();
      bonds.gather(k, F, T);
      f.segment<3>(6 * (k - 1)) = F;
      f.segment<3>(6 * (k - 1) + 3) = T;
    }
    return f;
  };
  Eigen::MatrixXd K(dof, dof);
  for (int c = 0; c < dof; ++c) {
    const double h = (c % 6) < 3 ? 1e-9 : 1e-6;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(dof);
    d[c] = h;
    const Eigen::VectorXd fp = forces(d);
    d[c] = -h;
    K.col(c) = -(fp - forces(d)) / (2 * h);
  }
  Eigen::VectorXd load = Eigen::VectorXd::Zero(dof);
  load[6 * (n - 2) + 1] = P;  // tip, +y
  // linear solution, then modified-Newton steps for the (tiny) geometric nonlinearity: the axial
  // stiffness is ~1e4 x the cantilever's, so second-order axial mismatches of the joints matter
  const auto lu = K.fullPivLu();
  Eigen::VectorXd d = lu.solve(load);
  for (int it = 0; it < 20; ++it) d += lu.solve(forces(d) + load);
  const double tip = d[6 * (n - 2) + 1];
  const double Rb = 0.5 * R, J = M_PI * std::pow(Rb, 4) / 4, L = 2 * R * (n - 1);
  const double euler_bernoulli = P * L * L * L / (3 * E * J);
  std::printf("cantilever: tip deflection %.6e m, Euler-Bernoulli %.6e m, rel. error %.3e\n", tip, euler_bernoulli,
              tip / euler_bernoulli - 1);
  EXPECT_LT(std::abs(tip / euler_bernoulli - 1), 0.03);
  // and the equilibrium really is one: residual of the bond forces at d
  const double residual = (forces(d) + load).norm();
  std::printf("cantilever: equilibrium residual %.2e N (load %.2e N)\n", residual, P);
  EXPECT_LT(residual, 1e-6 * P);
}

namespace {

struct Lattice {
  Simulation sim;
  Lattice(double youngs, uint64_t seed, double speed, bool bonded = true) {
    sim.materials().add(sand(1e9));
    sim.set_contact_law("hertz_mindlin");
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> radius(0.97e-3, 1.0e-3), jitter(-0.003, 0.003);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 4; ++c)
          sim.particles().add(2.02e-3 * Vec3(a + jitter(rng), b + jitter(rng), c + jitter(rng)), radius(rng), 0, sim.materials(),
                              speed * Vec3(gauss(rng), gauss(rng), gauss(rng)), (speed / 1e-3) * Vec3(gauss(rng), gauss(rng), gauss(rng)));
    if (!bonded) return;
    const size_t made = sim.bonds().cement(sim.particles(), 0.15e-3, [&](uint32_t, uint32_t) { return bond_values(youngs); });
    EXPECT_GE(made, 144u);  // the 3 x 4 x 4 x 3 lattice neighbours
  }
  double energy() const { return sim.translational_energy() + sim.rotational_energy() + sim.elastic_energy() + sim.bond_energy(); }
};

}  // namespace

TEST(BondedStructures, UndampedLatticeConservesEnergy) {
  omp_set_num_threads(1);
  Lattice l(4e9, 3, 0.05);
  l.sim.initialize();
  const double e0 = l.energy();
  const long steps = 10000, window = 1000;
  double first = 0, last = 0, worst = 0;
  for (long s = 0; s < steps; ++s) {
    l.sim.step();
    const double e = l.energy();
    worst = std::max(worst, std::abs(e - e0) / e0);
    if (s < window) first += e / window;
    if (s >= steps - window) last += e / window;
  }
  const double drift = std::abs(last - first) / e0;
  std::printf("bonded lattice: %zu bonds, dt %.3g s (%s), drift %.2e, max |E - E0|/E0 %.2e, bond share of E %.2f, touching %ld\n",
              l.sim.bond_model()->size(), l.sim.dt(), l.sim.time_scale().limit.c_str(), drift, worst, l.sim.bond_energy() / e0,
              l.sim.touching_pairs());
  EXPECT_LT(drift, 1e-4);
  EXPECT_GT(l.sim.bond_energy(), 0.1 * e0) << "the bonds must be loaded";
  EXPECT_EQ(l.sim.touching_pairs(), 0) << "contacts would add their own (conservative) energy; the scene keeps them apart";
  EXPECT_EQ(l.sim.bond_model()->breaks().size(), 0u);
}

TEST(BondedStructures, StiffBondsStableWithAutomaticStep) {
  omp_set_num_threads(1);
  double contact_dt = 0;
  {
    Lattice l(40e9, 5, 0.05);
    l.sim.initialize();
    const double e0 = l.energy();
    for (int s = 0; s < 4000; ++s) l.sim.step();
    const double rel = std::abs(l.energy() - e0) / e0;
    std::printf("E_b = 40 GPa: automatic dt %.3g s (%s); |E - E0|/E0 after 4000 steps %.2e\n", l.sim.dt(),
                l.sim.time_scale().limit.c_str(), rel);
    EXPECT_LT(rel, 0.05);
    EXPECT_NE(l.sim.time_scale().limit.find("bonds"), std::string::npos) << "the bonds must set the step";
  }
  {
    Lattice contacts_only(40e9, 5, 0.05, false);
    contacts_only.sim.initialize();
    contact_dt = contacts_only.sim.dt();
  }
  Lattice l(40e9, 5, 0.05);
  l.sim.settings().dt = contact_dt;
  EXPECT_THROW(l.sim.initialize(), Error) << "a scene may not exceed the automatic (bond) step";
  // forced past the check (as the engine did before bonds counted): unstable
  l.sim.settings().dt = 0;
  l.sim.initialize();
  const double e0 = l.energy();
  l.sim.resume(0.0, 0, contact_dt);
  bool blew_up = false;
  try {
    for (int s = 0; s < 4000 && !blew_up; ++s) {
      l.sim.step();
      blew_up = !(l.energy() < 10 * e0);
    }
  } catch (const InstabilityError&) {
    blew_up = true;
  }
  std::printf("E_b = 40 GPa with the contact-only step %.3g s: %s\n", contact_dt, blew_up ? "blows up" : "stable");
  EXPECT_TRUE(blew_up) << "the contact-only step should be too large for 40 GPa bonds (else this test shows nothing)";
}

TEST(BondedStructures, DampingRatioGivesLogarithmicDecrement) {
  omp_set_num_threads(1);
  const double D = 0.05, expected = 2 * M_PI * D / std::sqrt(1 - D * D);
  for (const char* mode : {"axial", "twist"}) {
    Simulation sim;
    sim.materials().add(sand(1e9));
    sim.set_contact_law("hertz_mindlin");
    sim.settings().safety = 0.05;
    const double R = 1e-3;
    sim.particles().add(Vec3::Zero(), R, 0, sim.materials());
    sim.particles().add(Vec3(2.02 * R, 0, 0), R, 0, sim.materials());
    sim.bonds().cement(sim.particles(), 0.05 * R, [&](uint32_t, uint32_t) { return bond_values(4e9, D); });
    ASSERT_EQ(sim.bond_model()->size(), 1u);
    if (std::string(mode) == "axial") {
      sim.particles().velocity[0] = Vec3(-0.01, 0, 0);
      sim.particles().velocity[1] = Vec3(0.01, 0, 0);
    } else {
      sim.particles().angular_velocity[0] = Vec3(-10, 0, 0);
      sim.particles().angular_velocity[1] = Vec3(10, 0, 0);
    }
    sim.initialize();
    auto deformation = [&] {
      const ParticleStore& P = sim.particles();
      if (std::string(mode) == "axial") return (P.position[1] - P.position[0]).norm() - 2.02 * R;
      return rotation_vector(P.orientation[1] * P.orientation[0].conjugate()).x();
    };
    std::vector<double> peaks;
    double prev2 = 0, prev = deformation();
    for (int s = 0; s < 4000 && peaks.size() < 4; ++s) {
      sim.step();
      const double now = deformation();
      if (prev > prev2 && prev >= now && prev > 0) {
        // parabola through the three samples for the peak value
        const double a = 0.5 * (prev2 - 2 * prev + now), b = 0.5 * (now - prev2);
        peaks.push_back(prev - b * b / (4 * a));
      }
      prev2 = prev;
      prev = now;
    }
    ASSERT_GE(peaks.size(), 3u) << mode;
    const double measured = std::log(peaks[0] / peaks[2]) / 2;
    std::printf("%s damping D = %.2f: logarithmic decrement %.5f, expected %.5f (rel. error %.2e)\n", mode, D, measured, expected,
                measured / expected - 1);
    EXPECT_NEAR(measured, expected, 0.02 * expected) << mode;
  }
}

namespace {

// fuse: EngineSettings::fuse_steps (with two threads most steps then run as one parallel region,
// the bond share between two barriers); fused: the steps that did.
std::vector<double> crushed_block_state(int threads, long& breaks, long& touching, bool& resorted, bool fuse, long& fused) {
  omp_set_num_threads(threads);
  Simulation sim;
  sim.settings().fuse_steps = fuse;
  sim.materials().add(sand(1e9));
  sim.set_contact_law("hertz_mindlin");
  sim.settings().sort_interval = 2;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> radius(0.9e-3, 1.0e-3), jitter(-0.02, 0.02);
  const int side = 6;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      for (int c = 0; c < side; ++c)
        sim.particles().add(2.0e-3 * Vec3(a + jitter(rng), b + jitter(rng), c + jitter(rng)), radius(rng), 0, sim.materials());
  BondValues v = bond_values(1e8, 0.1);
  v.tensile_strength = 2e5;
  v.shear_strength = 4e5;
  sim.bonds().cement(sim.particles(), 0.2e-3, [&](uint32_t, uint32_t) { return v; });
  auto floor = std::make_unique<PlaneWall>(Vec3(0, 0, -1.0e-3), Vec3::UnitZ());
  floor->material = 0;
  floor->name = "floor";
  sim.add_wall(std::move(floor));
  auto lid = std::make_unique<PlaneWall>(Vec3(0, 0, 2.0e-3 * (side - 1) + 1.0e-3), -Vec3::UnitZ());
  lid->material = 0;
  lid->name = "lid";
  lid->normal_velocity = 1.0;
  lid->control = WallControl::velocity;
  sim.add_wall(std::move(lid));
  sim.initialize();
  touching = 0;
  for (int s = 0; s < 1500; ++s) {
    sim.step();
    touching += sim.touching_pairs();
  }
  breaks = static_cast<long>(sim.bond_model()->breaks().size());
  fused = sim.fused_steps();
  const auto& P = sim.particles();
  std::vector<double> out(13 * P.size());
  resorted = false;
  for (size_t p = 0; p < P.size(); ++p) {
    resorted = resorted || P.id[p] != static_cast<int64_t>(p);
    double* o = &out[13 * P.id[p]];
    for (int c = 0; c < 3; ++c) {
      o[c] = P.position[p][c];
      o[3 + c] = P.velocity[p][c];
      o[6 + c] = P.angular_velocity[p][c];
    }
    o[9] = P.orientation[p].w();
    o[10] = P.orientation[p].x();
    o[11] = P.orientation[p].y();
    o[12] = P.orientation[p].z();
  }
  for (const auto& b : sim.bond_model()->breaks()) out.insert(out.end(), {b.time, b.sigma, b.tau, static_cast<double>(b.id_i)});
  return out;
}

}  // namespace

TEST(BondedStructures, OneAndTwoThreadsBitIdentical) {
  const int before = omp_get_max_threads();
  long breaks1, breaks2, breaks3, touching1, touching2, touching3, fused1, fused2, fused3;
  bool resorted;
  const std::vector<double> a = crushed_block_state(1, breaks1, touching1, resorted, true, fused1);
  const std::vector<double> b = crushed_block_state(2, breaks2, touching2, resorted, true, fused2);
  const std::vector<double> c = crushed_block_state(2, breaks3, touching3, resorted, false, fused3);
  omp_set_num_threads(before);
  std::printf("crushed block: %ld bonds broke, mean touching pairs %.0f, re-sorted %d, %ld of 1500 steps fused with 2 threads\n", breaks1,
              touching1 / 1500.0, resorted, fused2);
  EXPECT_GT(breaks1, 10) << "the scene must break bonds";
  EXPECT_GT(touching1, 0);
  EXPECT_TRUE(resorted);
  EXPECT_EQ(fused1, 0) << "one thread never fuses";
  EXPECT_GT(fused2, 1000) << "bonded steps run as one parallel region";
  EXPECT_EQ(fused3, 0) << "fuse_steps = false: separate passes";
  EXPECT_EQ(breaks1, breaks2);
  EXPECT_EQ(breaks1, breaks3);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  size_t differing = 0, differing_separate = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    differing += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
    differing_separate += std::memcmp(&a[k], &c[k], sizeof(double)) != 0;
  }
  EXPECT_EQ(differing, 0u) << differing << " of " << a.size() << " values differ between 1 and 2 threads (fused steps)";
  EXPECT_EQ(differing_separate, 0u) << differing_separate << " of " << a.size() << " values differ between 1 and 2 threads (separate passes)";
}

// 6. Re-sort: when the particles are renumbered (the neighbour search's spatial re-sort) the
//    bonds follow them in (lower, higher) index order, each still joins the same two ids, and every
//    particle receives the same bond force and torque as before (per-particle sums in another
//    order: equal to rounding, 1e-12 of the largest force).
TEST(BondedStructures, BondsFollowTheParticlesReSortAndKeepTheirForces) {
  MaterialTable mats;
  mats.add(sand());
  ParticleStore p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3), spin(-0.01, 0.01);
  const int side = 5;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      for (int c = 0; c < side; ++c) p.add(Vec3(2e-3 * a + jitter(rng), 2e-3 * b + jitter(rng), 2e-3 * c + jitter(rng)), 1e-3, 0, mats);
  BondModel bonds;
  bonds.cement(p, 0.2e-3, [&](uint32_t, uint32_t) { return bond_values(4e9); });
  ASSERT_GT(bonds.size(), 200u);
  // deform: small random turns and shifts, so that every bond carries force and torque
  for (size_t k = 0; k < p.size(); ++k) {
    p.orientation[k] = turn(Vec3(spin(rng), spin(rng), spin(rng)));
    p.position[k] += Vec3(jitter(rng), jitter(rng), jitter(rng)) * 0.1;
  }
  const auto per_id = [&](const ParticleStore& q, BondModel& m) {
    m.pass(q);
    std::vector<Vec3> out(2 * q.size());
    for (size_t k = 0; k < q.size(); ++k) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      m.gather(k, f, t);
      out[2 * q.id[k]] = f;
      out[2 * q.id[k] + 1] = t;
    }
    return out;
  };
  const std::vector<Vec3> before = per_id(p, bonds);
  // a renumbering that scatters the bonds' creation order
  std::vector<uint32_t> order(p.size());
  for (uint32_t k = 0; k < order.size(); ++k) order[k] = static_cast<uint32_t>((k * 37) % order.size());
  ParticleStore q = p;
  q.permute(order);
  bonds.reorder(order);
  for (size_t b = 0; b < bonds.size(); ++b) {
    EXPECT_EQ(q.id[bonds.i()[b]], bonds.id_i()[b]);
    EXPECT_EQ(q.id[bonds.j()[b]], bonds.id_j()[b]);
    if (b > 0) {
      EXPECT_LT(std::minmax(bonds.i()[b - 1], bonds.j()[b - 1]), std::minmax(bonds.i()[b], bonds.j()[b])) << "bond " << b;
    }
  }
  const std::vector<Vec3> after = per_id(q, bonds);
  double scale = 0, worst = 0;
  for (size_t k = 0; k < before.size(); ++k) {
    scale = std::max(scale, before[k].norm());
    worst = std::max(worst, (after[k] - before[k]).norm());
  }
  std::printf("re-sorted %zu bonds: largest per-particle change %.3e of %.3e\n", bonds.size(), worst, scale);
  EXPECT_GT(scale, 0.0);
  EXPECT_LE(worst, 1e-12 * scale);
}

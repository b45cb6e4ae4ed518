// Virtual lab, "elastic regular lattice": an FCC lattice of unbreakable bonds under small strain has
// the elastic constants that lab/lattice_elastic.h derives from the bond stiffnesses.
//  - The formulas: the nearest-neighbour central-spring fcc result (k_s = 0: C11 = 2 C12 = 2 C44 =
//    2 k_n / a, Cauchy relation C12 = C44; Born & Huang 1954), relative 1e-12; and the Love-Weber
//    stress sigma = (1/V_p) sum f l of one sphere's 12 bonds, from bond_response (bond/bond_law.h)
//    under affine strains, against C eps (relative 1e-5, the bonds' geometric nonlinearity at
//    eps = 1e-7 is ~1e-7), with zero torque on the sphere (it does not rotate).
//  - The lab test: a block of 6 x 6 x 8 cubic cells (1152 spheres, R = 0.5 mm, spacing
//    L = 2R (1 + 1e-3), every nearest-neighbour pair bonded: E_b = 1 GPa, G_b/E_b = 0.5,
//    lambda = 0.5, so k_s = k_n / 2 and the Cauchy relation does not hold) between six
//    frictionless plane walls (linear contact law, wall contact stiffness ~ k_n).  The grains never
//    touch (the nearest-neighbour gap, 2e-3 R, closes by < 30% at the largest strain), so only bonds
//    act and the response is linear.  All walls first servo to sigma_3 = 10 kPa; then the platens
//    close at a constant rate (2500 steps, ~20 axial wave crossings) to eps_zz ~ 4e-4.
//    Strain: an extensometer on the interior, the mean positions of the (100) planes two planes in
//    from each face, counting only spheres two planes or more from every face, so that neither the
//    wall-contact compliance (in series with the block) nor the edge layers (whose spheres lack
//    bonds and rotate) enter.  Stress: the platen force over the load-carrying section, a^2/8 per
//    bond crossing the mid-plane (LatticeBlock::section): the outer planes of the lateral faces lack
//    their outward bonds, and over the lattice extent (6a)^2 the modulus comes out 7.9% low, the
//    surface layers' share (264 crossing bonds instead of 288 for a bulk section of that size).  As
//    a check free of any boundary, also the Love-Weber stress of the interior spheres' bonds.
//    E = d sigma_zz / d eps_zz and nu = -d eps_xx / d eps_zz by least-squares lines over the last
//    70% of the loading, against E_100 and nu_100 within 2% (measured: +0.4%, interior -0.3%;
//    nu +0.4%; twice as slow a loading moves them by < 0.2%).
//  - Uniaxial strain: the same block with the lateral walls driven so that the interior lateral
//    strain stays zero (a die whose wall contacts' compliance is taken out by feedback on the
//    extensometer); d sigma_xx / d sigma_zz against K0 = C12 / C11 within 2% (measured +0.4%,
//    interior -0.3%), and d sigma_zz / d eps_zz against C11 within 2% (+0.4%).
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "bond/bond_law.h"
#include "bond/bond_model.h"
#include "pack/packing.h"
#include "engine/simulation.h"
#include "core/types.h"
#include "lab/analysis.h"
#include "lab/lattice_elastic.h"
#include "wall/wall.h"

using namespace porescale;
using namespace porescale::lab;
using Mat3 = Eigen::Matrix3d;

namespace {

// The 12 nearest-neighbour directions of FCC, unit vectors.
std::array<Vec3, 12> fcc_neighbours() {
  std::array<Vec3, 12> n;
  int k = 0;
  for (int a = 0; a < 3; ++a)
    for (int sa : {-1, 1})
      for (int sb : {-1, 1}) {
        Vec3 v = Vec3::Zero();
        v[a] = sa;
        v[(a + 1) % 3] = sb;
        n[k++] = v / std::numbers::sqrt2;
      }
  return n;
}

// sigma = (1/V_p) (1/2) sum_12 F_i (x) l: a sphere at the origin and its 12 neighbours displaced
// by eps x, bonds of bond_law.h made in the unstrained state; F_i is the force on the centre sphere
// (tension positive).  Also returns the summed torque on the centre sphere.
Mat3 love_weber_stress(const BondConstants& c, double spacing, const Mat3& eps, Vec3& torque) {
  const double radius = 0.5 * spacing / (1.0 + 1e-3);
  const double cell_volume = spacing * spacing * spacing / std::numbers::sqrt2;  // V_p = a^3/4
  Mat3 sigma = Mat3::Zero();
  torque = Vec3::Zero();
  const Quat q = Quat::Identity();
  for (const Vec3& n : fcc_neighbours()) {
    const Vec3 l = spacing * n;
    const BondReference ref = bond_reference(Vec3::Zero(), l, radius, radius, q, q);
    BondKinematics s;
    s.xi = Vec3::Zero();
    s.xj = l + eps * l;
    s.vi = s.vj = s.wi = s.wj = Vec3::Zero();
    s.qi = s.qj = q;
    BondResponse r;
    bond_response(c, ref, s, r);
    const Vec3 f_i = -r.force_j();
    sigma += 0.5 * f_i * (s.xj - s.xi).transpose() / cell_volume;
    torque += r.torque_i();
  }
  return sigma;
}

double rel(double x, double ref) { return std::abs(x / ref - 1.0); }

}  // namespace

TEST(LabLattice, CentralForceFccIsBornVonKarman) {
  const double k_n = 2.0e5, L = 1.0e-3, a = std::numbers::sqrt2 * L;
  const CubicElastic c = fcc_bonded_elastic(k_n, 0.0, L);
  EXPECT_NEAR(c.c11 / (2.0 * k_n / a), 1.0, 1e-12);
  EXPECT_NEAR(c.c12 / (k_n / a), 1.0, 1e-12);
  EXPECT_NEAR(c.c44 / c.c12, 1.0, 1e-12) << "Cauchy relation C12 = C44 for central forces";
  // C11 = 2 C12: E = (C11 - C12)(C11 + 2 C12)/(C11 + C12) = (4/3) C12, nu = 1/3, K0 = 1/2
  EXPECT_NEAR(c.youngs_100 / (4.0 / 3.0 * k_n / a), 1.0, 1e-12);
  EXPECT_NEAR(c.poisson_100, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(c.k0, 0.5, 1e-12);
  EXPECT_NEAR(c.bulk / (4.0 / 3.0 * k_n / a), 1.0, 1e-12);
  // k_s = k_n: isotropic (Zener ratio 1), C12 = 0, nu = 0
  const CubicElastic iso = fcc_bonded_elastic(k_n, k_n, L);
  EXPECT_NEAR(2.0 * iso.c44 / (iso.c11 - iso.c12), 1.0, 1e-12);
  EXPECT_EQ(iso.c12, 0.0);
  EXPECT_NEAR(iso.youngs_100 / iso.c11, 1.0, 1e-12);
  EXPECT_THROW(fcc_bonded_elastic(0.0, 1.0, L), Error);
  EXPECT_THROW(fcc_bonded_elastic(k_n, -1.0, L), Error);
  EXPECT_THROW(fcc_bonded_elastic(k_n, 0.0, 0.0), Error);
  EXPECT_THROW(fcc_bonded_elastic(1e9, 0.5, 0.5, 1e-3, 1.9e-3), Error) << "spacing below 2R";
}

TEST(LabLattice, ConstantsMatchLoveWeberSumOfBondResponses) {
  const double E_b = 1e9, ratio = 0.5, lambda = 0.5, R = 0.5e-3, L = 2.0 * R * (1.0 + 1e-3);
  const CubicElastic c = fcc_bonded_elastic(E_b, ratio, lambda, R, L);
  const BondConstants b = bond_constants(E_b, ratio * E_b, lambda * R, L, 0.0, 1.0, 1.0);
  EXPECT_NEAR(b.k_n / (E_b * std::numbers::pi * std::pow(lambda * R, 2) / L), 1.0, 1e-12);
  const CubicElastic direct = fcc_bonded_elastic(b.k_n, ratio * b.k_n, L);
  EXPECT_NEAR(c.youngs_100 / direct.youngs_100, 1.0, 1e-12);

  const double e = 1e-7, tol = 1e-5;
  Vec3 torque;
  // uniaxial strain along each axis: sigma_aa = C11 e, the others C12 e
  for (int axis = 0; axis < 3; ++axis) {
    Mat3 eps = Mat3::Zero();
    eps(axis, axis) = e;
    const Mat3 s = love_weber_stress(b, L, eps, torque);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s(k, k) / (e * (k == axis ? c.c11 : c.c12)), 1.0, tol) << "axis " << axis << " k " << k;
    EXPECT_LT(torque.norm(), 1e-9 * b.k_n * e * L * L);
    EXPECT_LT((s - s.transpose()).norm(), 1e-9 * c.c11 * e);
  }
  // tensor shear eps_xy = eps_yx = e: sigma_xy = 2 C44 e (engineering shear 2e)
  for (int axis = 0; axis < 3; ++axis) {
    const int u = axis, v = (axis + 1) % 3;
    Mat3 eps = Mat3::Zero();
    eps(u, v) = eps(v, u) = e;
    const Mat3 s = love_weber_stress(b, L, eps, torque);
    EXPECT_NEAR(s(u, v) / (2.0 * c.c44 * e), 1.0, tol) << "shear " << u << v;
    EXPECT_NEAR(s(v, u) / (2.0 * c.c44 * e), 1.0, tol);
    EXPECT_LT(torque.norm(), 1e-9 * b.k_n * e * L * L) << "affine shear must not turn the sphere";
    EXPECT_LT(std::abs(s(0, 0)) + std::abs(s(1, 1)) + std::abs(s(2, 2)), 1e-5 * c.c44 * e);
  }
}

namespace {

// The bonded block between six walls (see the top of this file) and its interior extensometer.
struct LatticeBlock {
  static constexpr int cells[3] = {6, 6, 8};
  static constexpr double R = 0.5e-3, L = 2.0 * R * (1.0 + 1e-3);
  static constexpr double E_b = 1e9, ratio = 0.5, lambda = 0.5;
  static constexpr int gauge = 2;  // extensometer planes this many (100) planes in from each face
  const double a = std::numbers::sqrt2 * L;
  Simulation sim;
  Wall* wall[3][2] = {};  // [axis][0: low side (normal +axis), 1: high side]
  size_t bonds = 0;

  LatticeBlock() {
    Material m;
    m.name = "grain";
    m.density = 2650;
    // linear law, particle-wall k_N = 2 E_c (2R) = 2e5 N/m ~ the bonds' k_n (1.97e5 N/m)
    m.youngs = 1e8;
    m.poisson = 0.25;
    m.friction = 0.0;
    m.stiffness_ratio = 0.0;
    m.restitution = 0.5;
    const int mat = sim.materials().add(m);
    sim.set_contact_law("linear");
    sim.settings().local_damping = 0.3;
    Vec3 extents;
    for (int k = 0; k < 3; ++k) extents[k] = (cells[k] - 0.5) * a + 2.0 * R + 0.25 * a;
    LatticeOptions o;
    o.spacing = L;
    const PackingSpec spec = lattice_packing(LatticeType::fcc, Vec3::Zero(), extents, R, o, mat);
    add_to_store(spec, sim.particles(), sim.materials());
    BondValues v;
    v.youngs = E_b;
    v.shear_modulus = ratio * E_b;
    v.lambda = lambda;
    v.tensile_strength = v.shear_strength = 1e12;  // unbreakable
    // nearest neighbours have a gap of 2e-3 R, the next ones 0.83 R
    bonds = sim.bonds().cement(sim.particles(), 0.1 * R, [&](uint32_t, uint32_t) { return v; });
    for (int k = 0; k < 3; ++k) {
      const double far = 2.0 * R + (cells[k] - 0.5) * a;  // touching the outer spheres
      for (int side = 0; side < 2; ++side) {
        Vec3 point = Vec3::Constant(0.5 * far), normal = Vec3::Zero();
        point[k] = side ? far : 0.0;
        normal[k] = side ? -1.0 : 1.0;
        auto w = std::make_unique<PlaneWall>(point, normal);
        w->name = std::string(side ? "high_" : "low_") + "xyz"[k];
        w->material = mat;
        wall[k][side] = &sim.add_wall(std::move(w));
      }
    }
  }
  size_t expected_bonds() const {
    const int nx = cells[0], ny = cells[1], nz = cells[2];
    return 2u * static_cast<size_t>((2 * nx - 1) * (2 * ny - 1) * nz + (2 * nx - 1) * (2 * nz - 1) * ny + (2 * ny - 1) * (2 * nz - 1) * nx);
  }
  // Load-carrying section normal to `axis`, m^2: the bonds crossing the block's mid-plane, a^2/8
  // each.  In the bulk every sphere has 4 bonds towards the next (100) plane and each plane holds
  // 2 spheres per a^2 (8 bonds per a^2); the outer planes of the faces parallel to `axis` lack their
  // outward bonds, so the section is less than the lattice extent (n_u a)(n_v a): for 6 x 6 cells,
  // 264 bonds instead of 288 (-8.3%), the surface layer's compliance.
  double section(int axis) const {
    const ParticleStore& p = sim.particles();
    const BondModel& m = *sim.bond_model();
    const double mid = R + 0.5 * (cells[axis] - 0.5) * a;
    long crossing = 0;
    for (size_t k = 0; k < m.size(); ++k)
      if ((p.position[m.i()[k]][axis] - mid) * (p.position[m.j()[k]][axis] - mid) < 0.0) ++crossing;
    return static_cast<double>(crossing) * a * a / 8.0;
  }
  double lattice_extent_section(int axis) const { return cells[(axis + 1) % 3] * a * cells[(axis + 2) % 3] * a; }
  // Mean normal force of the two walls on `axis`, N (compressive > 0).
  double wall_force(int axis) const { return 0.5 * (wall[axis][0]->normal_force + wall[axis][1]->normal_force); }

  // Interior gauge lengths along x, y, z, m: mean position of the interior spheres of the plane
  // `gauge` planes in from the high face minus that of the low face.
  Vec3 gauge_lengths() const {
    const ParticleStore& p = sim.particles();
    const double half = 0.5 * a;
    std::array<double, 6> sum{};
    std::array<long, 6> count{};
    for (size_t i = 0; i < p.size(); ++i) {
      int plane[3];
      bool interior = true;
      for (int k = 0; k < 3; ++k) {
        plane[k] = static_cast<int>(std::lround((p.position[i][k] - R) / half));
        interior = interior && plane[k] >= gauge && plane[k] <= 2 * cells[k] - 1 - gauge;
      }
      if (!interior) continue;
      for (int k = 0; k < 3; ++k) {
        const int side = plane[k] == gauge ? 0 : plane[k] == 2 * cells[k] - 1 - gauge ? 1 : -1;
        if (side < 0) continue;
        sum[2 * k + side] += p.position[i][k];
        ++count[2 * k + side];
      }
    }
    Vec3 g;
    for (int k = 0; k < 3; ++k) g[k] = sum[2 * k + 1] / count[2 * k + 1] - sum[2 * k] / count[2 * k];
    return g;
  }
  // Love-Weber stress of the interior spheres (those of gauge_lengths), Pa, tension positive:
  // sigma = 1/(N V_p) sum_bonds w F_i (x) (x_j - x_i), w = 1/2 per interior end; a check on the
  // platen stress that no boundary enters.
  Mat3 interior_stress() const {
    const ParticleStore& p = sim.particles();
    const BondModel& m = *sim.bond_model();
    const double half = 0.5 * a;
    auto interior = [&](size_t i) {
      for (int k = 0; k < 3; ++k) {
        const long plane = std::lround((p.position[i][k] - R) / half);
        if (plane < gauge || plane > 2 * cells[k] - 1 - gauge) return false;
      }
      return true;
    };
    std::vector<uint8_t> in(p.size());
    long count = 0;
    for (size_t i = 0; i < p.size(); ++i) count += in[i] = interior(i);
    Mat3 sigma = Mat3::Zero();
    for (size_t k = 0; k < m.size(); ++k) {
      const double w = 0.5 * (in[m.i()[k]] + in[m.j()[k]]);
      if (w > 0.0) sigma -= w * m.force_j()[k] * (p.position[m.j()[k]] - p.position[m.i()[k]]).transpose();
    }
    return sigma / (static_cast<double>(count) * L * L * L / std::numbers::sqrt2);
  }
};

struct Loading {
  // from the start of loading: interior strains (compression positive); platen stresses over the
  // load-carrying section and over the lattice extent, and the interior stress (Pa, compression positive)
  std::vector<double> eps[3], sigma[3], sigma_extent[3], sigma_interior[3];
};

// Servo all walls to sigma_3, then close the platens at a constant rate to axial strain
// `eps_max` over `steps` steps, sampling every `every` steps.  `lateral` runs before every step
// of the loading (lateral wall control).
template <class Lateral>
Loading load(LatticeBlock& b, double sigma3, double eps_max, long settle, long steps, long every, Lateral&& lateral) {
  for (auto& axis : b.wall)
    for (Wall* w : axis) {
      w->control = WallControl::servo;
      w->servo.target_stress = sigma3;
      w->servo.max_velocity = 0.01;  // m/s, ~3 nm per step
    }
  b.sim.initialize();
  b.sim.run(settle);
  const Vec3 g0 = b.gauge_lengths();
  Vec3 section, extent;
  for (int k = 0; k < 3; ++k) {
    section[k] = b.section(k);
    extent[k] = b.lattice_extent_section(k);
  }
  const double height = b.cells[2] * b.a;
  const double v = 0.5 * eps_max * height / (static_cast<double>(steps) * b.sim.dt());
  for (Wall* w : b.wall[2]) {
    w->control = WallControl::velocity;
    w->normal_velocity = v;
  }
  Loading out;
  for (long s = 0; s <= steps; ++s) {
    if (s % every == 0) {
      const Vec3 g = b.gauge_lengths();
      Vec3 e;
      for (int k = 0; k < 3; ++k) e[k] = 1.0 - g[k] / g0[k];
      const Mat3 interior = b.interior_stress();
      for (int k = 0; k < 3; ++k) {
        // current section: stretched as the gauges
        const double stretch = (1.0 - e[(k + 1) % 3]) * (1.0 - e[(k + 2) % 3]);
        out.eps[k].push_back(e[k]);
        out.sigma[k].push_back(b.wall_force(k) / (section[k] * stretch));
        out.sigma_extent[k].push_back(b.wall_force(k) / (extent[k] * stretch));
        out.sigma_interior[k].push_back(-interior(k, k));
      }
    }
    if (s < steps) {
      lateral(b, g0);
      b.sim.step();
    }
  }
  return out;
}

// Least-squares slope of y over x for the samples after the first `skip` fraction (the start-up
// transient of the platens).
double slope(const std::vector<double>& x, const std::vector<double>& y, double skip) {
  const size_t first = static_cast<size_t>(skip * static_cast<double>(x.size()));
  return fit_line(x.data() + first, y.data() + first, x.size() - first).slope;
}

}  // namespace

TEST(LabLattice, TriaxialYoungsModulusAndPoissonRatio) {
  const auto t0 = std::chrono::steady_clock::now();
  LatticeBlock b;
  ASSERT_EQ(b.bonds, b.expected_bonds());
  const CubicElastic c = fcc_bonded_elastic(b.E_b, b.ratio, b.lambda, b.R, b.L);
  const Loading r = load(b, 1e4, 5e-4, 1500, 2500, 25, [](LatticeBlock&, const Vec3&) {});
  const double E = slope(r.eps[2], r.sigma[2], 0.3);
  const double E_extent = slope(r.eps[2], r.sigma_extent[2], 0.3), E_interior = slope(r.eps[2], r.sigma_interior[2], 0.3);
  const double nu = -0.5 * (slope(r.eps[2], r.eps[0], 0.3) + slope(r.eps[2], r.eps[1], 0.3));
  const double lateral = 0.5 * (slope(r.eps[2], r.sigma[0], 0.3) + slope(r.eps[2], r.sigma[1], 0.3));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("E from the platen force over the lattice extent %.5g Pa (%+.3f%%), from the interior stress %.5g Pa (%+.3f%%)\n",
              E_extent, 100.0 * (E_extent / c.youngs_100 - 1.0), E_interior, 100.0 * (E_interior / c.youngs_100 - 1.0));
  std::printf("FCC %zu spheres, %zu bonds, dt %.3g s: E = %.5g Pa (E_100 %.5g, %+.3f%%), nu = %.5f (nu_100 %.5f, %+.3f%%); "
              "d sigma_lateral / d sigma_axial = %.2g; final eps_zz %.3g; %.1f s\n",
              b.sim.particles().size(), b.bonds, b.sim.dt(), E, c.youngs_100, 100.0 * (E / c.youngs_100 - 1.0), nu, c.poisson_100,
              100.0 * (nu / c.poisson_100 - 1.0), lateral / E, r.eps[2].back(), secs);
  EXPECT_LT(rel(E, c.youngs_100), 0.02);
  EXPECT_LT(rel(nu, c.poisson_100), 0.02);
  EXPECT_LT(rel(E_interior, c.youngs_100), 0.02) << "interior stress gauge";
  EXPECT_LT(std::abs(lateral / E), 0.01) << "the lateral servo must hold sigma_3";
  EXPECT_EQ(b.sim.touching_pairs(), 0) << "grains must not touch: only bonds act";
  EXPECT_EQ(b.sim.bonds().breaks().size(), 0u);
}

TEST(LabLattice, UniaxialStrainLateralStressRatio) {
  const auto t0 = std::chrono::steady_clock::now();
  LatticeBlock b;
  const CubicElastic c = fcc_bonded_elastic(b.E_b, b.ratio, b.lambda, b.R, b.L);
  // die: each lateral wall pair closes in proportion to the interior lateral extension (a
  // proportional controller with a time constant of 1/beta = 100 steps, slower than a lateral wave
  // crossing, ~80 steps), so the interior lateral strain stays ~0 however compliant the wall contacts
  const double beta = 0.01;
  double worst_lateral = 0.0;
  const Loading r = load(b, 1e4, 5e-4, 1500, 2500, 25, [&](LatticeBlock& blk, const Vec3& g0) {
    const Vec3 g = blk.gauge_lengths();
    for (int k = 0; k < 2; ++k) {
      worst_lateral = std::max(worst_lateral, std::abs(g[k] / g0[k] - 1.0));
      for (Wall* w : blk.wall[k]) {
        w->control = WallControl::velocity;
        w->normal_velocity = beta * 0.5 * (g[k] - g0[k]) / blk.sim.dt();
      }
    }
  });
  const double K0 = 0.5 * (slope(r.sigma[2], r.sigma[0], 0.3) + slope(r.sigma[2], r.sigma[1], 0.3));
  const double K0_interior = 0.5 * (slope(r.sigma_interior[2], r.sigma_interior[0], 0.3) + slope(r.sigma_interior[2], r.sigma_interior[1], 0.3));
  const double M = slope(r.eps[2], r.sigma[2], 0.3);  // constrained modulus, C11
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("uniaxial strain: K0 = %.5f (C12/C11 %.5f, %+.3f%%), interior stress gauge %.5f (%+.3f%%); "
              "constrained modulus %.5g Pa (C11 %.5g, %+.3f%%); largest interior lateral strain %.2g at axial %.3g; %.1f s\n",
              K0, c.k0, 100.0 * (K0 / c.k0 - 1.0), K0_interior, 100.0 * (K0_interior / c.k0 - 1.0), M, c.c11, 100.0 * (M / c.c11 - 1.0),
              worst_lateral, r.eps[2].back(), secs);
  EXPECT_LT(rel(K0, c.k0), 0.02);
  EXPECT_LT(rel(K0_interior, c.k0), 0.02) << "interior stress gauge";
  EXPECT_LT(rel(M, c.c11), 0.02);
  EXPECT_EQ(b.sim.touching_pairs(), 0);
  EXPECT_EQ(b.sim.bonds().breaks().size(), 0u);
}

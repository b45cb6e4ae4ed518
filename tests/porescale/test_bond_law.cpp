// BPM bond law (bond/bond_law.h, seed Eqs. 2.53-2.65) on two bonded spheres, and rigid motions of a
// bonded cluster.
//
// 1. Stiffness against the closed-form beam values of a cement cylinder of radius R_b and length
//    L0 (seed Eqs. 2.54, 2.58): axial E_b A_b / L0, shear G_b A_b / L0, twist 2 G_b J_b / L0,
//    bending E_b J_b / L0, A_b = pi R_b^2, J_b = pi R_b^4 / 4.  Small deformation (strain 1e-6);
//    tolerance 0.5% (the issue's; the residual is O(strain)).  Bending is applied as equal and
//    opposite rotations +-phi/2 of the two spheres (no shear at the joint), shear as a lateral
//    translation.
// 2. Force and torque = -dE/d(position), -dE/d(rotation) by central finite differences
//    (Ceres loss_function_test style) at a generic small deformation (strain ~1e-3, rotations
//    ~1e-3 rad), tolerance 1e-5 of the largest component (the rotation-vector Jacobian is taken
//    to first order: relative error O(theta^2) ~ 1e-6).
// 3. Breakage: quasi-static loading in 1000 increments up to 1.2 x the strength; the bond breaks
//    in the increment where the closed-form stress E_b u/L0 (tension), G_b u/L0 (shear) or
//    G_b phi R_b / L0 (torsion) first exceeds sigma_c or tau_c: the stress at break lies within
//    one load increment above the strength, and the record (mode, ids, stresses) is written once.
//    The moment-contribution factors beta_b, beta_t scale the moment terms of the check only: pure bending
//    (E_b phi R_b / L0) and torsion break at beta x stress = strength, i.e. at 1/beta times the
//    beta = 1 rotation; tension is unchanged; with beta_b = 0 (beta_t = 1) a bond bent to 5x its
//    beta = 1 break angle holds; the bond torque is the same for every beta.
// 4. Rigid rotation of a bonded, deformed-free cluster of 27 jittered spheres (cemented with a gap
//    tolerance) by 90, 180 and 360 degrees about random axes: every bond force below 1e-9 of the
//    breaking force sigma_c A_b and every torque below 1e-9 of the breaking moment sigma_c J_b/R_b.
// 5. The undamped SIMD kernel equals the full one on D = 0 bonds, to the bit (below).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "bond/bond_model.h"
#include "core/particles.h"

using namespace porescale;

namespace {

constexpr double kR = 1e-3, kE = 4e9, kRatio = 0.4, kLambda = 0.5, kSigma = 20e6, kTau = 30e6;

struct Pair {
  MaterialTable mats;
  ParticleStore p;
  BondModel bonds;
  explicit Pair(const BondValues& v = values()) {
    Material m;
    m.name = "sand";
    m.density = 2650;
    mats.add(m);
    p.add(Vec3::Zero(), kR, 0, mats);
    p.add(Vec3(2 * kR, 0, 0), kR, 0, mats);
    bonds.add(p, 0, 1, v);
    bonds.build_layout(2);
  }
  static BondValues values() {
    BondValues v;
    v.youngs = kE;
    v.shear_modulus = kRatio * kE;
    v.lambda = kLambda;
    v.tensile_strength = kSigma;
    v.shear_strength = kTau;
    return v;
  }
  BondResponse response() const {
    BondResponse out;
    const BondReference ref{bonds.arm_i()[0], bonds.arm_j()[0], bonds.q_ref()[0], bonds.length()[0]};
    const BondKinematics s{p.position[0], p.position[1], p.velocity[0], p.velocity[1],
                           p.angular_velocity[0], p.angular_velocity[1], p.orientation[0], p.orientation[1]};
    bond_response(bonds.constants()[0], ref, s, out);
    return out;
  }
};

Quat turn(const Vec3& phi) {
  const double a = phi.norm();
  return a > 0 ? Quat(Eigen::AngleAxisd(a, phi / a)) : Quat::Identity();
}

const double kRb = kLambda * kR, kL0 = 2 * kR;
const double kArea = M_PI * kRb * kRb, kJ = M_PI * std::pow(kRb, 4) / 4;

void expect_close(double measured, double closed_form, double rtol, const char* what) {
  EXPECT_LT(std::abs(measured - closed_form), rtol * std::abs(closed_form)) << what << ": measured " << measured << ", closed form " << closed_form;
  std::printf("%-8s measured %.6e, closed form %.6e, rel. error %.2e\n", what, measured, closed_form, std::abs(measured / closed_form - 1));
}

}  // namespace

TEST(BondLaw, StiffnessMatchesBeamClosedForm) {
  const double strain = 1e-6, u = strain * kL0, phi = 1e-6;
  {
    Pair t;
    t.p.position[1].x() += u;
    expect_close(-t.response().force_j().x() / u, kE * kArea / kL0, 5e-3, "axial");
  }
  {
    Pair t;
    t.p.position[1].y() += u;
    expect_close(-t.response().force_j().y() / u, kRatio * kE * kArea / kL0, 5e-3, "shear");
  }
  {
    Pair t;
    t.p.orientation[1] = turn(Vec3(phi, 0, 0));
    expect_close(-t.response().torque_j().x() / phi, 2 * kRatio * kE * kJ / kL0, 5e-3, "twist");
  }
  for (int axis : {1, 2}) {
    Pair t;
    t.p.orientation[0] = turn(-0.5 * phi * Vec3::Unit(axis));
    t.p.orientation[1] = turn(0.5 * phi * Vec3::Unit(axis));
    const BondResponse r = t.response();
    expect_close(-r.torque_j()[axis] / phi, kE * kJ / kL0, 5e-3, axis == 1 ? "bend y" : "bend z");
    EXPECT_LT(r.force_j().norm(), 1e-3 * kE * kJ / kL0 * phi / kR) << "pure bending must not load the joint in shear";
  }
}

TEST(BondLaw, ForceAndTorqueAreMinusEnergyGradient) {
  Pair t;
  t.p.position[1] += Vec3(1.3e-6, -0.7e-6, 1.1e-6);
  t.p.position[0] += Vec3(-0.2e-6, 0.4e-6, 0.3e-6);
  t.p.orientation[0] = turn(Vec3(0.7e-3, -1.1e-3, 0.4e-3)) * t.p.orientation[0];
  t.p.orientation[1] = turn(Vec3(-0.5e-3, 0.9e-3, 1.2e-3)) * t.p.orientation[1];
  const BondResponse r = t.response();
  auto energy = [&]() { return t.response().energy; };
  const double hx = 1e-10, hphi = 1e-8;
  double fmax = std::max(r.force_j().cwiseAbs().maxCoeff(), 1e-30);
  double tmax = std::max({r.torque_i().cwiseAbs().maxCoeff(), r.torque_j().cwiseAbs().maxCoeff(), 1e-30});
  double worst_f = 0, worst_t = 0;
  for (int body : {0, 1})
    for (int c = 0; c < 3; ++c) {
      const Vec3 x0 = t.p.position[body];
      const Quat q0 = t.p.orientation[body];
      t.p.position[body][c] = x0[c] + hx;
      const double ep = energy();
      t.p.position[body][c] = x0[c] - hx;
      const double em = energy();
      t.p.position[body] = x0;
      const double force = body == 1 ? r.force_j()[c] : -r.force_j()[c];
      worst_f = std::max(worst_f, std::abs(-(ep - em) / (2 * hx) - force) / fmax);
      t.p.orientation[body] = turn(hphi * Vec3::Unit(c)) * q0;
      const double rp = energy();
      t.p.orientation[body] = turn(-hphi * Vec3::Unit(c)) * q0;
      const double rm = energy();
      t.p.orientation[body] = q0;
      const double torque = body == 1 ? r.torque_j()[c] : r.torque_i()[c];
      worst_t = std::max(worst_t, std::abs(-(rp - rm) / (2 * hphi) - torque) / tmax);
    }
  std::printf("finite differences: force error %.2e, torque error %.2e (of the largest component)\n", worst_f, worst_t);
  EXPECT_LT(worst_f, 1e-5);
  EXPECT_LT(worst_t, 1e-5);
  // momentum balance: forces opposite, total moment about the origin zero
  const Vec3 moment = t.p.position[1].cross(r.force_j()) - t.p.position[0].cross(r.force_j()) + r.torque_i() + r.torque_j();
  EXPECT_LT(moment.norm(), 1e-12 * tmax);
}

namespace {

// Loads a bonded pair in `steps` increments by `apply(load)`, load = (k / steps) x `full`, and
// returns the load at which the bond broke (NaN if never).
double break_load(Pair& t, double full, int steps, const std::function<void(Pair&, double)>& apply) {
  for (int k = 1; k <= steps; ++k) {
    const double load = full * k / steps;
    apply(t, load);
    t.bonds.pass(t.p);
    if (t.bonds.commit_breaks(t.p, 1e-3 * k) > 0) return load;
  }
  return NAN;
}

}  // namespace

TEST(BondLaw, BreaksAtStrengthInTensionShearAndTorsion) {
  const int steps = 1000;
  struct Case {
    const char* name;
    double stiffness;  // stress per unit load
    double strength;
    BreakMode mode;
    std::function<void(Pair&, double)> apply;
  };
  const std::vector<Case> cases = {
      {"tension", kE / kL0, kSigma, BreakMode::tensile, [](Pair& t, double u) { t.p.position[1].x() = kL0 + u; }},
      {"shear", kRatio * kE / kL0, kTau, BreakMode::shear, [](Pair& t, double u) { t.p.position[1].y() = u; }},
      {"torsion", kRatio * kE * kRb / kL0, kTau, BreakMode::shear, [](Pair& t, double phi) { t.p.orientation[1] = turn(Vec3(phi, 0, 0)); }},
  };
  for (const Case& c : cases) {
    Pair t;
    const double full = 1.2 * c.strength / c.stiffness, increment = full / steps;
    const double load = break_load(t, full, steps, c.apply);
    ASSERT_TRUE(std::isfinite(load)) << c.name << ": never broke";
    const double stress = load * c.stiffness;
    std::printf("%-8s broke at %.6g Pa (strength %.6g Pa, one increment %.3g Pa)\n", c.name, stress, c.strength, increment * c.stiffness);
    EXPECT_GT(stress, c.strength * (1 - 1e-9)) << c.name;
    EXPECT_LE(stress - c.strength, increment * c.stiffness * 1.0001) << c.name;
    ASSERT_EQ(t.bonds.breaks().size(), 1u);
    const BondBreak& b = t.bonds.breaks()[0];
    EXPECT_EQ(b.mode, c.mode) << c.name;
    EXPECT_EQ(b.id_i, 0);
    EXPECT_EQ(b.id_j, 1);
    EXPECT_NEAR(c.mode == BreakMode::tensile ? b.sigma : b.tau, stress, 1e-3 * stress) << c.name;
    EXPECT_TRUE(t.bonds.empty());
    // broken once: further loading records nothing more
    t.bonds.pass(t.p);
    EXPECT_EQ(t.bonds.commit_breaks(t.p, 1.0), 0u);
    EXPECT_EQ(t.bonds.breaks().size(), 1u);
  }
}

TEST(BondLaw, MomentContributionScalesOnlyTheMomentTermsOfTheStrengthCheck) {
  const int steps = 1000;
  // bending: equal and opposite rotations +-phi/2 about z; torsion: phi about the bond axis x
  const auto bend = [](Pair& t, double phi) {
    t.p.orientation[0] = turn(Vec3(0, 0, -0.5 * phi));
    t.p.orientation[1] = turn(Vec3(0, 0, 0.5 * phi));
  };
  const auto twist = [](Pair& t, double phi) { t.p.orientation[1] = turn(Vec3(phi, 0, 0)); };
  const auto stretch = [](Pair& t, double u) { t.p.position[1].x() = kL0 + u; };
  const double bend_stress = kE * kRb / kL0, twist_stress = kRatio * kE * kRb / kL0;  // Pa per rad at beta = 1
  double torque_beta1 = NAN;
  for (double beta : {1.0, 0.5, 0.2}) {
    BondValues v = Pair::values();
    v.bending_contribution = v.twist_contribution = beta;
    {
      Pair t(v);
      const double full = 1.2 * kSigma / (beta * bend_stress);
      const double phi = break_load(t, full, steps, bend);
      ASSERT_TRUE(std::isfinite(phi)) << "bending, beta " << beta;
      // the turned arms also open the joint by u_n = 2 R (1 - cos(phi/2)) (centres fixed)
      const auto sigma = [&](double a) { return kE * 2 * kR * (1 - std::cos(0.5 * a)) / kL0 + beta * bend_stress * a; };
      EXPECT_GT(sigma(phi), kSigma) << "bending, beta " << beta;
      EXPECT_LE(sigma(phi - full / steps), kSigma) << "bending, beta " << beta;
      EXPECT_NEAR(t.bonds.breaks()[0].sigma, sigma(phi), 1e-6 * kSigma) << "bending, beta " << beta;
      EXPECT_EQ(t.bonds.breaks()[0].mode, BreakMode::tensile);
      std::printf("beta %.1f bending broke at phi = %.6g rad (sigma %.6g Pa, of which beta E_b phi R_b/L0 %.6g Pa)\n", beta, phi,
                  sigma(phi), beta * bend_stress * phi);
    }
    {
      Pair t(v);
      const double full = 1.2 * kTau / (beta * twist_stress);
      const double phi = break_load(t, full, steps, twist);
      ASSERT_TRUE(std::isfinite(phi)) << "torsion, beta " << beta;
      EXPECT_GT(beta * twist_stress * phi, kTau * (1 - 1e-9)) << "torsion, beta " << beta;
      EXPECT_LE(beta * twist_stress * phi - kTau, 1.0001 * beta * twist_stress * full / steps) << "torsion, beta " << beta;
      EXPECT_EQ(t.bonds.breaks()[0].mode, BreakMode::shear);
    }
    {
      Pair t(v);
      const double full = 1.2 * kSigma * kL0 / kE;
      const double u = break_load(t, full, steps, stretch);
      ASSERT_TRUE(std::isfinite(u)) << "tension, beta " << beta;
      EXPECT_GT(kE * u / kL0, kSigma * (1 - 1e-9)) << "tension, beta " << beta;
      EXPECT_LE(kE * u / kL0 - kSigma, 1.0001 * kE * full / steps / kL0) << "tension, beta " << beta;
    }
    {
      Pair t(v);  // the load itself does not depend on beta
      bend(t, 1e-4);
      const double torque = t.response().torque_j().norm();
      if (beta == 1.0) torque_beta1 = torque;
      EXPECT_EQ(torque, torque_beta1) << "beta " << beta;
    }
  }
  BondValues v = Pair::values();
  v.bending_contribution = 0.0;  // twist left at 1: each factor acts on its own term only
  Pair t(v);
  const double phi = break_load(t, 5.0 * kSigma / bend_stress, steps, bend);
  EXPECT_TRUE(std::isnan(phi)) << "beta = 0: bending alone must not break the bond (broke at " << phi << " rad)";
  EXPECT_TRUE(t.bonds.breaks().empty());
}

TEST(BondLaw, RigidRotationOfClusterCarriesNoLoad) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02), radius(0.95e-3, 1.05e-3), unit(-1, 1);
  MaterialTable mats;
  Material m;
  m.name = "sand";
  mats.add(m);
  ParticleStore p0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) {
        const size_t k = p0.add(2.05e-3 * Vec3(a + jitter(rng), b + jitter(rng), c + jitter(rng)), radius(rng), 0, mats);
        p0.orientation[k] = turn(Vec3(unit(rng), unit(rng), unit(rng)));
      }
  BondModel bonds;
  const size_t made = bonds.cement(p0, 0.3e-3, [](uint32_t, uint32_t) { return Pair::values(); });
  ASSERT_GE(made, 54u) << "lattice neighbours must be bonded";
  double fbreak = INFINITY, mbreak = INFINITY;
  for (const auto& c : bonds.constants()) {
    fbreak = std::min(fbreak, kSigma * c.area);
    mbreak = std::min(mbreak, kSigma * c.inertia / c.radius);
  }
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : p0.position) centre += x / static_cast<double>(p0.size());
  for (double degrees : {90.0, 180.0, 360.0})
    for (int trial = 0; trial < 3; ++trial) {
      const Vec3 axis = Vec3(unit(rng), unit(rng), unit(rng)).normalized();
      const Quat Q(Eigen::AngleAxisd(degrees * M_PI / 180, axis));
      ParticleStore p = p0;
      for (size_t k = 0; k < p.size(); ++k) {
        p.position[k] = centre + Q * (p0.position[k] - centre) + Vec3(1e-3, -2e-3, 0.5e-3);
        p.orientation[k] = Q * p0.orientation[k];
      }
      bonds.pass(p);
      double fworst = 0, mworst = 0;
      for (size_t b = 0; b < bonds.size(); ++b) {
        fworst = std::max(fworst, bonds.force_j()[b].norm());
        mworst = std::max({mworst, bonds.torque_i()[b].norm(), bonds.torque_j()[b].norm()});
      }
      std::printf("rotation %5.1f deg: max bond force %.2e of breaking force, max torque %.2e of breaking moment\n", degrees,
                  fworst / fbreak, mworst / mbreak);
      EXPECT_LT(fworst, 1e-9 * fbreak) << degrees << " deg";
      EXPECT_LT(mworst, 1e-9 * mbreak) << degrees << " deg";
      EXPECT_EQ(bonds.commit_breaks(p, 0.0), 0u);
    }
}

// 5. The pass's undamped kernel (bond_kernel<.., Damped = false>, used when no bond has damping)
//    leaves out the velocity terms: on D = 0 constants it gives the damped kernel's outputs to the
//    bit (up to the sign of zeros), at a generic deformation with moving, spinning particles; with
//    D > 0 the two differ (so the check can fail).
TEST(BondLaw, UndampedKernelMatchesTheFullKernelWithoutDamping) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double R = 1e-3;
  for (double damping : {0.0, 0.05}) {
    const BondConstants c = bond_constants(4e9, 4e9, 0.5 * R, 2 * R, damping, 1e-5, 1e-12);
    const double X[6] = {0, 0, 0, 2 * R + 1e-6 * u(rng), 1e-6 * u(rng), 1e-6 * u(rng)};
    const double V[6] = {u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)};
    const double W[6] = {100 * u(rng), 100 * u(rng), 100 * u(rng), 100 * u(rng), 100 * u(rng), 100 * u(rng)};
    const Quat qi = Quat(Eigen::AngleAxisd(1e-3, Vec3(u(rng), u(rng), u(rng)).normalized()));
    const Quat qj = Quat(Eigen::AngleAxisd(2e-3, Vec3(u(rng), u(rng), u(rng)).normalized()));
    const double Q[8] = {qi.x(), qi.y(), qi.z(), qi.w(), qj.x(), qj.y(), qj.z(), qj.w()};
    const double AI[3] = {R, 0, 0}, AJ[3] = {-R, 0, 0}, QR[4] = {0, 0, 0, 1};
    BondResponse full, lean;
    bond_kernel<true, true>(c, X, V, W, Q, 0, 3, 0, 4, AI, AJ, 0, QR, 0, full);
    bond_kernel<true, false>(c, X, V, W, Q, 0, 3, 0, 4, AI, AJ, 0, QR, 0, lean);
    const double out_full[11] = {full.fj[0], full.fj[1], full.fj[2], full.ti[0], full.ti[1], full.ti[2], full.tj[0], full.tj[1], full.tj[2], full.sigma, full.tau};
    const double out_lean[11] = {lean.fj[0], lean.fj[1], lean.fj[2], lean.ti[0], lean.ti[1], lean.ti[2], lean.tj[0], lean.tj[1], lean.tj[2], lean.sigma, lean.tau};
    int differ = 0;
    for (int k = 0; k < 11; ++k) differ += out_full[k] != out_lean[k];
    if (damping == 0.0) {
      EXPECT_EQ(differ, 0) << "D = 0: the undamped kernel must match the full one";
    } else {
      EXPECT_GT(differ, 0) << "D > 0: the damping terms must show";
    }
  }
}

// Bonded-particle model (BPM) bond law, seed section 2.2.1.2 (Eqs. 2.53-2.65), stateless.
//
// A bond joins particles i and j by a cylinder of cement of radius R_b = lambda (R_i + R_j)/2
// (Eq. 2.65) and length L0 (the centre distance when the bond was made).  Section properties:
//   A_b = pi R_b^2 (m^2),  J_b = pi R_b^4 / 4 (second moment of area, m^4; polar moment 2 J_b).
// Stiffnesses (Eqs. 2.53-2.54, 2.57-2.58; strain = deformation / L0):
//   normal  k_n = E_b A_b / L0 (N/m)     shear    k_s = G_b A_b / L0 (N/m), both shear axes
//   twist   k_t = 2 G_b J_b / L0 (N m/rad)   bending  k_b = E_b J_b / L0 (N m/rad), both axes
// with G_b = ratio E_b, ratio = bond k_T/k_N (apparent stiffnesses Eqs. 2.63-2.64 have the same
// ratio).  Damping (Eqs. 2.55-2.56, 2.59-2.60), ratio D of critical per mode:
//   c = 2 D sqrt(k m_r), m_r = m_i m_j/(m_i+m_j);  rotational c = 2 D sqrt(k I_r), I_r likewise.
//   (The seed prints sqrt(E_b A_b / L0) m_r; we read it as the critical-damping form, whose units
//   are N s/m.)
//
// Kinematics (total, not incremental; Obermayr et al. 2013 style, quaternions):
//   At bonding each particle stores its half of the bond, the arm from its centre to the joint
//   (middle of the gap), in its own body frame, and the bond stores q_ref = q_j0^-1 q_i0.
//   Translational deformation u = (x_j + q_j a_j) - (x_i + q_i a_i): the mismatch of the two
//   material joint points (m); u_n = u . n with n = (x_j - x_i)/|x_j - x_i|, u_s = u - u_n n.
//   Relative rotation dq = q_j q_ref q_i^-1 (world), rotation vector theta = 2 log(dq) (rad),
//   twist theta_t = (theta . n) n, bending theta_b = theta - theta_t.
//   A rigid motion of both particles leaves u = 0 and dq = 1 exactly (up to rounding).
// Potential energy (J):  E = 1/2 (k_n u_n^2 + k_s |u_s|^2 + k_t theta_t^2 + k_b |theta_b|^2).
// Forces and torques are its gradient, including the terms from the turning axis n, so a bonded
// system without damping conserves energy (to O(theta^3) per step: the rotation-vector Jacobian is
// taken to first order) and, exactly, linear and angular momentum.
// Stresses for breakage (Eqs. 2.61-2.62, elastic parts only; tension positive):
//   sigma = k_n u_n / A_b + beta_b |M_b| R_b / J_b,   tau = k_s |u_s| / A_b + beta_t |M_t| R_b / (2 J_b)
//   with M_b = k_b theta_b, M_t = k_t theta_t.  Breaks when sigma > sigma_c or tau > tau_c.
//   beta_b, beta_t in [0, 1]: the moment-contribution factor of PFC's parallel bond (pb_mcf, one
//   value for both); 1 gives Eqs. 2.61-2.62 as printed.  They scale only the strength check,
//   never the forces or torques.
// Limits: small strains (linear elastic beam); the bending/twist split about the current axis.
#pragma once
#include <cmath>
#include <numbers>

#include "core/types.h"

namespace porescale {

// Per-bond constants derived from the material values (bond_constants below).
struct BondConstants {
  double radius = 0, area = 0, inertia = 0;       // R_b m, A_b m^2, J_b m^4
  double k_n = 0, k_s = 0, k_t = 0, k_b = 0;       // N/m, N/m, N m/rad, N m/rad
  double c_n = 0, c_s = 0, c_t = 0, c_b = 0;       // N s/m, N s/m, N m s/rad, N m s/rad
  double inv_area = 0, bending_stress = 0, twist_stress = 0;  // 1/A_b (1/m^2), beta_b R_b/J_b, beta_t R_b/(2 J_b) (1/m^3)
  double tensile_strength = 0, shear_strength = 0;            // sigma_c, tau_c, Pa (copied here for the pass)
};

// Bond material: the values a scene gives.
struct BondMaterial {
  double youngs = 0;            // E_b, Pa
  double stiffness_ratio = 1;   // k_T/k_N of the bond; G_b = ratio E_b
  double lambda = 0.5;          // bond radius factor, Eq. 2.65
  double tensile_strength = 0;  // sigma_c, Pa
  double shear_strength = 0;    // tau_c, Pa
  double damping = 0;           // D, fraction of critical, per mode
  double bending_contribution = 1;  // beta_b: weight of the bending term in sigma (Eq. 2.61), [0, 1]
  double twist_contribution = 1;    // beta_t: weight of the twisting term in tau (Eq. 2.62), [0, 1]
};

inline BondConstants bond_constants(double youngs, double shear_modulus, double bond_radius, double length, double damping,
                                    double reduced_mass, double reduced_inertia, double bending_contribution = 1.0,
                                    double twist_contribution = 1.0) {
  BondConstants c;
  c.radius = bond_radius;
  c.area = std::numbers::pi * bond_radius * bond_radius;
  c.inertia = 0.25 * std::numbers::pi * bond_radius * bond_radius * bond_radius * bond_radius;
  c.k_n = youngs * c.area / length;
  c.k_s = shear_modulus * c.area / length;
  c.k_t = 2.0 * shear_modulus * c.inertia / length;
  c.k_b = youngs * c.inertia / length;
  c.c_n = 2.0 * damping * std::sqrt(c.k_n * reduced_mass);
  c.c_s = 2.0 * damping * std::sqrt(c.k_s * reduced_mass);
  c.c_t = 2.0 * damping * std::sqrt(c.k_t * reduced_inertia);
  c.c_b = 2.0 * damping * std::sqrt(c.k_b * reduced_inertia);
  c.inv_area = 1.0 / c.area;
  c.bending_stress = bending_contribution * bond_radius / c.inertia;
  c.twist_stress = twist_contribution * bond_radius / (2.0 * c.inertia);
  return c;
}

// Reference geometry of one bond (set when it is made).
struct BondReference {
  Vec3 arm_i, arm_j;  // body frames of i and j, m
  Quat q_ref;         // q_j0^-1 q_i0
  double length = 0;  // L0, m
};

// Makes the reference for particles at x_i, x_j (radii r_i, r_j, orientations q_i, q_j): the joint
// sits in the middle of the gap (or overlap) on the centre line.
inline BondReference bond_reference(const Vec3& xi, const Vec3& xj, double ri, double rj, const Quat& qi, const Quat& qj) {
  BondReference b;
  const Vec3 d = xj - xi;
  b.length = d.norm();
  const Vec3 n = d / b.length;
  const double half_gap = 0.5 * (b.length - ri - rj);
  b.arm_i = qi.conjugate() * (n * (ri + half_gap));
  b.arm_j = qj.conjugate() * (-n * (rj + half_gap));
  b.q_ref = qj.conjugate() * qi;
  return b;
}

// Rotation vector of a unit quaternion (w, v) on the w >= 0 hemisphere, rad: theta = f v with
// f = 2 atan2(|v|, w) / |v|.  Below |v|/w = 0.02 (a relative rotation of 2.3 degrees, beyond which
// bonds have broken in practice) atan(x)/x is its series to x^10 (truncation < 1e-18 relative),
// which avoids atan2 in the SIMD pass; `series_ok` says whether it applies.  With Exact off the
// series is returned regardless (for the caller to redo the bond when !series_ok).
template <bool Exact>
[[gnu::always_inline]] inline double rotation_factor(double s2, double w, bool& series_ok) {
  series_ok = s2 < 4e-4 * w * w;
  const double inv_w = 1.0 / w, x2 = s2 * inv_w * inv_w;
  constexpr double c3 = 1.0 / 3, c5 = 1.0 / 5, c7 = 1.0 / 7, c9 = 1.0 / 9, c11 = 1.0 / 11;
  const double series = 1.0 - x2 * (c3 - x2 * (c5 - x2 * (c7 - x2 * (c9 - x2 * c11))));
  double f = 2.0 * series * inv_w;
  if constexpr (Exact) {
    if (!series_ok) {
      const double s = std::sqrt(s2);
      f = 2.0 * std::atan2(s, w) / s;
    }
  }
  return f;
}

inline Vec3 rotation_vector(Quat q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  bool series_ok;
  return rotation_factor<true>(q.vec().squaredNorm(), q.w(), series_ok) * q.vec();
}

struct BondKinematics {
  Vec3 xi, xj, vi, vj, wi, wj;
  Quat qi, qj;
};

// One bond in plain doubles and without branches, so that the bond pass runs it in SIMD lanes.
// Inputs: x, v, w (3 each) and q (x, y, z, w) of i and j at offsets i3, j3 (i4, j4) of X, V, W
// (Q); the body-frame arms at b3 of AI, AJ and q_ref at b4 of QR.
// Outputs: force on j, torques on i and j, sigma, tau and the elastic energy.  The relative
// rotation uses the series of rotation_vector; when it does not apply (|v|/w >= 0.02) the
// function returns false, and with Exact = false (the SIMD pass) its outputs are to be recomputed
// with Exact = true (atan2, scalar).
struct BondResponse {
  double fj[3], ti[3], tj[3];    // force on j (on i: -force_j), N; torques on i and j, N m
  double sigma, tau;             // Eqs. 2.61-2.62, Pa
  double energy;                 // J
  double normal_force;           // k_n u_n, N (tension positive)
  double shear_force;            // k_s |u_s|, N
  double twist_moment;           // |M_t|, N m
  double bending_moment;         // |M_b|, N m
  Vec3 force_j() const { return {fj[0], fj[1], fj[2]}; }
  Vec3 torque_i() const { return {ti[0], ti[1], ti[2]}; }
  Vec3 torque_j() const { return {tj[0], tj[1], tj[2]}; }
};
// Damped = false (every bond of the pass has D = 0, so c_n = c_s = c_t = c_b = 0): the damping
// terms and the velocity loads are left out; the result is the same to the bit up to the sign
// of zeros.
template <bool Exact, bool Damped = true>
[[gnu::always_inline]] inline bool bond_kernel(const BondConstants& c, const double* X, const double* V, const double* W,
                                               const double* Q, int32_t i3, int32_t j3, int32_t i4, int32_t j4,
                                               const double* AI, const double* AJ, int32_t b3, const double* QR, int32_t b4,
                                               BondResponse& o) {
  // (base pointers and 32-bit offsets, not pointers to the elements: GCC 12 vectorises only the
  // former as gathers)
  const double xi[3] = {X[i3], X[i3 + 1], X[i3 + 2]}, xj[3] = {X[j3], X[j3 + 1], X[j3 + 2]};
  const double qi[4] = {Q[i4], Q[i4 + 1], Q[i4 + 2], Q[i4 + 3]}, qj[4] = {Q[j4], Q[j4 + 1], Q[j4 + 2], Q[j4 + 3]};
  const double arm_i[3] = {AI[b3], AI[b3 + 1], AI[b3 + 2]}, arm_j[3] = {AJ[b3], AJ[b3 + 1], AJ[b3 + 2]};
  const double qr[4] = {QR[b4], QR[b4 + 1], QR[b4 + 2], QR[b4 + 3]};
  // a' = a + w t + q_v x t, t = 2 q_v x a (Eigen's q * a)
  const auto rotate = [](const double* q, const double* a, double* r) {
    const double tx = 2.0 * (q[1] * a[2] - q[2] * a[1]), ty = 2.0 * (q[2] * a[0] - q[0] * a[2]), tz = 2.0 * (q[0] * a[1] - q[1] * a[0]);
    r[0] = a[0] + q[3] * tx + (q[1] * tz - q[2] * ty);
    r[1] = a[1] + q[3] * ty + (q[2] * tx - q[0] * tz);
    r[2] = a[2] + q[3] * tz + (q[0] * ty - q[1] * tx);
  };
  // Hamilton product r = a b, (x, y, z, w) order
  const auto mul = [](const double* a, const double* b, double* r) {
    r[3] = a[3] * b[3] - ((a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]);
    r[0] = a[3] * b[0] + b[3] * a[0] + (a[1] * b[2] - a[2] * b[1]);
    r[1] = a[3] * b[1] + b[3] * a[1] + (a[2] * b[0] - a[0] * b[2]);
    r[2] = a[3] * b[2] + b[3] * a[2] + (a[0] * b[1] - a[1] * b[0]);
  };
  const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
  const double len = std::sqrt((dx * dx + dy * dy) + dz * dz), inv_len = 1.0 / len;
  const double nx = dx * inv_len, ny = dy * inv_len, nz = dz * inv_len;
  double ai[3], aj[3];
  rotate(qi, arm_i, ai);
  rotate(qj, arm_j, aj);
  const double ux = (dx + aj[0]) - ai[0], uy = (dy + aj[1]) - ai[1], uz = (dz + aj[2]) - ai[2];
  const double un = (ux * nx + uy * ny) + uz * nz;
  const double usx = ux - un * nx, usy = uy - un * ny, usz = uz - un * nz;
  // relative rotation dq = q_j q_ref q_i^-1, on the w >= 0 hemisphere
  const double qic[4] = {-qi[0], -qi[1], -qi[2], qi[3]};
  double p[4], dq[4];
  mul(qj, qr, p);
  mul(p, qic, dq);
  const double sgn = dq[3] < 0.0 ? -1.0 : 1.0;
  const double rvx = sgn * dq[0], rvy = sgn * dq[1], rvz = sgn * dq[2], rw = sgn * dq[3];
  const double s2 = (rvx * rvx + rvy * rvy) + rvz * rvz;
  bool series_ok;
  const double fac = rotation_factor<Exact>(s2, rw, series_ok);
  const double thx = fac * rvx, thy = fac * rvy, thz = fac * rvz;
  const double tn = (thx * nx + thy * ny) + thz * nz;
  const double tbx = thx - tn * nx, tby = thy - tn * ny, tbz = thz - tn * nz;
  const double mx = c.k_t * tn * nx + c.k_b * tbx, my = c.k_t * tn * ny + c.k_b * tby, mz = c.k_t * tn * nz + c.k_b * tbz;
  const double an = (c.k_n - c.k_s) * un, at = (c.k_t - c.k_b) * tn;
  const double afx = (an * usx + at * tbx) * inv_len, afy = (an * usy + at * tby) * inv_len, afz = (an * usz + at * tbz) * inv_len;
  // damping on the joint-point velocity and the relative spin
  double mdx = 0.0, mdy = 0.0, mdz = 0.0, fdx = 0.0, fdy = 0.0, fdz = 0.0;
  if constexpr (Damped) {
    const double vi[3] = {V[i3], V[i3 + 1], V[i3 + 2]}, vj[3] = {V[j3], V[j3 + 1], V[j3 + 2]};
    const double wi[3] = {W[i3], W[i3 + 1], W[i3 + 2]}, wj[3] = {W[j3], W[j3 + 1], W[j3 + 2]};
    const double vrx = (vj[0] + (wj[1] * aj[2] - wj[2] * aj[1])) - (vi[0] + (wi[1] * ai[2] - wi[2] * ai[1]));
    const double vry = (vj[1] + (wj[2] * aj[0] - wj[0] * aj[2])) - (vi[1] + (wi[2] * ai[0] - wi[0] * ai[2]));
    const double vrz = (vj[2] + (wj[0] * aj[1] - wj[1] * aj[0])) - (vi[2] + (wi[0] * ai[1] - wi[1] * ai[0]));
    const double vn = (vrx * nx + vry * ny) + vrz * nz;
    const double wrx = wj[0] - wi[0], wry = wj[1] - wi[1], wrz = wj[2] - wi[2];
    const double wn = (wrx * nx + wry * ny) + wrz * nz;
    mdx = c.c_t * wn * nx + c.c_b * (wrx - wn * nx);
    mdy = c.c_t * wn * ny + c.c_b * (wry - wn * ny);
    mdz = c.c_t * wn * nz + c.c_b * (wrz - wn * nz);
    fdx = c.c_n * vn * nx + c.c_s * (vrx - vn * nx);
    fdy = c.c_n * vn * ny + c.c_s * (vry - vn * ny);
    fdz = c.c_n * vn * nz + c.c_s * (vrz - vn * nz);
  } else {
    (void)V;
    (void)W;
  }
  // total bond force f = elastic + damping (on the joint of j, reaction on i)
  const double fx = (c.k_n * un * nx + c.k_s * usx) + fdx;
  const double fy = (c.k_n * un * ny + c.k_s * usy) + fdy;
  const double fz = (c.k_n * un * nz + c.k_s * usz) + fdz;
  const double htx = 0.5 * (thy * mz - thz * my), hty = 0.5 * (thz * mx - thx * mz), htz = 0.5 * (thx * my - thy * mx);
  o.fj[0] = -fx - afx;
  o.fj[1] = -fy - afy;
  o.fj[2] = -fz - afz;
  o.tj[0] = -(aj[1] * fz - aj[2] * fy) - mx - htx - mdx;
  o.tj[1] = -(aj[2] * fx - aj[0] * fz) - my - hty - mdy;
  o.tj[2] = -(aj[0] * fy - aj[1] * fx) - mz - htz - mdz;
  o.ti[0] = (ai[1] * fz - ai[2] * fy) + mx - htx + mdx;
  o.ti[1] = (ai[2] * fx - ai[0] * fz) + my - hty + mdy;
  o.ti[2] = (ai[0] * fy - ai[1] * fx) + mz - htz + mdz;
  const double us2 = (usx * usx + usy * usy) + usz * usz, tb2 = (tbx * tbx + tby * tby) + tbz * tbz;
  o.normal_force = c.k_n * un;
  o.shear_force = c.k_s * std::sqrt(us2);
  o.twist_moment = std::abs(c.k_t * tn);
  o.bending_moment = c.k_b * std::sqrt(tb2);
  o.sigma = o.normal_force * c.inv_area + o.bending_moment * c.bending_stress;
  o.tau = o.shear_force * c.inv_area + o.twist_moment * c.twist_stress;
  o.energy = 0.5 * (((c.k_n * un * un + c.k_s * us2) + c.k_t * tn * tn) + c.k_b * tb2);
  return series_ok;
}

// Force, torques, stresses and energy of one bond, for any relative rotation.
inline void bond_response(const BondConstants& c, const BondReference& ref, const BondKinematics& s, BondResponse& out) {
  const double X[6] = {s.xi.x(), s.xi.y(), s.xi.z(), s.xj.x(), s.xj.y(), s.xj.z()};
  const double V[6] = {s.vi.x(), s.vi.y(), s.vi.z(), s.vj.x(), s.vj.y(), s.vj.z()};
  const double W[6] = {s.wi.x(), s.wi.y(), s.wi.z(), s.wj.x(), s.wj.y(), s.wj.z()};
  const double Q[8] = {s.qi.x(), s.qi.y(), s.qi.z(), s.qi.w(), s.qj.x(), s.qj.y(), s.qj.z(), s.qj.w()};
  bond_kernel<true>(c, X, V, W, Q, 0, 3, 0, 4, ref.arm_i.data(), ref.arm_j.data(), 0, ref.q_ref.coeffs().data(), 0, out);
}

// Break mode of a bond at stresses sigma, tau (0: intact).
enum class BreakMode : int32_t { intact = 0, tensile = 1, shear = 2, both = 3 };
inline BreakMode break_mode(double sigma, double tau, double sigma_c, double tau_c) {
  return static_cast<BreakMode>((sigma > sigma_c ? 1 : 0) | (tau > tau_c ? 2 : 0));
}

}  // namespace porescale

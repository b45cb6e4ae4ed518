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
//   sigma = k_n u_n / A_b + |M_b| R_b / J_b,   tau = k_s |u_s| / A_b + |M_t| R_b / (2 J_b)
//   with M_b = k_b theta_b, M_t = k_t theta_t.  Breaks when sigma > sigma_c or tau > tau_c.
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
  double inv_area = 0, bending_stress = 0, twist_stress = 0;  // 1/A_b (1/m^2), R_b/J_b, R_b/(2 J_b) (1/m^3)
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
};

inline BondConstants bond_constants(double youngs, double shear_modulus, double bond_radius, double length, double damping,
                                    double reduced_mass, double reduced_inertia) {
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
  c.bending_stress = bond_radius / c.inertia;
  c.twist_stress = bond_radius / (2.0 * c.inertia);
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

// Rotation vector of a unit quaternion (shortest rotation), rad: 2 atan2(|v|, w) v / |v|.  Below
// |v|/w = 0.02 (a relative rotation of 2.3 degrees, beyond which bonds have broken in practice)
// atan(x)/x is its series to x^10 (truncation < 1e-18 relative), which avoids atan2 in the pass.
inline Vec3 rotation_vector(Quat q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double s2 = v.squaredNorm(), w = q.w();
  if (s2 < 4e-4 * w * w) {
    const double inv_w = 1.0 / w, x2 = s2 * inv_w * inv_w;
    constexpr double c3 = 1.0 / 3, c5 = 1.0 / 5, c7 = 1.0 / 7, c9 = 1.0 / 9, c11 = 1.0 / 11;
    const double series = 1.0 - x2 * (c3 - x2 * (c5 - x2 * (c7 - x2 * (c9 - x2 * c11))));
    return (2.0 * series * inv_w) * v;
  }
  const double s = std::sqrt(s2);
  return (2.0 * std::atan2(s, w) / s) * v;
}

struct BondKinematics {
  Vec3 xi, xj, vi, vj, wi, wj;
  Quat qi, qj;
};

struct BondResponse {
  Vec3 force_j = Vec3::Zero();   // on j, N; on i: -force_j
  Vec3 torque_i = Vec3::Zero();  // N m
  Vec3 torque_j = Vec3::Zero();
  double sigma = 0, tau = 0;     // Eqs. 2.61-2.62, Pa
  double energy = 0;             // J
  double normal_force = 0;       // k_n u_n, N (tension positive)
  double shear_force = 0;        // k_s |u_s|, N
  double twist_moment = 0;       // |M_t|, N m
  double bending_moment = 0;     // |M_b|, N m
};

// Force, torques, stresses and energy of one bond.
[[gnu::always_inline]] inline void bond_response(const BondConstants& c, const BondReference& ref, const BondKinematics& s, BondResponse& out) {
  const Vec3 d = s.xj - s.xi;
  const double len = d.norm(), inv_len = 1.0 / len;
  const Vec3 n = d * inv_len;
  const Vec3 ai = s.qi * ref.arm_i, aj = s.qj * ref.arm_j;
  const Vec3 u = (d + aj) - ai;
  const double un = u.dot(n);
  const Vec3 us = u - un * n;
  // elastic force vector dE/du and the axis term dE/dn (tangential) / len
  const Vec3 fel = c.k_n * un * n + c.k_s * us;
  const Quat dq = s.qj * ref.q_ref * s.qi.conjugate();
  const Vec3 theta = rotation_vector(dq);
  const double tn = theta.dot(n);
  const Vec3 tb = theta - tn * n;
  const Vec3 moment = c.k_t * tn * n + c.k_b * tb;
  const Vec3 axis_force = ((c.k_n - c.k_s) * un * us + (c.k_t - c.k_b) * tn * tb) * inv_len;
  // damping on the joint-point velocity and the relative spin
  const Vec3 vrel = (s.vj + s.wj.cross(aj)) - (s.vi + s.wi.cross(ai));
  const double vn = vrel.dot(n);
  const Vec3 fd = c.c_n * vn * n + c.c_s * (vrel - vn * n);
  const Vec3 wrel = s.wj - s.wi;
  const double wn = wrel.dot(n);
  const Vec3 md = c.c_t * wn * n + c.c_b * (wrel - wn * n);
  const Vec3 f = fel + fd;
  const Vec3 half_turn = 0.5 * theta.cross(moment);
  out.force_j = -f - axis_force;
  out.torque_j = -aj.cross(f) - moment - half_turn - md;
  out.torque_i = ai.cross(f) + moment - half_turn + md;
  out.normal_force = c.k_n * un;
  out.shear_force = c.k_s * us.norm();
  out.twist_moment = std::abs(c.k_t * tn);
  out.bending_moment = c.k_b * tb.norm();
  out.sigma = out.normal_force * c.inv_area + out.bending_moment * c.bending_stress;
  out.tau = out.shear_force * c.inv_area + out.twist_moment * c.twist_stress;
  out.energy = 0.5 * (c.k_n * un * un + c.k_s * us.squaredNorm() + c.k_t * tn * tn + c.k_b * tb.squaredNorm());
}

// Break mode of a bond at stresses sigma, tau (0: intact).
enum class BreakMode : int32_t { intact = 0, tensile = 1, shear = 2, both = 3 };
inline BreakMode break_mode(double sigma, double tau, double sigma_c, double tau_c) {
  return static_cast<BreakMode>((sigma > sigma_c ? 1 : 0) | (tau > tau_c ? 2 : 0));
}

}  // namespace porescale

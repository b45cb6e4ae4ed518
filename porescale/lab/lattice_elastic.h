// Elastic constants of a bonded FCC lattice of equal spheres, from the bond stiffnesses (stateless).
//
//   C11 = sqrt(2) (k_n + k_s) / L,   C12 = (k_n - k_s) / (sqrt(2) L),   C44 = (k_n + k_s) / (sqrt(2) L)
//   E_100 = (C11 - C12)(C11 + 2 C12) / (C11 + C12) = 2 sqrt(2) k_n (k_n + 3 k_s) / ((3 k_n + k_s) L)
//   nu_100 = C12 / (C11 + C12) = (k_n - k_s) / (3 k_n + k_s),   K0 = C12 / C11 = (k_n - k_s) / (2 (k_n + k_s))
//
// Units: k_n, k_s N/m (bond normal and shear stiffness, bond/bond_law.h: k_n = E_b A_b / L0,
// k_s = G_b A_b / L0); L m (nearest-neighbour centre distance, the bond length L0); C, E Pa; nu, K0 -.
// Geometry: spheres of radius R <= L/2 on an FCC lattice with the cubic axes along x, y, z, cubic
// cell a = sqrt(2) L holding 4 spheres (volume per sphere V_p = a^3/4 = L^3/sqrt 2), each sphere
// bonded to its 12 nearest neighbours l = L n, n = (+-1, +-1, 0)/sqrt 2 and permutations.
//
// Derivation.  Under an affine strain eps (symmetric) with the spheres not rotating, the joint
// points of bond_law.h move with the centres, so the bond deformation is u = eps l and the bond
// pulls the sphere at the start of l with f = k_n (n.u) n + k_s (u - (n.u) n).  This is the exact
// equilibrium: FCC is a Bravais lattice, so each sphere is a centre of inversion and the forces of
// its bonds l and -l cancel; its torque, sum_l (l/2) x f(l) = (k_s/2) sum_l l x (eps l), has
// components e_ijk eps_km sum_l l_j l_m = 4 L^2 e_ijk eps_kj = 0 (sum_l l l^T = 4 L^2 I by cubic
// symmetry, eps symmetric), so the spheres do not rotate and the bending and twist springs carry
// nothing.  The energy density is
//   w = (1/V_p) (1/2) sum_{6 bonds per sphere} (k_n u_n^2 + k_s |u_s|^2)
//     = L^2/(4 V_p) sum_{12 n} [ (k_n - k_s) (n.eps.n)^2 + k_s |eps.n|^2 ],
// and the Love-Weber stress sigma_ij = (1/V) sum_bonds f_i l_j (tension positive) equals
// dw/d eps_ij.  With the lattice sums over the 12 n: sum n_x^4 = 2, sum n_x^2 n_y^2 = 1, sum n_x^2 = 4,
//   C11 = d2w/d eps_xx^2         = (L^2/V_p)(k_n + k_s)
//   C12 = d2w/d eps_xx d eps_yy  = (L^2/(2 V_p))(k_n - k_s)
//   C44 = (1/4) d2w/d eps_xy^2   = (L^2/(2 V_p))(k_n + k_s)   (tensor shear eps_xy = eps_yx)
// which with L^2/V_p = sqrt(2)/L gives the formulas above.  For central springs (k_s = 0) this is
// the nearest-neighbour Born-von Karman fcc result C11 = 2 C12 = 2 C44 = 2 k_n / a, which obeys
// the Cauchy relation C12 = C44 (central pair forces, every atom a centre of symmetry; Born &
// Huang 1954, Dynamical Theory of Crystal Lattices).  Shear springs break it: C44 - C12 = sqrt(2) k_s / L.
// Uniaxial stress along a cube axis (sigma_xx = sigma_yy = 0) gives E_100 and nu_100 from the cubic
// compliances; uniaxial strain (eps_xx = eps_yy = 0) gives sigma_xx / sigma_zz = K0 = C12 / C11.
// Stability (C11 > |C12|, C11 + 2 C12 = 2 sqrt(2) k_n / L > 0, C44 > 0) holds for every k_n > 0,
// k_s >= 0; nu_100 and K0 are negative when k_s > k_n.
//
// Limits: small strains (linear bonds, geometry of the reference state); a perfect, infinite (or
// periodic) lattice: a finite block adds surface and edge layers whose spheres lack bonds and
// rotate (their torques no longer cancel), which perturbs a few layers next to the boundary (the
// outer planes of a face lack their outward bonds: a block of n cells loaded through its faces is
// softer by O(1/n) when its stress is taken over the lattice extent n a); bonds intact and grain
// contacts open (L - 2R larger than what the strain closes), so that only bonds act; the bond
// damping, being viscous, adds nothing at rest.  Directions other than the cube axes need the
// full cubic tensor (the lattice is anisotropic: Zener ratio 2 C44 / (C11 - C12) = 2 (k_n + k_s) /
// (k_n + 3 k_s), 1 only for k_s = k_n).
#pragma once

namespace porescale::lab {

struct CubicElastic {
  double c11 = 0, c12 = 0, c44 = 0;  // Pa, Voigt notation, cubic axes
  double youngs_100 = 0;             // E along a cube axis, uniaxial stress, Pa
  double poisson_100 = 0;            // lateral contraction / axial strain there, -
  double k0 = 0;                     // sigma_lateral / sigma_axial under uniaxial strain along a cube axis, -
  double bulk = 0;                   // (C11 + 2 C12) / 3, Pa
};

// From the bond stiffnesses k_n, k_s (N/m) and the nearest-neighbour distance L (m).  Throws
// porescale::Error naming the argument when k_n <= 0, k_s < 0 or L <= 0 (or one is not finite).
CubicElastic fcc_bonded_elastic(double normal_stiffness, double shear_stiffness, double spacing);

// Convenience from the bond material of bond_law.h: E_b (Pa), stiffness_ratio = G_b / E_b (-),
// lambda (-), sphere radius R (m) and spacing L (m, >= 2R): R_b = lambda R, A_b = pi R_b^2,
// k_n = E_b A_b / L, k_s = ratio k_n (bond_constants of bond_law.h).  Throws porescale::Error when
// R <= 0, lambda <= 0, L < 2R, or as above.
CubicElastic fcc_bonded_elastic(double bond_youngs, double stiffness_ratio, double lambda, double radius, double spacing);

}  // namespace porescale::lab

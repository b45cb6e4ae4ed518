// Analysis of virtual lab test curves: the headline numbers a rock-mechanics lab reports.
//   Triaxial / UCS (seed section 5.3): tangent Young's modulus and Poisson's ratio at a fraction
//     (40%) of peak on the pre-peak branch, peak and residual deviatoric stress, axial strain at
//     peak, and the brittleness index of Meng et al. (2015), seed Eq. 5.1:
//       BI_p = BI_p1 BI_p2 = (tau_p - tau_r) / tau_p * log10|k_ac / MPa| / 10,
//     k_ac the slope of the line from the peak to the start of the residual stage.
//   Mohr-Coulomb fit of peak strengths over confinements, seed Eq. 2.37:
//       sigma_1 = q sigma_3 + UCS,  q = (1 + sin phi) / (1 - sin phi),  UCS = 2 S0 sqrt(q).
//   Uniaxial strain (seed section 6.3): porosity from the vertical strain, Eq. 6.2
//       phi = (phi0 - eps_zz) / (1 - eps_zz);
//     Kozeny-Carman permeability, Eq. 6.3, k = D_a^2 / 150 phi^3 / (1 - phi)^2, with the harmonic
//     mean grain size of Eq. 6.4, D_a = 1 / sum(f_i / D_i) (f_i fractions summing to 1).
// Units: stresses Pa, strains dimensionless (compression positive; radial strain negative when
// the sample bulges), sizes m, permeability m^2.  k_ac is in Pa per unit strain; BI_p2 takes it in
// MPa as Eq. 5.1 does and is clipped to [0, 1].
// Limits: curves must be sampled in order of increasing axial strain; the residual stage is taken
// as the mean of the last `residual_tail` fraction of the strain range, and it starts at the first
// post-peak point within `residual_band` of the total drop above that mean.
#pragma once
#include <cstddef>
#include <vector>

namespace porescale::lab {

struct TriaxialCurve {
  std::vector<double> axial_strain;       // eps_a, compression positive
  std::vector<double> radial_strain;      // eps_r (optional: empty for no Poisson's ratio)
  std::vector<double> deviatoric_stress;  // sigma_1 - sigma_3, Pa
};

struct TriaxialOptions {
  double modulus_fraction = 0.4;   // E and nu at this fraction of the peak (seed Table 5.2: 40%)
  double modulus_window = 0.1;     // fit over [fraction - window, fraction + window] x peak
  double residual_tail = 0.1;      // residual = mean over this last fraction of the strain range
  double residual_band = 0.05;     // residual stage starts within this fraction of the drop
};

struct TriaxialResult {
  double peak_Pa = 0.0;
  double strain_at_peak = 0.0;
  double residual_Pa = 0.0;
  double youngs_Pa = 0.0;          // tangent modulus at modulus_fraction of peak
  double poisson = 0.0;            // -d eps_r / d eps_a there (NaN without radial strain)
  double k_ac_Pa = 0.0;            // |slope| from peak to the start of the residual stage
  double strain_at_residual = 0.0; // where the residual stage starts
  double bi_p1 = 0.0, bi_p2 = 0.0, bi_p = 0.0;
  bool post_peak = false;          // false: the curve has no post-peak drop (BI_p = 0)
};

// Throws porescale::Error on curves too short or of mismatched lengths.
TriaxialResult analyse_triaxial(const TriaxialCurve& c, const TriaxialOptions& o = {});

struct MohrCoulomb {
  double q = 0.0;                  // slope of sigma_1 over sigma_3
  double ucs_Pa = 0.0;             // intercept
  double friction_angle_rad = 0.0; // phi
  double cohesion_Pa = 0.0;        // S0
  double r2 = 0.0;                 // coefficient of determination of the line
};

// Least-squares line sigma_1 = q sigma_3 + UCS through >= 2 (sigma_3, sigma_1) peak states.
MohrCoulomb fit_mohr_coulomb(const std::vector<double>& sigma3_Pa, const std::vector<double>& sigma1_Pa);

// Eq. 6.2.
double porosity_from_strain(double porosity0, double strain_zz);
// Eq. 6.4: sizes D_i (m) with fractions f_i (any positive weights; normalised here).
double harmonic_mean_size(const std::vector<double>& sizes_m, const std::vector<double>& fractions);
// Eq. 6.3, m^2.
double kozeny_carman(double size_m, double porosity);

// Least-squares slope and intercept of y over x (helper shared by the fits above).
struct Line {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
};
Line fit_line(const double* x, const double* y, size_t n);

}  // namespace porescale::lab

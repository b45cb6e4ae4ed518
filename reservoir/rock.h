// Rock and fluid properties of the depletion model, as functions of the vertical effective stress
// s = sigma_v - alpha p (Pa; uniaxial-strain path, sigma_v constant during depletion) and of
// pore pressure p (Pa).
//
// Fluid (slightly compressible): rho(p) = rho_ref exp(c_f (p - p_ref))   [kg/m^3, c_f in 1/Pa]
//
// Rock, either from a uniaxial_strain table (docs/tables.md, interpolated by monotone cubic
// Hermite in s, permeability in ln k) or closed forms for testing:
//   porosity      phi(s) = phi_i (1 - c_phi (s - s_i))          c_phi: pore compressibility, 1/Pa
//   permeability  k(s)   = k_i exp(-gamma (s - s_i))            gamma: stress sensitivity, 1/Pa
// Vertical compaction strain relative to the initial state (positive = shortening):
//   from the table's strain_zz:  e(s) = (eps(s) - eps(s_i)) / (1 - eps(s_i))
//   else from porosity, seed Eq. 6.2 phi = (phi_0 - e)/(1 - e) solved for e:
//                                e(s) = (phi_i - phi(s)) / (1 - phi(s))
// Load-path memory: each state carries s_max, the largest effective stress the rock has carried
// (>= s_i: the rock starts normally consolidated).  For s >= s_max the loading (virgin) branch
// above holds; below it the unloading/reloading branch through the loading branch's point at s_max:
//   table (uniaxial_strain_unloading, which starts where the loading run ended):
//     phi(s) = phi_L(s_max) + phi_U(s) - phi_U(s_max),   ln k(s) = ln k_L(s_max) + ln k_U(s) - ln k_U(s_max),
//     eps(s) = eps_L(s_max) + eps_U(s) - eps_U(s_max)
//   elastic (constrained modulus M of unloading, Pa):
//     e(s) = e_L(s_max) - (s_max - s)/M,   phi(s) = phi_L(s_max) + P(e(s)) - P(e_L(s_max)),
//     P(e) = (phi_i - e)/(1 - e) (seed Eq. 6.2),  k = k_L(s_max) KC(phi)/KC(phi_L(s_max)),
//     KC(phi) = phi^3/(1 - phi)^2 (Kozeny-Carman, seed Eq. 6.3, grain size unchanged)
//   closed form: phi(s) = phi_L(s_max) - phi_i c_u (s - s_max),  k(s) = k_L(s_max) exp(-gamma_u (s - s_max))
// so crushing is irreversible: the porosity and permeability lost on the virgin branch come back
// only by the (stiffer) unloading branch's elastic part.  `reversible` ignores s_max (the loading
// branch both ways).
// Limits: a table is only valid over its effective-stress axis; outside it evaluation throws
// (upscale::TableError naming the table) unless extrapolation was asked for.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "table.h"
#include "table_io.h"

namespace reservoir {

struct Fluid {
  double viscosity_Pa_s = 1e-3;
  double compressibility_per_Pa = 0;  // c_f
  double reference_density = 1000;    // rho_ref, kg/m^3 (also converts mass rates to volume rates)
  double reference_pressure = 0;      // p_ref, Pa
  double density(double p) const;
  double ddensity_dp(double p) const;
  // rho(p) - rho(p0) without cancellation (expm1).
  double density_change(double p, double p0) const;
};

class Rock {
 public:
  // Closed forms around the initial effective stress s_i.
  // With opm_form the pore volume follows OPM Flow's ROCK keyword, phi = phi_i (1 + X + X^2/2) with
  // X = c_phi alpha (p - p_i) = -c_phi (s - s_i), instead of the linear phi_i (1 + X).
  static Rock closed_form(double initial_effective_stress_Pa, double porosity_i, double pore_compressibility_per_Pa,
                          double permeability_i_m2, double stress_sensitivity_per_Pa, bool opm_form = false);
  // From a uniaxial_strain table: columns effective_stress_Pa, porosity, and permeability_m2 or
  // k_over_k0 (then permeability_i_m2 is required); strain_zz optional.  With permeability_i_m2 given
  // and permeability_m2 tabulated, k(s) = k_i k_tab(s)/k_tab(s_i) (the table supplies the shape).
  static Rock from_table(const upscale::TableData& table, double initial_effective_stress_Pa,
                         std::optional<double> permeability_i_m2, bool extrapolate);

  enum class Unloading { reversible, table, elastic, closed_form };
  // The unloading/reloading branch (see the header).  table: a uniaxial_strain table over a
  // decreasing-load run (its axis may end below the loading table's last node, which is then its
  // first point); elastic: the constrained modulus M, Pa; closed_form: c_u, gamma_u in 1/Pa.
  void set_unloading_table(const upscale::TableData& unloading);
  void set_unloading_elastic(double modulus_Pa);
  void set_unloading_closed_form(double pore_compressibility_per_Pa, double stress_sensitivity_per_Pa);
  Unloading unloading() const { return unloading_; }
  bool has_memory() const { return unloading_ != Unloading::reversible; }
  // The lowest effective stress the unloading branch reaches (-inf unless a table bounds it).
  double min_unloading_stress() const { return u_min_; }

  // Every property at effective stress s after a largest past stress s_max (kLoading: the loading
  // branch whatever s is, as a rock without memory).
  static constexpr double kLoading = -1e300;
  // With `unloading` the unloading branch through s_max holds above s_max too (a cell that the
  // model keeps on its unloading branch for a step, depletion.h).
  double porosity(double s, double s_max = kLoading, bool unloading = false) const;
  double dporosity_ds(double s, double s_max = kLoading, bool unloading = false) const;
  double porosity_change(double s, double s_max = kLoading, bool unloading = false) const;  // phi(s) - phi_i
  // phi(s) - phi_i and dphi/ds in one table search.
  void porosity_change_and_derivative(double s, double& dphi, double& dphi_ds, double s_max = kLoading, bool unloading = false) const;
  double permeability(double s, double s_max = kLoading, bool unloading = false) const;
  double dpermeability_ds(double s, double s_max = kLoading, bool unloading = false) const;
  // k and dk/ds together.
  void permeability_and_derivative(double s, double s_max, double& k, double& dk_ds, bool unloading = false) const;
  double compaction_strain(double s, double s_max = kLoading, bool unloading = false) const;  // e(s), relative to the initial state
  double initial_effective_stress() const { return s_i_; }
  double initial_porosity() const { return phi_i_; }
  double initial_permeability() const { return k_i_; }
  // The effective-stress range where the rock is defined (infinite for closed forms / extrapolation).
  double min_stress() const { return s_min_; }
  double max_stress() const { return s_max_; }
  std::string description() const { return description_; }

 private:
  Rock() = default;
  bool unloads(double s, double s_max, bool forced) const {
    return unloading_ != Unloading::reversible && s_max > kLoading && (forced || s < s_max);
  }
  // The loading branch.
  void loading_porosity(double s, double& dphi, double& dphi_ds) const;
  void loading_permeability(double s, double& k, double& dk_ds) const;
  double loading_strain(double s) const;  // eps relative to the initial state (compaction_strain on the loading branch)
  Unloading unloading_ = Unloading::reversible;
  double m_u_ = 0, c_u_ = 0, gamma_u_ = 0, u_min_ = -1e300;
  std::shared_ptr<const upscale::Table1D> phi_u_, k_u_, eps_u_;
  double s_i_ = 0, phi_i_ = 0, k_i_ = 0, c_phi_ = 0, gamma_ = 0, k_scale_ = 1, eps_i_ = 0;
  bool opm_form_ = false;
  double s_min_ = -1e300, s_max_ = 1e300;
  std::shared_ptr<const upscale::Table1D> phi_, k_, eps_;
  std::string description_;
};

}  // namespace reservoir

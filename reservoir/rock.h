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

  double porosity(double s) const;
  double dporosity_ds(double s) const;
  double porosity_change(double s) const;  // phi(s) - phi_i
  // phi(s) - phi_i and dphi/ds in one table search.
  void porosity_change_and_derivative(double s, double& dphi, double& dphi_ds) const;
  double permeability(double s) const;
  double dpermeability_ds(double s) const;
  double compaction_strain(double s) const;  // e(s), relative to the initial state
  double initial_effective_stress() const { return s_i_; }
  double initial_porosity() const { return phi_i_; }
  double initial_permeability() const { return k_i_; }
  // The effective-stress range where the rock is defined (infinite for closed forms / extrapolation).
  double min_stress() const { return s_min_; }
  double max_stress() const { return s_max_; }
  std::string description() const { return description_; }

 private:
  Rock() = default;
  double s_i_ = 0, phi_i_ = 0, k_i_ = 0, c_phi_ = 0, gamma_ = 0, k_scale_ = 1, eps_i_ = 0;
  bool opm_form_ = false;
  double s_min_ = -1e300, s_max_ = 1e300;
  std::shared_ptr<const upscale::Table1D> phi_, k_, eps_;
  std::string description_;
};

}  // namespace reservoir

#include "rock.h"

#include <cmath>

namespace reservoir {

double Fluid::density(double p) const {
  return reference_density * std::exp(compressibility_per_Pa * (p - reference_pressure));
}
double Fluid::ddensity_dp(double p) const { return compressibility_per_Pa * density(p); }
double Fluid::density_change(double p, double p0) const {
  return density(p0) * std::expm1(compressibility_per_Pa * (p - p0));
}

Rock Rock::closed_form(double s_i, double phi_i, double c_phi, double k_i, double gamma, bool opm_form) {
  Rock r;
  r.opm_form_ = opm_form;
  r.s_i_ = s_i;
  r.phi_i_ = phi_i;
  r.c_phi_ = c_phi;
  r.k_i_ = k_i;
  r.gamma_ = gamma;
  r.description_ = opm_form ? "closed form: phi = phi_i (1 + X + X^2/2), X = -c_phi (s - s_i) (OPM's ROCK), k = k_i exp(-gamma (s - s_i))"
                            : "closed form: phi = phi_i (1 - c_phi (s - s_i)), k = k_i exp(-gamma (s - s_i))";
  return r;
}

Rock Rock::from_table(const upscale::TableData& t, double s_i, std::optional<double> k_i, bool extrapolate) {
  using upscale::Interpolation;
  using upscale::Table1D;
  if (!t.kind().empty() && t.kind() != "uniaxial_strain")
    throw upscale::TableError(t.source + ": kind '" + t.kind() + "', expected uniaxial_strain");
  const auto& s = t.column("effective_stress_Pa");
  for (double phi : t.column("porosity"))
    if (!(phi > 0 && phi < 1)) throw upscale::TableError(t.source + ": porosity " + std::to_string(phi) + " is outside (0, 1)");
  Rock r;
  r.s_i_ = s_i;
  r.phi_ = std::make_shared<Table1D>(t.source + " porosity", s, t.column("porosity"), extrapolate,
                                     Interpolation::monotone_cubic);
  if (t.has("permeability_m2")) {
    r.k_ = std::make_shared<Table1D>(t.source + " permeability_m2", s, t.column("permeability_m2"), extrapolate,
                                     Interpolation::monotone_cubic, true);
  } else {
    if (!k_i) throw upscale::TableError(t.source + ": has k_over_k0 but no permeability_m2; the field must give the initial permeability");
    r.k_ = std::make_shared<Table1D>(t.source + " k_over_k0", s, t.column("k_over_k0"), extrapolate,
                                     Interpolation::monotone_cubic, true);
  }
  if (t.has("strain_zz"))
    r.eps_ = std::make_shared<Table1D>(t.source + " strain_zz", s, t.column("strain_zz"), extrapolate,
                                       Interpolation::monotone_cubic);
  if (!extrapolate) {
    r.s_min_ = s.front();
    r.s_max_ = s.back();
  }
  r.phi_i_ = (*r.phi_)(s_i);
  const double k_tab_i = (*r.k_)(s_i);
  r.k_scale_ = k_i ? *k_i / k_tab_i : 1.0;
  r.k_i_ = k_tab_i * r.k_scale_;
  if (r.eps_) r.eps_i_ = (*r.eps_)(s_i);
  r.description_ = "table " + t.source + " (monotone cubic in effective stress, permeability in ln k; compaction from " +
                   (r.eps_ ? "strain_zz" : "porosity, seed Eq. 6.2") + ")";
  return r;
}

// Closed form: X = -c_phi (s - s_i); linear phi = phi_i (1 + X), OPM's ROCK phi = phi_i (1 + X + X^2/2).
double Rock::porosity(double s) const { return phi_ ? (*phi_)(s) : phi_i_ + porosity_change(s); }
double Rock::dporosity_ds(double s) const {
  double dphi = 0, d = 0;
  porosity_change_and_derivative(s, dphi, d);
  return d;
}
double Rock::porosity_change(double s) const {
  double dphi = 0, d = 0;
  porosity_change_and_derivative(s, dphi, d);
  return dphi;
}
void Rock::porosity_change_and_derivative(double s, double& dphi, double& dphi_ds) const {
  if (phi_) {
    phi_->value_and_derivative(s, dphi, dphi_ds);
    dphi -= phi_i_;
    return;
  }
  const double x = -c_phi_ * (s - s_i_);
  dphi = phi_i_ * (opm_form_ ? x + 0.5 * x * x : x);
  dphi_ds = -phi_i_ * c_phi_ * (opm_form_ ? 1 + x : 1.0);
}
double Rock::dpermeability_ds(double s) const {
  return k_ ? k_scale_ * k_->derivative(s) : -gamma_ * permeability(s);
}
double Rock::permeability(double s) const {
  return k_ ? k_scale_ * (*k_)(s) : k_i_ * std::exp(-gamma_ * (s - s_i_));
}
double Rock::compaction_strain(double s) const {
  if (eps_) return ((*eps_)(s) - eps_i_) / (1 - eps_i_);
  const double phi = porosity(s);
  return (phi_i_ - phi) / (1 - phi);
}

}  // namespace reservoir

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
void Rock::loading_porosity(double s, double& dphi, double& dphi_ds) const {
  if (phi_) {
    phi_->value_and_derivative(s, dphi, dphi_ds);
    dphi -= phi_i_;
    return;
  }
  const double x = -c_phi_ * (s - s_i_);
  dphi = phi_i_ * (opm_form_ ? x + 0.5 * x * x : x);
  dphi_ds = -phi_i_ * c_phi_ * (opm_form_ ? 1 + x : 1.0);
}
void Rock::loading_permeability(double s, double& k, double& dk_ds) const {
  if (k_) {
    k_->value_and_derivative(s, k, dk_ds);
    k *= k_scale_;
    dk_ds *= k_scale_;
    return;
  }
  k = k_i_ * std::exp(-gamma_ * (s - s_i_));
  dk_ds = -gamma_ * k;
}
double Rock::loading_strain(double s) const {
  if (eps_) return ((*eps_)(s) - eps_i_) / (1 - eps_i_);
  double dphi, d;
  loading_porosity(s, dphi, d);
  const double phi = phi_i_ + dphi;
  return (phi_i_ - phi) / (1 - phi);
}

namespace {
// Seed Eq. 6.2 mapping of compaction e (relative to the initial state) to porosity, and its derivative.
double porosity_of_strain(double phi_i, double e) { return (phi_i - e) / (1 - e); }
double dporosity_of_strain(double phi_i, double e) { return (phi_i - 1) / ((1 - e) * (1 - e)); }
// Kozeny-Carman's porosity factor phi^3/(1 - phi)^2 and d ln of it / d phi.
double kozeny(double phi) { return phi * phi * phi / ((1 - phi) * (1 - phi)); }
double dln_kozeny(double phi) { return 3 / phi + 2 / (1 - phi); }
}  // namespace

void Rock::set_unloading_table(const upscale::TableData& t) {
  using upscale::Interpolation;
  using upscale::Table1D;
  if (!t.kind().empty() && t.kind() != "uniaxial_strain")
    throw upscale::TableError(t.source + ": kind '" + t.kind() + "', expected uniaxial_strain (its unloading branch)");
  if (!phi_) throw upscale::TableError(t.source + ": an unloading table needs the rock's loading branch from a table too");
  std::vector<double> s = t.column("effective_stress_Pa"), phi = t.column("porosity");
  const char* kname = t.has("permeability_m2") ? "permeability_m2" : "k_over_k0";
  std::vector<double> k = t.column(kname), eps = t.has("strain_zz") ? t.column("strain_zz") : std::vector<double>{};
  // The unloading run starts where the loading run ended: the loading table's last node is the
  // branch's first point when the unloading axis stops below it.
  const double top = phi_->axis().back();
  if (s.back() < top) {
    s.push_back(top);
    phi.push_back(phi_->values().back());
    if (std::string(kname) == "permeability_m2" && k_->name().ends_with("permeability_m2")) k.push_back(k_->values().back());
    else throw upscale::TableError(t.source + ": its axis ends at " + std::to_string(t.column("effective_stress_Pa").back()) +
                                   " Pa, below the loading table's last node " + std::to_string(top) +
                                   " Pa, where the unloading starts; joining them needs permeability_m2 in both tables");
    if (!eps.empty()) {
      if (!eps_) throw upscale::TableError(t.source + ": has strain_zz but the loading table has none");
      eps.push_back(eps_->values().back());
    }
  }
  for (double x : phi)
    if (!(x > 0 && x < 1)) throw upscale::TableError(t.source + ": porosity " + std::to_string(x) + " is outside (0, 1)");
  const bool extrapolate = s_min_ < -1e299;
  phi_u_ = std::make_shared<Table1D>(t.source + " porosity (unloading)", s, phi, extrapolate, Interpolation::monotone_cubic);
  k_u_ = std::make_shared<Table1D>(t.source + " " + kname + " (unloading)", s, k, extrapolate, Interpolation::monotone_cubic, true);
  if (!eps.empty() && eps_)
    eps_u_ = std::make_shared<Table1D>(t.source + " strain_zz (unloading)", s, eps, extrapolate, Interpolation::monotone_cubic);
  unloading_ = Unloading::table;
  if (!extrapolate) u_min_ = s.front();
  description_ += "; unloading/reloading below the largest past stress along " + t.source;
}

void Rock::set_unloading_elastic(double modulus_Pa) {
  unloading_ = Unloading::elastic;
  m_u_ = modulus_Pa;
  description_ += "; unloading/reloading below the largest past stress elastic, constrained modulus " + std::to_string(modulus_Pa) +
                  " Pa (porosity by seed Eq. 6.2, permeability by Kozeny-Carman)";
}

void Rock::set_unloading_closed_form(double c_u, double gamma_u) {
  unloading_ = Unloading::closed_form;
  c_u_ = c_u;
  gamma_u_ = gamma_u;
  description_ += "; unloading/reloading below the largest past stress: phi = phi_L(s_max) - phi_i c_u (s - s_max), "
                  "k = k_L(s_max) exp(-gamma_u (s - s_max))";
}

void Rock::porosity_change_and_derivative(double s, double& dphi, double& dphi_ds, double s_max, bool unloading) const {
  if (!unloads(s, s_max, unloading)) return loading_porosity(s, dphi, dphi_ds);
  double dphi_m, d_m;
  loading_porosity(s_max, dphi_m, d_m);
  switch (unloading_) {
    case Unloading::table: {
      double pu, dpu;
      phi_u_->value_and_derivative(s, pu, dpu);
      dphi = dphi_m + pu - (*phi_u_)(s_max);
      dphi_ds = dpu;
      return;
    }
    case Unloading::elastic: {
      const double e_m = loading_strain(s_max), e = e_m - (s_max - s) / m_u_;
      dphi = dphi_m + porosity_of_strain(phi_i_, e) - porosity_of_strain(phi_i_, e_m);
      dphi_ds = dporosity_of_strain(phi_i_, e) / m_u_;
      return;
    }
    case Unloading::closed_form:
      dphi = dphi_m - phi_i_ * c_u_ * (s - s_max);
      dphi_ds = -phi_i_ * c_u_;
      return;
    case Unloading::reversible:
      break;
  }
}

double Rock::porosity(double s, double s_max, bool unloading) const {
  double dphi = 0, d = 0;
  porosity_change_and_derivative(s, dphi, d, s_max, unloading);
  return phi_i_ + dphi;
}
double Rock::dporosity_ds(double s, double s_max, bool unloading) const {
  double dphi = 0, d = 0;
  porosity_change_and_derivative(s, dphi, d, s_max, unloading);
  return d;
}
double Rock::porosity_change(double s, double s_max, bool unloading) const {
  double dphi = 0, d = 0;
  porosity_change_and_derivative(s, dphi, d, s_max, unloading);
  return dphi;
}

void Rock::permeability_and_derivative(double s, double s_max, double& k, double& dk_ds, bool unloading) const {
  if (!unloads(s, s_max, unloading)) return loading_permeability(s, k, dk_ds);
  double k_m, dk_m;
  loading_permeability(s_max, k_m, dk_m);
  switch (unloading_) {
    case Unloading::table: {
      double ku, dku;
      k_u_->value_and_derivative(s, ku, dku);
      k = k_m * ku / (*k_u_)(s_max);
      dk_ds = k * dku / ku;
      return;
    }
    case Unloading::elastic: {
      const double phi_m = porosity(s_max), phi = porosity(s, s_max, true);
      k = k_m * kozeny(phi) / kozeny(phi_m);
      dk_ds = k * dln_kozeny(phi) * dporosity_ds(s, s_max, true);
      return;
    }
    case Unloading::closed_form:
      k = k_m * std::exp(-gamma_u_ * (s - s_max));
      dk_ds = -gamma_u_ * k;
      return;
    case Unloading::reversible:
      break;
  }
}
double Rock::permeability(double s, double s_max, bool unloading) const {
  double k, d;
  permeability_and_derivative(s, s_max, k, d, unloading);
  return k;
}
double Rock::dpermeability_ds(double s, double s_max, bool unloading) const {
  double k, d;
  permeability_and_derivative(s, s_max, k, d, unloading);
  return d;
}

double Rock::compaction_strain(double s, double s_max, bool unloading) const {
  if (!unloads(s, s_max, unloading)) return loading_strain(s);
  if (unloading_ == Unloading::elastic) return loading_strain(s_max) - (s_max - s) / m_u_;
  if (unloading_ == Unloading::table && eps_u_) {
    const double eps = (*eps_)(s_max) + (*eps_u_)(s) - (*eps_u_)(s_max);
    return (eps - eps_i_) / (1 - eps_i_);
  }
  const double phi = porosity(s, s_max, true);
  return (phi_i_ - phi) / (1 - phi);
}

}  // namespace reservoir

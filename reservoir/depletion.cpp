#include "depletion.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <numbers>

namespace reservoir {

void Grid::build() {
  const size_t n = static_cast<size_t>(cells);
  face.assign(n + 1, 0);
  centre.assign(n, 0);
  volume.assign(n, 0);
  g_minus.assign(n, 0);
  g_plus.assign(n, 0);
  const double pi = std::numbers::pi;
  for (size_t j = 0; j <= n; ++j) {
    const double f = static_cast<double>(j) / static_cast<double>(n);
    face[j] = geometry == Geometry::linear ? inner + f * (outer - inner) : inner * std::pow(outer / inner, f);
  }
  face[n] = outer;
  const double area = width * thickness;
  for (size_t i = 0; i < n; ++i) {
    if (geometry == Geometry::linear) {
      centre[i] = 0.5 * (face[i] + face[i + 1]);
      volume[i] = area * (face[i + 1] - face[i]);
      g_minus[i] = area / (centre[i] - face[i]);
      g_plus[i] = area / (face[i + 1] - centre[i]);
    } else {
      centre[i] = std::sqrt(face[i] * face[i + 1]);
      volume[i] = pi * (face[i + 1] * face[i + 1] - face[i] * face[i]) * thickness;
      g_minus[i] = 2 * pi * thickness / std::log(centre[i] / face[i]);
      g_plus[i] = 2 * pi * thickness / std::log(face[i + 1] / centre[i]);
    }
  }
}

double Grid::total_volume() const {
  double v = 0;
  for (double x : volume) v += x;
  return v;
}

Depletion::Depletion(DepletionSetup setup) : s_(std::move(setup)) {
  periods_ = s_.well.periods();
  s_.grid.build();
  n_ = static_cast<size_t>(s_.grid.cells);
  v_total_ = s_.grid.total_volume();
  const double rho = s_.fluid.density(s_.initial_pressure_Pa);
  const double phi = s_.rock.porosity(s_.vertical_stress_Pa - s_.biot * s_.initial_pressure_Pa);
  content0_.assign(n_, rho * phi);  // uniform initial state
  rho_i_ = rho;
  s_max_.assign(n_, s_.rock.initial_effective_stress());  // normally consolidated
  unloading_.assign(n_, 0);
  p_guess_.assign(n_, s_.initial_pressure_Pa);
  p_.assign(n_, 0);
  k_.assign(n_, 0);
  rho_.assign(n_, 0);
  transport_ = s_.transport;
  c_.assign(n_, 0);
  const Grid& g = s_.grid;
  switch (s_.well.model) {
    case WellModel::face:
      if (g.geometry != Geometry::linear) throw porelab::Error("[well] key 'model' = \"face\": only a linear grid has a well face");
      t_well_geom_ = g.g_minus[0];
      break;
    case WellModel::given:
      t_well_geom_ = s_.well.connection_factor_m3 / s_.rock.initial_permeability();
      break;
    case WellModel::peaceman: {
      const bool radial = g.geometry == Geometry::radial;
      const double dx = g.face[1] - g.face[0];
      const double r_eq = radial ? g.centre[0] : 0.14 * std::sqrt(dx * dx + g.width * g.width);
      const double r_w = radial ? g.inner : s_.well.radius_m;
      const double d = std::log(r_eq / r_w) + s_.well.skin;
      if (!(d > 0))
        throw porelab::Error(fmt::format("[well] ln(r_eq / r_w) + skin = {:.4g} must be > 0 (r_eq = {:.4g} m, {}; r_w = {:.4g} m, skin {:.6g}): "
                                         "a larger first cell or a smaller well radius or skin magnitude",
                                         d, r_eq, radial ? "the first cell centre" : "0.14 sqrt(dx^2 + width^2)", r_w, s_.well.skin));
      t_well_geom_ = 2 * std::numbers::pi * g.thickness / d;
      break;
    }
  }
  t_outer_geom_ = g.g_plus[n_ - 1];
}

double Depletion::dcontent_dp(size_t i, double p) const {
  const double sig = s_.vertical_stress_Pa - s_.biot * p;
  double dphi, dphi_ds;
  s_.rock.porosity_change_and_derivative(sig, dphi, dphi_ds, branch_stress(i), unloading_[i]);
  return s_.fluid.density(p) * (s_.fluid.compressibility_per_Pa * (s_.rock.initial_porosity() + dphi) - s_.biot * dphi_ds);
}

double Depletion::pressure_from_removed(size_t i, double removed) const {
  const Fluid& f = s_.fluid;
  const double p_i = s_.initial_pressure_Pa, phi_i = s_.rock.initial_porosity();
  double p = p_guess_[i];
  // g falls with p (the content rises): a bracket [lo, hi] of the root, narrowed at every iterate,
  // and bisection where a Newton step would leave it (a rock with memory has a kink at s_max)
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 100; ++it) {
    const double sig = s_.vertical_stress_Pa - s_.biot * p;
    double dphi, dphi_ds;
    s_.rock.porosity_change_and_derivative(sig, dphi, dphi_ds, branch_stress(i), unloading_[i]);
    // rho(p) = rho_i (1 + x), rho - rho_i = rho_i x, x = expm1(c_f (p - p_i)): one expm1 for both
    const double x = std::expm1(f.compressibility_per_Pa * (p - p_i));
    const double rho = rho_i_ * (1 + x);
    // content_0 - content(p) = -(rho (phi - phi_i) + phi_i (rho - rho_i))
    const double g = -(rho * dphi + phi_i * rho_i_ * x) - removed;
    const double dg = -rho * (f.compressibility_per_Pa * (phi_i + dphi) - s_.biot * dphi_ds);  // -d content/dp
    if (!(dg < 0))
      throw SolverError("cell " + std::to_string(i) + ": stored mass does not increase with pressure at p = " + std::to_string(p) +
                        " Pa (porosity table not monotone?)");
    if (g > 0) lo = std::max(lo, p);
    else hi = std::min(hi, p);
    double dp = -g / dg;
    if (std::isfinite(lo) && std::isfinite(hi) && !(p + dp > lo && p + dp < hi)) {
      dp = 0.5 * (lo + hi) - p;
      p += dp;
      if (hi - lo <= 4 * std::numeric_limits<double>::epsilon() * (std::abs(p) + 1e5)) {
        p_guess_[i] = p;
        return p;
      }
      continue;
    }
    p += dp;
    // Quadratic convergence: a step below 1e-9 leaves an error of order 1e-18, below rounding.
    if (std::abs(dp) <= 1e-9 * (std::abs(p) + 1e5)) {
      p_guess_[i] = p;
      return p;
    }
  }
  throw SolverError("cell " + std::to_string(i) + ": pressure from stored mass did not converge");
}

double Depletion::well_conductance(double p0, double k0) const {
  return s_.fluid.density(p0) * k0 * t_well_geom_ / s_.fluid.viscosity_Pa_s;
}

std::vector<WellPeriod> Well::periods() const {
  if (!schedule.empty()) return schedule;
  WellPeriod p;
  p.end_s = std::numeric_limits<double>::infinity();
  p.control = control == Control::bhp ? WellPeriod::Control::bhp : WellPeriod::Control::rate;
  p.bhp_Pa = bhp_Pa;
  p.rate_m3_per_s = rate_m3_per_s;
  p.limit_Pa = bhp_limit_Pa;
  return {p};
}

double Depletion::held_pressure() const {
  const WellPeriod& w = period();
  if (w.control == WellPeriod::Control::bhp) return w.bhp_Pa;
  if (w.control == WellPeriod::Control::rate && on_limit_) return w.limit_Pa;
  return NAN;
}

double Depletion::well_mass_rate(double p0, double k0) const {
  const double held = held_pressure();
  if (!std::isnan(held)) return well_conductance(p0, k0) * (p0 - held);
  return period().control == WellPeriod::Control::shut ? 0.0 : s_.fluid.reference_density * period().rate_m3_per_s;
}

double Depletion::limit_margin(double p0, double k0) const {
  const WellPeriod& w = period();
  const double sign = w.rate_m3_per_s < 0 ? -1.0 : 1.0;
  return sign * (well_conductance(p0, k0) * (p0 - w.limit_Pa) - s_.fluid.reference_density * w.rate_m3_per_s);
}

int Depletion::rhs(double, const double* u, double* du) {
  try {
    const double mu = s_.fluid.viscosity_Pa_s;
    const Grid& g = s_.grid;
    std::fill(du, du + state_size(), 0.0);
    for (size_t i = 0; i < n_; ++i) {
      p_[i] = pressure_from_removed(i, u[iu(i)]);
      k_[i] = s_.rock.permeability(s_.vertical_stress_Pa - s_.biot * p_[i], branch_stress(i), unloading_[i]);
      rho_[i] = s_.fluid.density(p_[i]);
      if (transport_) c_[i] = u[iw(i)] / (content0_[i] - u[iu(i)]);
    }
    for (size_t i = 0; i + 1 < n_; ++i) {
      const double T = 1.0 / (mu * (1.0 / (k_[i] * g.g_plus[i]) + 1.0 / (k_[i + 1] * g.g_minus[i + 1])));
      const double F = 0.5 * (rho_[i] + rho_[i + 1]) * T * (p_[i] - p_[i + 1]);  // kg/s from i to i+1
      du[iu(i)] += F / g.volume[i];
      du[iu(i + 1)] -= F / g.volume[i + 1];
      if (transport_) {  // upwind
        const double G = F * (F >= 0 ? c_[i] : c_[i + 1]);
        du[iw(i)] -= G / g.volume[i];
        du[iw(i + 1)] += G / g.volume[i + 1];
      }
    }
    const double qw = well_mass_rate(p_[0], k_[0]);
    du[iu(0)] += qw / g.volume[0];
    du[kProduced] = qw / v_total_;
    if (transport_) {
      const double tw = qw * (qw >= 0 ? c_[0] : s_.injected_concentration);  // tracer out of the well cell
      du[iw(0)] -= tw / g.volume[0];
      du[kTracerProduced] = tw / v_total_;
    }
    double qb = 0;
    const size_t l = n_ - 1;
    if (s_.outer.constant_pressure) {
      const double rho_b = 0.5 * (s_.fluid.density(s_.outer.pressure_Pa) + rho_[l]);
      qb = rho_b * k_[l] * t_outer_geom_ / mu * (s_.outer.pressure_Pa - p_[l]);
      du[iu(l)] -= qb / g.volume[l];
      if (transport_) {  // inflow brings the resident brine (c = 0)
        const double tb = qb < 0 ? qb * c_[l] : 0.0;
        du[iw(l)] += tb / g.volume[l];
        du[i_tracer_influx()] = tb / v_total_;
      }
    }
    du[i_influx()] = qb / v_total_;
    return 0;
  } catch (const std::exception& e) {
    rhs_failure_ = e.what();
    return 1;  // recoverable: CVODE retries with a smaller step
  }
}

int Depletion::jacobian(const double* u, const Cvode::BandSetter& set) {
  try {
    const double mu = s_.fluid.viscosity_Pa_s, alpha = s_.biot;
    const Grid& g = s_.grid;
    std::vector<double> dpdu(n_), dk(n_), drho(n_), dc_du(n_), dc_dw(n_);
    for (size_t i = 0; i < n_; ++i) {
      p_[i] = pressure_from_removed(i, u[iu(i)]);
      const double sig = s_.vertical_stress_Pa - alpha * p_[i];
      double dk_ds;
      s_.rock.permeability_and_derivative(sig, branch_stress(i), k_[i], dk_ds, unloading_[i]);
      rho_[i] = s_.fluid.density(p_[i]);
      dpdu[i] = -1.0 / dcontent_dp(i, p_[i]);
      dk[i] = -alpha * dk_ds;  // dk/dp
      drho[i] = s_.fluid.ddensity_dp(p_[i]);
      if (transport_) {
        const double content = content0_[i] - u[iu(i)];
        c_[i] = u[iw(i)] / content;
        dc_du[i] = c_[i] / content;
        dc_dw[i] = 1.0 / content;
      }
    }
    // Entries are accumulated (a cell's row gathers from both faces), then set once each.
    std::map<std::pair<size_t, size_t>, double> J;
    for (size_t i = 0; i + 1 < n_; ++i) {
      const double a = 1.0 / (k_[i] * g.g_plus[i]), b = 1.0 / (k_[i + 1] * g.g_minus[i + 1]);
      const double T = 1.0 / (mu * (a + b));
      const double dp = p_[i] - p_[i + 1], rhobar = 0.5 * (rho_[i] + rho_[i + 1]);
      const double dTdk_i = T * T * mu * a / k_[i], dTdk_j = T * T * mu * b / k_[i + 1];
      const double dF_dpi = 0.5 * drho[i] * T * dp + rhobar * dTdk_i * dk[i] * dp + rhobar * T;
      const double dF_dpj = 0.5 * drho[i + 1] * T * dp + rhobar * dTdk_j * dk[i + 1] * dp - rhobar * T;
      const double dF_dui = dF_dpi * dpdu[i], dF_duj = dF_dpj * dpdu[i + 1];
      J[{iu(i), iu(i)}] += dF_dui / g.volume[i];
      J[{iu(i), iu(i + 1)}] += dF_duj / g.volume[i];
      J[{iu(i + 1), iu(i)}] -= dF_dui / g.volume[i + 1];
      J[{iu(i + 1), iu(i + 1)}] -= dF_duj / g.volume[i + 1];
      if (transport_) {
        const double F = rhobar * T * dp;
        const size_t up = F >= 0 ? i : i + 1;
        // G = F c_up: its derivatives by u_i, u_j, w_up
        const double dG_dui = dF_dui * c_[up] + (up == i ? F * dc_du[i] : 0.0);
        const double dG_duj = dF_duj * c_[up] + (up == i + 1 ? F * dc_du[i + 1] : 0.0);
        const double dG_dwup = F * dc_dw[up];
        for (const auto& [row, sign, vol] : {std::tuple{iw(i), -1.0, g.volume[i]}, std::tuple{iw(i + 1), 1.0, g.volume[i + 1]}}) {
          J[{row, iu(i)}] += sign * dG_dui / vol;
          J[{row, iu(i + 1)}] += sign * dG_duj / vol;
          J[{row, iw(up)}] += sign * dG_dwup / vol;
        }
      }
    }
    double dqw_du0 = 0;
    if (const double p_w = held_pressure(); !std::isnan(p_w)) {
      const double G = t_well_geom_ / mu;
      dqw_du0 = ((drho[0] * k_[0] + rho_[0] * dk[0]) * G * (p_[0] - p_w) + rho_[0] * k_[0] * G) * dpdu[0];
    }
    J[{iu(0), iu(0)}] += dqw_du0 / g.volume[0];
    J[{kProduced, iu(0)}] += dqw_du0 / v_total_;
    if (transport_) {
      const double qw = well_mass_rate(p_[0], k_[0]);
      const bool producing = qw >= 0;
      const double cx = producing ? c_[0] : s_.injected_concentration;
      const double dT_du0 = dqw_du0 * cx + (producing ? qw * dc_du[0] : 0.0), dT_dw0 = producing ? qw * dc_dw[0] : 0.0;
      J[{iw(0), iu(0)}] -= dT_du0 / g.volume[0];
      J[{iw(0), iw(0)}] -= dT_dw0 / g.volume[0];
      J[{kTracerProduced, iu(0)}] += dT_du0 / v_total_;
      J[{kTracerProduced, iw(0)}] += dT_dw0 / v_total_;
    }
    const size_t l = n_ - 1;
    if (s_.outer.constant_pressure) {
      const double G = t_outer_geom_ / mu, pb = s_.outer.pressure_Pa;
      const double rho_b = 0.5 * (s_.fluid.density(pb) + rho_[l]);
      const double dqb_dul = ((0.5 * drho[l] * k_[l] + rho_b * dk[l]) * G * (pb - p_[l]) - rho_b * k_[l] * G) * dpdu[l];
      J[{iu(l), iu(l)}] -= dqb_dul / g.volume[l];
      J[{i_influx(), iu(l)}] += dqb_dul / v_total_;
      if (transport_) {
        const double qb = rho_b * k_[l] * G * (pb - p_[l]);
        if (qb < 0) {
          const double dT_du = dqb_dul * c_[l] + qb * dc_du[l], dT_dw = qb * dc_dw[l];
          J[{iw(l), iu(l)}] += dT_du / g.volume[l];
          J[{iw(l), iw(l)}] += dT_dw / g.volume[l];
          J[{i_tracer_influx(), iu(l)}] += dT_du / v_total_;
          J[{i_tracer_influx(), iw(l)}] += dT_dw / v_total_;
        }
      }
    }
    for (const auto& [ij, v] : J) set(static_cast<long>(ij.first), static_cast<long>(ij.second), v);
    return 0;
  } catch (const std::exception& e) {
    rhs_failure_ = e.what();
    return 1;
  }
}

Snapshot Depletion::snapshot(double t, const std::vector<double>& u) const {
  Snapshot o;
  o.time_s = t;
  const Grid& g = s_.grid;
  o.pressure_Pa.resize(n_);
  o.effective_stress_Pa.resize(n_);
  o.porosity.resize(n_);
  o.k_over_k0.resize(n_);
  o.compaction_m.resize(n_);
  o.max_effective_stress_Pa.resize(n_);
  o.unloading_branch.resize(n_);
  if (transport_) {
    o.concentration.assign(n_, 0.0);
    o.exposure_s.assign(n_, 0.0);
  }
  double pv = 0, pv_p = 0, vol_dh = 0, stored = 0;
  for (size_t i = 0; i < n_; ++i) {
    const double p = pressure_from_removed(i, u[iu(i)]);
    const double s = s_.vertical_stress_Pa - s_.biot * p;
    o.pressure_Pa[i] = p;
    o.effective_stress_Pa[i] = s;
    o.max_effective_stress_Pa[i] = unloading_[i] ? s_max_[i] : std::max(s_max_[i], s);
    o.unloading_branch[i] = unloading_[i] ? 1.0 : 0.0;
    o.porosity[i] = s_.rock.porosity(s, branch_stress(i), unloading_[i]);
    o.k_over_k0[i] = s_.rock.permeability(s, branch_stress(i), unloading_[i]) / s_.rock.initial_permeability();
    o.compaction_m[i] = g.thickness * s_.rock.compaction_strain(s, branch_stress(i), unloading_[i]);
    pv += o.porosity[i] * g.volume[i];
    pv_p += o.porosity[i] * g.volume[i] * p;
    vol_dh += g.volume[i] * o.compaction_m[i];
    stored += g.volume[i] * u[iu(i)];
    if (transport_) {
      o.concentration[i] = u[iw(i)] / (content0_[i] - u[iu(i)]);
      o.exposure_s[i] = exposure_.empty() ? 0.0 : exposure_[i];
      o.tracer_stored_kg += g.volume[i] * u[iw(i)];
    }
    o.compaction_max_m = std::max(o.compaction_max_m, o.compaction_m[i]);
  }
  o.mean_pressure_Pa = pv_p / pv;
  o.compaction_mean_m = vol_dh / v_total_;
  o.produced_kg = u[kProduced] * v_total_;
  o.influx_kg = u[i_influx()] * v_total_;
  if (transport_) {
    o.tracer_produced_kg = u[kTracerProduced] * v_total_;
    o.tracer_influx_kg = u[i_tracer_influx()] * v_total_;
    // the front: where the concentration first falls through one half, from the well outwards
    o.front_position_m = g.centre[0];
    for (size_t i = 0; i + 1 < n_; ++i) {
      if (o.concentration[i] >= 0.5 && o.concentration[i + 1] < 0.5) {
        const double f = (o.concentration[i] - 0.5) / (o.concentration[i] - o.concentration[i + 1]);
        o.front_position_m = g.centre[i] + f * (g.centre[i + 1] - g.centre[i]);
        break;
      }
      if (o.concentration[i] < 0.5) break;
      o.front_position_m = g.centre[i + 1];
    }
    if (o.concentration[0] < 0.5) o.front_position_m = g.geometry == Geometry::radial ? g.inner : 0.0;
  }
  o.stored_change_kg = stored;
  const double k0 = s_.rock.permeability(o.effective_stress_Pa[0], branch_stress(0), unloading_[0]);
  o.well_rate_kg_per_s = well_mass_rate(o.pressure_Pa[0], k0);
  o.on_pressure_limit = on_limit_;
  o.bhp_Pa = period().control == WellPeriod::Control::shut ? NAN
                                                             : o.pressure_Pa[0] - o.well_rate_kg_per_s / well_conductance(o.pressure_Pa[0], k0);
  return o;
}

SolveResult Depletion::run(const std::vector<double>& times, const SolveOptions& opt,
                           const std::function<void(const Snapshot&)>& report) {
  const auto start = std::chrono::steady_clock::now();
  // Absolute tolerance: rtol x the stored-mass change per bulk volume of a typical drawdown.
  const double p0 = s_.initial_pressure_Pa;
  double dp = opt.pressure_scale_Pa;
  if (dp <= 0) {
    dp = 1e5;
    for (const auto& w : periods_) {
      if (w.control == WellPeriod::Control::bhp) dp = std::max(dp, std::abs(p0 - w.bhp_Pa));
      if (w.control == WellPeriod::Control::rate) dp = std::max(dp, std::abs(p0 - w.limit_Pa));
    }
  }
  CvodeOptions o;
  o.rtol = opt.rtol;
  s_max_.assign(n_, s_.rock.initial_effective_stress());
  unloading_.assign(n_, 0);
  const double atol_u = opt.rtol * dcontent_dp(0, p0) * dp;
  o.atol = {atol_u};
  if (transport_) {
    // tracer: a concentration of kConcentrationTolerance (or rtol) of the content
    o.atol.assign(state_size(), atol_u);
    for (size_t i = 0; i < n_; ++i) o.atol[iw(i)] = std::max(opt.rtol, kConcentrationTolerance) * content0_[i];
    o.atol[kTracerProduced] = o.atol[i_tracer_influx()] = opt.rtol * content0_[0];
  }
  o.max_steps = opt.max_steps;
  o.exact_linear_invariants = true;  // mass balance to rounding (see the header)
  if (opt.jacobian != SolveOptions::Jacobian::dense) {
    o.lower_bandwidth = transport_ ? 3 : 1;
    o.upper_bandwidth = transport_ ? 2 : 1;
  }
  std::vector<double> u(state_size(), 0.0);
  period_ = 0;
  on_limit_ = false;
  switch_times_.clear();
  Cvode cvode([this](double t, const double* y, double* ydot) { return rhs(t, y, ydot); }, u, 0.0, o);
  // exposure: a quadrature of each cell's concentration
  exposure_.clear();
  if (transport_)
    cvode.set_quadratures(std::vector<double>(n_, 0.0), [this](double, const double* y, double* q) {
      for (size_t i = 0; i < n_; ++i) q[i] = y[iw(i)] / (content0_[i] - y[iu(i)]);
      return 0;
    });
  if (opt.jacobian == SolveOptions::Jacobian::analytic)
    cvode.set_band_jacobian([this](double, const double* y, const Cvode::BandSetter& set) { return jacobian(y, set); });
  cvode.set_roots(1, [this](double, const double* y, double* g) {
    try {
      if (period().control != WellPeriod::Control::rate || on_limit_) {
        g[0] = 1.0;  // nothing to find in this period
        return 0;
      }
      const double p0 = pressure_from_removed(0, y[iu(0)]);
      g[0] = limit_margin(p0, s_.rock.permeability(s_.vertical_stress_Pa - s_.biot * p0, branch_stress(0), unloading_[0]));
      return 0;
    } catch (const std::exception& e) {
      rhs_failure_ = e.what();
      return -1;
    }
  });
  // A rate the well cannot deliver even as its period starts starts on the pressure limit (no
  // sign change to find).
  auto start_period = [&](const std::vector<double>& y, double t) {
    on_limit_ = false;
    if (period().control != WellPeriod::Control::rate) return;
    const double pw = pressure_from_removed(0, y[iu(0)]);
    if (limit_margin(pw, s_.rock.permeability(s_.vertical_stress_Pa - s_.biot * pw, branch_stress(0), unloading_[0])) <= 0) {
      on_limit_ = true;
      switch_times_.push_back(t);
    }
  };
  // Load-path memory: each cell's largest past effective stress, updated after every internal step
  // (the right-hand side is continuous there, since s = s_max puts a cell on both branches).
  Cvode::StepHook remember;
  // Each cell is on one branch for a whole step, chosen between steps from the accepted state, so
  // that no step's Newton iterates straddle the branches' kink.  On the loading branch s_max follows
  // the state; a fall of more than kMemoryLag below it turns the cell onto its unloading branch,
  // anchored at the current state (s_max = s: continuous); on the unloading branch a rise past
  // s_max returns it to the loading branch.
  if (s_.rock.has_memory())
    remember = [this](double, const double* y) {
      const double lag = memory_lag();
      for (size_t i = 0; i < n_; ++i) {
        // The last pressure computed for the cell (the last Newton iterate, within CVODE's Newton
        // tolerance of the accepted state) decides; the exact one only where the branch changes.
        const double s_est = s_.vertical_stress_Pa - s_.biot * p_guess_[i];
        const bool turns = unloading_[i] ? s_est > s_max_[i] - 0.5 * lag : s_est < s_max_[i] - 0.5 * lag;
        if (!turns) {
          if (!unloading_[i]) s_max_[i] = std::max(s_max_[i], s_est);
          continue;
        }
        const double s_now = s_.vertical_stress_Pa - s_.biot * pressure_from_removed(i, y[iu(i)]);
        if (!unloading_[i]) {
          if (s_now >= s_max_[i]) {
            s_max_[i] = s_now;
          } else if (s_now < s_max_[i] - lag) {
            unloading_[i] = 1;
            s_max_[i] = s_now;
          }
        } else if (s_now > s_max_[i]) {
          unloading_[i] = 0;
          s_max_[i] = s_now;
        }
      }
    };
  last_ = SolveResult{};
  start_period(u, 0.0);
  if (report) report(snapshot(0.0, u));
  std::vector<double> y = u;
  for (double t : times) {
    try {
      for (;;) {
        while (period_ + 1 < periods_.size() && period().end_s <= cvode.time()) {  // the next period starts here
          ++period_;
          cvode.reinit(cvode.time(), y);
          start_period(y, cvode.time());
        }
        if (cvode.time() >= t) break;
        // to t, or to the end of the period first
        const double goal = period_ + 1 < periods_.size() ? std::min(t, period().end_s) : t;
        // the right-hand side changes at a period's end: stop exactly there
        const bool period_end = period_ + 1 < periods_.size() && goal >= period().end_s;
        y = cvode.advance(goal, remember, period_end);
        while (cvode.root_found()) {
          // The bottom-hole pressure reached the period's limit: switch, restart, go on.
          on_limit_ = true;
          switch_times_.push_back(cvode.time());
          cvode.reinit(cvode.time(), y);
          y = cvode.advance(goal, remember, period_end);
        }
      }
      exposure_ = cvode.quadratures();
      if (report) report(snapshot(t, y));
    } catch (const SolverError& e) {
      last_.stats = cvode.stats();
      last_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::string msg = e.what();
      if (!rhs_failure_.empty()) msg += "; last right-hand-side failure: " + rhs_failure_;
      throw SolverError(msg);
    }
    ++last_.outputs;
  }
  last_.stats = cvode.stats();
  last_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return last_;
}

}  // namespace reservoir

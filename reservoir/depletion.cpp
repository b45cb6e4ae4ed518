#include "depletion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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
  s_.grid.build();
  n_ = static_cast<size_t>(s_.grid.cells);
  v_total_ = s_.grid.total_volume();
  const double rho = s_.fluid.density(s_.initial_pressure_Pa);
  const double phi = s_.rock.porosity(s_.vertical_stress_Pa - s_.biot * s_.initial_pressure_Pa);
  content0_.assign(n_, rho * phi);
  p_guess_.assign(n_, s_.initial_pressure_Pa);
  p_.assign(n_, 0);
  k_.assign(n_, 0);
  rho_.assign(n_, 0);
  const Grid& g = s_.grid;
  t_well_geom_ = g.geometry == Geometry::radial
                     ? 2 * std::numbers::pi * g.thickness / (std::log(g.centre[0] / g.inner) + s_.well.skin)
                     : g.g_minus[0];
  t_outer_geom_ = g.g_plus[n_ - 1];
}

double Depletion::pressure_from_content(size_t i, double content) const {
  const Fluid& f = s_.fluid;
  double p = p_guess_[i];
  for (int it = 0; it < 60; ++it) {
    const double s = s_.vertical_stress_Pa - s_.biot * p;
    const double phi = s_.rock.porosity(s), rho = f.density(p);
    const double g = rho * phi - content;
    const double dg = rho * (f.compressibility_per_Pa * phi - s_.biot * s_.rock.dporosity_ds(s));
    if (!(dg > 0)) throw SolverError("cell " + std::to_string(i) + ": stored mass does not increase with pressure at p = " +
                                     std::to_string(p) + " Pa (porosity table not monotone?)");
    const double dp = -g / dg;
    p += dp;
    if (std::abs(dp) <= 1e-13 * (std::abs(p) + 1e5)) {
      p_guess_[i] = p;
      return p;
    }
  }
  throw SolverError("cell " + std::to_string(i) + ": pressure from stored mass did not converge");
}

double Depletion::well_mass_rate(double p0, double k0, bool* limited) const {
  const double rho0 = s_.fluid.density(p0);
  const double conductance = rho0 * k0 * t_well_geom_ / s_.fluid.viscosity_Pa_s;  // kg/(s Pa)
  if (limited) *limited = false;
  if (s_.well.control == Well::Control::bhp) return conductance * (p0 - s_.well.bhp_Pa);
  const double target = s_.fluid.reference_density * s_.well.rate_m3_per_s;
  const double at_limit = conductance * (p0 - s_.well.bhp_limit_Pa);
  if (at_limit < target) {
    if (limited) *limited = true;
    return at_limit;
  }
  return target;
}

int Depletion::rhs(double, const double* u, double* du) {
  try {
    const double mu = s_.fluid.viscosity_Pa_s;
    const Grid& g = s_.grid;
    for (size_t i = 0; i < n_; ++i) {
      p_[i] = pressure_from_content(i, content0_[i] - u[1 + i]);
      k_[i] = s_.rock.permeability(s_.vertical_stress_Pa - s_.biot * p_[i]);
      rho_[i] = s_.fluid.density(p_[i]);
      du[1 + i] = 0;
    }
    for (size_t i = 0; i + 1 < n_; ++i) {
      const double T = 1.0 / (mu * (1.0 / (k_[i] * g.g_plus[i]) + 1.0 / (k_[i + 1] * g.g_minus[i + 1])));
      const double F = 0.5 * (rho_[i] + rho_[i + 1]) * T * (p_[i] - p_[i + 1]);  // kg/s from i to i+1
      du[1 + i] += F / g.volume[i];
      du[2 + i] -= F / g.volume[i + 1];
    }
    const double qw = well_mass_rate(p_[0], k_[0], nullptr);
    du[1] += qw / g.volume[0];
    du[0] = qw / v_total_;
    double qb = 0;
    if (s_.outer.constant_pressure) {
      const size_t l = n_ - 1;
      const double rho_b = 0.5 * (s_.fluid.density(s_.outer.pressure_Pa) + rho_[l]);
      qb = rho_b * k_[l] * t_outer_geom_ / mu * (s_.outer.pressure_Pa - p_[l]);
      du[1 + l] -= qb / g.volume[l];
    }
    du[n_ + 1] = qb / v_total_;
    return 0;
  } catch (const std::exception& e) {
    rhs_failure_ = e.what();
    return 1;  // recoverable: CVODE retries with a smaller step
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
  double pv = 0, pv_p = 0, vol_dh = 0, stored = 0;
  for (size_t i = 0; i < n_; ++i) {
    const double p = pressure_from_content(i, content0_[i] - u[1 + i]);
    const double s = s_.vertical_stress_Pa - s_.biot * p;
    o.pressure_Pa[i] = p;
    o.effective_stress_Pa[i] = s;
    o.porosity[i] = s_.rock.porosity(s);
    o.k_over_k0[i] = s_.rock.permeability(s) / s_.rock.initial_permeability();
    o.compaction_m[i] = g.thickness * s_.rock.compaction_strain(s);
    pv += o.porosity[i] * g.volume[i];
    pv_p += o.porosity[i] * g.volume[i] * p;
    vol_dh += g.volume[i] * o.compaction_m[i];
    stored += g.volume[i] * u[1 + i];
    o.compaction_max_m = std::max(o.compaction_max_m, o.compaction_m[i]);
  }
  o.mean_pressure_Pa = pv_p / pv;
  o.compaction_mean_m = vol_dh / v_total_;
  o.produced_kg = u[0] * v_total_;
  o.influx_kg = u[n_ + 1] * v_total_;
  o.stored_change_kg = stored;
  const double k0 = s_.rock.permeability(o.effective_stress_Pa[0]);
  o.well_rate_kg_per_s = well_mass_rate(o.pressure_Pa[0], k0, &o.on_pressure_limit);
  const double conductance = s_.fluid.density(o.pressure_Pa[0]) * k0 * t_well_geom_ / s_.fluid.viscosity_Pa_s;
  o.bhp_Pa = o.pressure_Pa[0] - o.well_rate_kg_per_s / conductance;
  return o;
}

SolveResult Depletion::run(const std::vector<double>& times, const SolveOptions& opt,
                           const std::function<void(const Snapshot&)>& report) {
  const auto start = std::chrono::steady_clock::now();
  // Absolute tolerance: rtol x the stored-mass change per bulk volume of a typical drawdown.
  const double p0 = s_.initial_pressure_Pa;
  double dp = opt.pressure_scale_Pa;
  if (dp <= 0) {
    const double p_well = s_.well.control == Well::Control::bhp ? s_.well.bhp_Pa : s_.well.bhp_limit_Pa;
    dp = std::max(1e5, std::abs(p0 - p_well));
  }
  const double s0 = s_.vertical_stress_Pa - s_.biot * p0;
  const double phi0 = s_.rock.porosity(s0), rho0 = s_.fluid.density(p0);
  const double dcontent_dp = rho0 * (s_.fluid.compressibility_per_Pa * phi0 - s_.biot * s_.rock.dporosity_ds(s0));
  CvodeOptions o;
  o.rtol = opt.rtol;
  o.atol = {opt.rtol * dcontent_dp * dp};
  o.max_steps = opt.max_steps;
  if (opt.banded) o.lower_bandwidth = o.upper_bandwidth = 1;
  std::vector<double> u(n_ + 2, 0.0);
  Cvode cvode([this](double t, const double* y, double* ydot) { return rhs(t, y, ydot); }, u, 0.0, o);
  SolveResult r;
  if (report) report(snapshot(0.0, u));
  for (double t : times) {
    try {
      const auto& y = cvode.advance(t);
      if (report) report(snapshot(t, y));
    } catch (const SolverError& e) {
      std::string msg = e.what();
      if (!rhs_failure_.empty()) msg += "; last right-hand-side failure: " + rhs_failure_;
      throw SolverError(msg);
    }
    ++r.outputs;
  }
  r.stats = cvode.stats();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace reservoir

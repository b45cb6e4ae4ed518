#include "verification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "analytic.h"

namespace reservoir::verification {
namespace {
constexpr double k = 1e-13, mu = 1e-3, phi_i = 0.25, c_phi = 1e-9, sigma_v = 60e6, p_i = 30e6;
constexpr double eta = k / (mu * phi_i * c_phi);

DepletionSetup base(int cells) {
  DepletionSetup s;
  s.grid.cells = cells;
  s.fluid.viscosity_Pa_s = mu;
  s.fluid.compressibility_per_Pa = 0;
  s.fluid.reference_density = 1000;
  s.fluid.reference_pressure = p_i;
  s.rock = Rock::closed_form(sigma_v - p_i, phi_i, c_phi, k, 0);
  s.biot = 1;
  s.vertical_stress_Pa = sigma_v;
  s.initial_pressure_Pa = p_i;
  return s;
}
}  // namespace

DepletionSetup linear_case(int cells) {
  DepletionSetup s = base(cells);
  s.grid.geometry = Geometry::linear;
  s.grid.inner = 0;
  s.grid.outer = 100;
  s.grid.thickness = 10;
  s.grid.width = 10;
  s.well.model = WellModel::face;  // the analytic solution holds the BHP on the x = 0 face
  s.well.control = Well::Control::bhp;
  s.well.bhp_Pa = 20e6;
  return s;
}

DepletionSetup radial_case(int cells, bool injection) {
  DepletionSetup s = base(cells);
  s.grid.geometry = Geometry::radial;
  s.grid.inner = 0.1;
  s.grid.outer = 2e4;
  s.grid.thickness = 10;
  s.well.control = Well::Control::rate;
  s.well.rate_m3_per_s = injection ? -0.01 : 0.01;
  s.well.bhp_limit_Pa = injection ? 1e12 : 0;  // never reached
  return s;
}

CaseResult run_linear(int cells, double rtol) {
  const DepletionSetup s = linear_case(cells);
  const double L = s.grid.outer, tau = L * L / eta;
  Depletion model(s);
  CaseResult r;
  SolveOptions o;
  o.rtol = rtol;
  r.solve = model.run({0.02 * tau, 0.1 * tau, 0.5 * tau}, o, [&](const Snapshot& snap) {
    if (snap.time_s == 0) return;
    const auto& x = model.setup().grid.centre;
    for (size_t i = 0; i < x.size(); ++i) {
      const double exact = analytic::linear_depletion(x[i], snap.time_s, L, eta, p_i, s.well.bhp_Pa);
      r.error = std::max(r.error, std::abs(snap.pressure_Pa[i] - exact) / (p_i - s.well.bhp_Pa));
    }
  });
  return r;
}

CaseResult run_radial(int cells, double rtol, bool injection) {
  const DepletionSetup s = radial_case(cells, injection);
  Depletion model(s);
  CaseResult r;
  SolveOptions o;
  o.rtol = rtol;
  o.pressure_scale_Pa = 1e6;
  r.solve = model.run({1e3, 1e4, 1e5}, o, [&](const Snapshot& snap) {
    if (snap.time_s == 0) return;
    const auto& rc = model.setup().grid.centre;
    for (size_t i = 0; i < rc.size(); ++i) {
      if (rc[i] < 1 || rc[i] > 100 || rc[i] * rc[i] / (4 * eta * snap.time_s) > 1) continue;
      // injection: the same line source with the sign reversed (a pressure rise)
      const double exact = analytic::theis_drawdown(rc[i], snap.time_s, std::abs(s.well.rate_m3_per_s), mu, k, s.grid.thickness, eta);
      const double change = injection ? snap.pressure_Pa[i] - p_i : p_i - snap.pressure_Pa[i];
      r.error = std::max(r.error, std::abs(change - exact) / exact);
    }
  });
  return r;
}

namespace {
constexpr double kTransportArea = 1, kTransportPorosity = 0.25, kTransportVelocity = 1.0 / 86400;  // m^2, 1, m/s
}

DepletionSetup transport_case(int cells) {
  DepletionSetup s;
  s.grid.geometry = Geometry::linear;
  s.grid.cells = cells;
  s.grid.inner = 0;
  s.grid.outer = 100;
  s.grid.thickness = 1;
  s.grid.width = kTransportArea;
  s.fluid.viscosity_Pa_s = 1e-3;
  s.fluid.compressibility_per_Pa = 1e-10;
  s.fluid.reference_density = 1000;
  s.fluid.reference_pressure = 20e6;
  s.initial_pressure_Pa = 20e6;
  s.vertical_stress_Pa = 40e6;
  s.rock = Rock::closed_form(20e6, kTransportPorosity, 0, 1e-12, 0);
  s.well.model = WellModel::face;
  s.well.control = Well::Control::rate;
  s.well.rate_m3_per_s = -kTransportVelocity * kTransportArea * kTransportPorosity;
  s.well.bhp_limit_Pa = 1e9;  // never reached
  s.outer.constant_pressure = true;
  s.outer.pressure_Pa = 20e6;
  s.transport = true;
  return s;
}

TransportResult run_transport(int cells, double rtol) {
  const DepletionSetup s = transport_case(cells);
  const double t_end = 50 * 86400.0, dx = s.grid.outer / cells;
  Depletion model(s);
  SolveOptions o;
  o.rtol = rtol;
  TransportResult r;
  r.solve = model.run({t_end}, o, [&](const Snapshot& snap) {
    if (snap.time_s == 0) return;
    const auto& x = model.setup().grid.centre;
    // the velocity the run has (the density varies by c_f dp ~ 3e-5 along the column)
    const double v = -snap.well_rate_kg_per_s / (snap.pressure_Pa.empty() ? 1 : s.fluid.density(snap.pressure_Pa[0])) /
                     (kTransportArea * kTransportPorosity);
    const double d_num = v * dx / 2;
    r.plug_front_m = v * snap.time_s;
    r.predicted_l1_m = 2 * std::sqrt(d_num * snap.time_s / std::numbers::pi);
    for (size_t i = 0; i < x.size(); ++i) {
      const double c = snap.concentration[i];
      // the cell average of the plug-flow step
      const double lo = x[i] - dx / 2;
      const double plug = std::clamp((r.plug_front_m - lo) / dx, 0.0, 1.0);
      r.plug_l1_m += std::abs(c - plug) * dx;
      r.dispersion_error = std::max(r.dispersion_error, std::abs(c - analytic::advection_dispersion_step(x[i], snap.time_s, v, d_num)));
    }
    r.front_m = snap.front_position_m;
    const double injected = -snap.tracer_produced_kg + snap.tracer_influx_kg;
    r.tracer_balance_error = std::abs(snap.tracer_stored_kg - injected) / injected;
  });
  return r;
}

DepletionSetup load_path_case(int cells) {
  DepletionSetup s = linear_case(cells);
  s.fluid.compressibility_per_Pa = 1e-10;
  s.rock.set_unloading_closed_form(c_phi / 5, 0);
  const double tau = s.grid.outer * s.grid.outer / eta;
  WellPeriod produce, inject;
  produce.end_s = 0.2 * tau;
  produce.control = inject.control = WellPeriod::Control::bhp;
  produce.bhp_Pa = 20e6;
  inject.end_s = std::numeric_limits<double>::infinity();
  inject.bhp_Pa = 40e6;
  s.well.schedule = {produce, inject};
  return s;
}

CycleResult run_load_path_cycle(int cells, double rtol) {
  const DepletionSetup s = load_path_case(cells);
  const double tau = s.grid.outer * s.grid.outer / eta;
  Depletion model(s);
  SolveOptions o;
  o.rtol = rtol;
  o.pressure_scale_Pa = 10e6;
  CycleResult r;
  r.solve = model.run({0.2 * tau, 0.4 * tau}, o, [&](const Snapshot& snap) {
    r.residual_compaction_m = snap.compaction_mean_m;
    for (double x : snap.max_effective_stress_Pa) r.max_past_stress_Pa = std::max(r.max_past_stress_Pa, x);
  });
  return r;
}

}  // namespace reservoir::verification


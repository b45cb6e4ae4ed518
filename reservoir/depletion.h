// Single-phase, slightly compressible depletion of one reservoir layer, 1-D linear or radial,
// by the finite-volume method of lines integrated with CVODE (BDF, analytic tridiagonal Jacobian).
//
// Mass balance per cell i (bulk volume V_i), vertical effective stress s = sigma_v - alpha p:
//   d(rho phi)_i/dt V_i = sum_faces F,   F_{i+1/2} = rhobar T_{i+1/2} (p_{i+1} - p_i)      [kg/s]
//   T_{i+1/2} = 1 / (mu (1/(k_i G+_i) + 1/(k_{i+1} G-_{i+1})))  (two half-cell conductances)
//   linear: G = A / (half-cell length);  radial: G = 2 pi h / ln(r_face / r_centre)   [m]
// Faces: linear uniform on [0, L] (A = width x thickness); radial geometric on [r_w, r_e], cell
// centres at the geometric mean of their faces.  The well connects to the first cell (WellModel):
//   q_w = rho_0 T_w (p_0 - p_wf),  T_w = k_0 W / mu   (radial Peaceman: W = 2 pi h / (ln(r_0/r_w) + skin))
// constant BHP, or constant rate q_target (volume at rho_ref; < 0 injects) until the bottom-hole
// pressure p_wf = p_0 - q_w/(rho_0 T_w) reaches p_limit (found by CVODE's root finding, g =
// sign(q) (rho_0 T_w (p_0 - p_limit) - rho_ref q_target)), then q_w = rho_0 T_w (p_0 - p_limit)
// for the rest of the period; or shut.  A schedule of such periods (WellPeriod) restarts the
// integration at each switch and period end (the right-hand side is not smooth across them).  The outer face is closed or
// held at a constant pressure (same half-cell conductance).
//
// State (so that total mass is a linear invariant that BDF with a difference-quotient Jacobian
// keeps to rounding): u_i = (rho phi)_i(0) - (rho phi)_i(t) [kg/m^3], plus u_P = produced mass and
// u_I = mass entered at the outer boundary, both divided by the total bulk volume.  Order
// [u_P, u_0 .. u_{N-1}, u_I] keeps the Jacobian tridiagonal.  p_i is recovered from
// rho(p) phi(sigma_v - alpha p) = (rho phi)_i by Newton's method per cell.
// Mass balance: M_produced - M_influx = sum_i V_i u_i.
// Transport (setup.transport): the injected brine's mass fraction c_i = w_i / (rho phi)_i, with
// w_i its mass per bulk volume, advected by the same fluxes, first-order upwind:
//   dw_i/dt V_i = -sum_faces F c_upwind,  the well: q_w c_0 out (production) or -q_w c_inj in
//   (injection); a constant-pressure boundary brings the resident brine (c = 0) in.
// The semi-discrete scheme's numerical dispersion is D_num = v dx / 2 (its modified equation), so
// a step front spreads as the advection-dispersion solution with D_num (Ogata & Banks 1961);
// verification.h measures it.  Exposure tau_i = integral of c_i dt (s): the time the cell has
// spent in injected brine, weighted by its fraction (a reaction first-order in it advances by
// tau), a CVODE quadrature (outside the Newton systems).  States W_P (tracer out through the
// well) and W_I (in at the boundary) close the tracer balance sum_i V_i w_i = V (W_I - W_P).
// Order [u_P, W_P, (u_i, w_i)..., u_I, W_I]: band 3/2.
// Load-path memory (Rock::has_memory): each cell is on its loading branch (s_max = the largest
// stress so far) or on its unloading branch through s_max, one branch for a whole CVODE step,
// switched between steps: a loading cell whose stress falls kMemoryLag (1e-4 s_i) below s_max
// turns onto its unloading branch anchored at its current stress (so the state is continuous), an
// unloading cell that rises past s_max returns to loading.  A turning cell thus follows its loading
// branch back for at most one step and the lag; no Newton iterate straddles the branches' kink.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "cvode.h"
#include "porelab/types.h"
#include "rock.h"

namespace reservoir {

enum class Geometry { linear, radial };

struct Grid {
  Geometry geometry = Geometry::linear;
  int cells = 100;
  double inner = 0;      // linear: 0 (the well face); radial: well radius r_w, m
  double outer = 100;    // linear: length L; radial: outer radius r_e, m
  double thickness = 10; // m
  double width = 1;      // linear only, m
  // derived by build()
  std::vector<double> face, centre, volume, g_minus, g_plus;
  void build();
  double total_volume() const;
};

// The well's connection to the first cell, q_w = rho_0 (k_0 / mu) W (p_0 - p_wf), W in m:
//   face (linear only): W = G-_0 = A / (dx/2), the x = 0 face of the first cell
//   peaceman: a vertical well at the first cell's centre (Peaceman 1978, as OPM Flow computes its
//     connection factor): W = 2 pi h / (ln(r_eq / r_w) + skin); linear cells dx x width:
//     r_eq = 0.14 sqrt(dx^2 + width^2) (isotropic k); radial: r_eq = r_0, the first cell centre
//   given: W = connection_factor / k_i (connection_factor = k W in m^3 at the initial state; OPM's
//     CF in cP rm3/day/bar is 8.64e12 x this), so the connection follows the well cell's
//     permeability (OPM's transmissibility multiplier of the well cell) as the others do.
enum class WellModel { face, peaceman, given };

// One period of the well's schedule.  rate > 0 produces, rate < 0 injects (volume at the reference
// density); a rate period switches to its pressure limit when the bottom-hole pressure reaches it
// (production: a minimum, bhp_limit; injection: a maximum, e.g. a fraction of the fracture
// pressure), found by root finding; bhp above the cell pressure injects; shut: no flow.
struct WellPeriod {
  enum class Control { bhp, rate, shut };
  double end_s = 0;                 // the period ends here (the last one: at the run's end)
  Control control = Control::bhp;
  double bhp_Pa = 0;
  double rate_m3_per_s = 0;
  double limit_Pa = 0;              // rate control: the pressure limit
};

struct Well {
  enum class Control { bhp, rate };
  // One period (control, bhp_Pa, rate_m3_per_s, bhp_limit_Pa), or `schedule` when it is not empty.
  std::vector<WellPeriod> schedule;
  std::vector<WellPeriod> periods() const;  // the schedule, or the one period
  Control control = Control::bhp;
  WellModel model = WellModel::peaceman;
  double radius_m = 0.1;            // peaceman on a linear grid (radial: the grid's well_radius)
  double connection_factor_m3 = 0;  // given
  double bhp_Pa = 0;                // control = bhp
  double rate_m3_per_s = 0;         // control = rate: volume at the reference density
  double bhp_limit_Pa = 0;          // control = rate: the pressure limit it switches to
  double skin = 0;                  // peaceman
};

struct OuterBoundary {
  bool constant_pressure = false;
  double pressure_Pa = 0;
};

struct DepletionSetup {
  Grid grid;
  Fluid fluid;
  Rock rock = Rock::closed_form(0, 0.3, 0, 1e-13, 0);
  double biot = 1;
  double vertical_stress_Pa = 0;    // total, constant
  double initial_pressure_Pa = 0;
  Well well;
  OuterBoundary outer;
  // Transport of the injected brine (mass fraction c, upwind on the Darcy flux) and each cell's
  // exposure time tau = integral of c dt.
  bool transport = false;
  double injected_concentration = 1;
};

// What the model looks like at one time.
struct Snapshot {
  double time_s = 0;
  std::vector<double> pressure_Pa, effective_stress_Pa, porosity, k_over_k0, compaction_m;
  std::vector<double> max_effective_stress_Pa;  // the largest past effective stress (load-path memory; on
                                                // the unloading branch its anchor)
  std::vector<double> unloading_branch;         // 1 where the cell is on its unloading/reloading branch
  double well_rate_kg_per_s = 0, bhp_Pa = 0;
  bool on_pressure_limit = false;   // rate control switched to the limit
  double produced_kg = 0, influx_kg = 0, stored_change_kg = 0;
  // with transport: the injected brine's mass fraction and exposure per cell, its masses, the front
  std::vector<double> concentration, exposure_s;
  double tracer_stored_kg = 0, tracer_produced_kg = 0, tracer_influx_kg = 0;  // produced: net out through the well (< 0: injected)
  double front_position_m = 0;  // where c falls through 1/2, from the well outwards
  double mean_pressure_Pa = 0;      // pore-volume weighted
  double compaction_mean_m = 0, compaction_max_m = 0;  // bulk-volume (area) weighted mean, maximum
};

struct SolveOptions {
  double rtol = 1e-6;
  double pressure_scale_Pa = 0;     // absolute tolerance = rtol x the stored-mass change of this drawdown (0: from the setup)
  long max_steps = 100000;
  enum class Jacobian { analytic, difference_quotient, dense };  // banded analytic, banded DQ, dense DQ
  Jacobian jacobian = Jacobian::analytic;
};

struct SolveResult {
  CvodeStats stats;
  double wall_s = 0;
  int outputs = 0;
};

class Depletion {
 public:
  explicit Depletion(DepletionSetup setup);
  const DepletionSetup& setup() const { return s_; }
  // Integrates through `times` (increasing, > 0), calling `report` at t = 0 and each time.
  SolveResult run(const std::vector<double>& times, const SolveOptions& options,
                  const std::function<void(const Snapshot&)>& report);
  Snapshot snapshot(double t, const std::vector<double>& state) const;
  // When rate control switched to the pressure limit (s), or -1.
  double switch_time() const { return switch_times_.empty() ? -1.0 : switch_times_.front(); }
  // Every switch to a period's pressure limit (s).
  const std::vector<double>& switch_times() const { return switch_times_; }
  // Each cell's branch stress (Pa; the largest past stress on the loading branch, the anchor on the
  // unloading one) and branch, as set here for a Jacobian check (run() starts from the initial
  // state again).
  void set_branches(std::vector<double> s_max, std::vector<char> unloading) {
    s_max_ = std::move(s_max);
    unloading_ = std::move(unloading);
  }
  // Counters of the last run(), also after it failed.
  const SolveResult& last_result() const { return last_; }
  int rhs(double t, const double* u, double* du);
  // The tridiagonal df/du; set(i, j, v) for each entry.  Each flux's derivative enters its two
  // cells with opposite signs, so the weighted column sums (total mass) vanish to rounding.
  int jacobian(const double* u, const Cvode::BandSetter& set);

 private:
  // Newton on content_0 - rho(p) phi(sigma_v - alpha p) = removed (difference formed without cancellation).
  double pressure_from_removed(size_t i, double removed) const;
  double dcontent_dp(size_t i, double p) const;  // cell i
  double well_conductance(double p0, double k0) const;  // rho_0 T_w, kg/(s Pa)
  double well_mass_rate(double p0, double k0) const;
  // The root function of the current rate period (>= 0 while its rate is deliverable within its
  // limit), and the pressure the well holds when on a pressure (bhp, limit); NaN: none.
  double limit_margin(double p0, double k0) const;
  double held_pressure() const;
  const WellPeriod& period() const { return periods_[period_]; }
  // State layout: [u_P, (W_P), then per cell u_i (, w_i), then u_I (, W_I)]; exposure tau_i is a
  // CVODE quadrature.
  static constexpr size_t kProduced = 0, kTracerProduced = 1;
  // The tracer's absolute tolerance, as a concentration: 1e-3, or rtol where that is larger (the
  // upwind scheme's own error is of order 1e-2, verification.h)
  static constexpr double kConcentrationTolerance = 1e-3;
  static constexpr double kMemoryLag = 1e-4;  // of the initial effective stress (at least 1 MPa): 2.6 kPa at 26 MPa
  double memory_lag() const { return kMemoryLag * std::max(s_.rock.initial_effective_stress(), 1e6); }
  // The branch argument of cell i's rock calls: its anchor on the unloading branch, else loading.
  double branch_stress(size_t i) const { return unloading_[i] ? s_max_[i] : Rock::kLoading; }
  size_t block() const { return transport_ ? 2 : 1; }
  size_t front() const { return transport_ ? 2 : 1; }
  size_t iu(size_t i) const { return front() + block() * i; }
  size_t iw(size_t i) const { return iu(i) + 1; }
  size_t i_influx() const { return front() + block() * n_; }
  size_t i_tracer_influx() const { return i_influx() + 1; }
  size_t state_size() const { return i_influx() + (transport_ ? 2 : 1); }

  DepletionSetup s_;
  size_t n_;
  std::vector<double> content0_;          // (rho phi)_i at t = 0
  double rho_i_ = 0;                      // the density at the initial pressure
  mutable std::vector<double> p_guess_;   // last pressures, Newton's starting point
  std::vector<double> s_max_;             // each cell's largest past effective stress (Rock::has_memory)
  std::vector<char> unloading_;           // the cell is on its unloading branch (anchored at s_max_)
  std::vector<double> p_, k_, rho_, c_;   // scratch
  std::vector<double> exposure_;          // tau_i at the last output (transport)
  bool transport_ = false;
  std::vector<WellPeriod> periods_;
  size_t period_ = 0;
  std::vector<double> switch_times_;
  SolveResult last_;
  double v_total_ = 0, t_well_geom_ = 0, t_outer_geom_ = 0;
  std::string rhs_failure_;               // why the last right-hand side failed
  bool on_limit_ = false;                 // rate control has switched to the pressure limit
};

}  // namespace reservoir

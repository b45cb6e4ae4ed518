// porescale accuracy: what accuracy costs in time, for the engine's knobs.
//   1. time-step safety factor -> error of the Hertz contact duration and peak overlap (binary
//      impact, Johnson 1985), restitution error of the linear law, energy drift of the undamped
//      gas in a wall box; with wall time and steps.
//   2. Verlet skin -> neighbour rebuilds and wall time of the same gas (results do not depend on
//      the skin: the list is exact for any skin).
// Printed as tables and written as one CSV (knob, value, metric, error, wall_s, steps, ...).
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "app/commands.h"
#include "contact/contact.h"
#include "contact/hertz_mindlin.h"
#include "run/experiments.h"

namespace porescale::app {

int accuracy(const AccuracyOptions& o) {
  std::ofstream csv(o.csv);
  csv << "knob,value,metric,relative_error_1,wall_s,steps_1,dt_s,neighbour_builds_1\n";
  Material glass;
  glass.name = "glass";
  glass.density = 2500;
  glass.youngs = 1e9;
  glass.poisson = 0.25;
  glass.restitution = 1.0;
  glass.stiffness_ratio = 2.0 / 7.0;
  const auto p = HertzMindlin::mix(glass, glass);
  const double r = 1e-3, v = 0.5, mass = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
  const double t_theory = HertzMindlin::contact_duration(p, 0.5 * r, 0.5 * mass, v);
  const double d_theory = HertzMindlin::peak_overlap(p, 0.5 * r, 0.5 * mass, v);

  const std::vector<double> safeties = o.quick ? std::vector<double>{0.2, 0.05} : std::vector<double>{0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005};
  fmt::print("Time-step safety factor (dt = safety x contact time scale)\n");
  fmt::print("{:>7} | {:>12} {:>12} {:>9} | {:>12} {:>9} | {:>12} {:>9} {:>8}\n", "safety", "Hertz t_c", "Hertz d_max", "wall s",
             "lin. e=0.5", "wall s", "gas drift", "wall s", "steps");
  for (double s : safeties) {
    ImpactSetup hz;
    hz.material = glass;
    hz.safety = s;
    const ImpactResult h = normal_impact(hz);
    const double et = std::abs(h.duration / t_theory - 1), ed = std::abs(h.peak_overlap / d_theory - 1);
    ImpactSetup lin = hz;
    lin.law = "linear";
    lin.material.restitution = 0.5;
    const ImpactResult l = normal_impact(lin);
    const double zeta = damping_ratio_from_restitution(0.5);
    const double e_theory = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
    const double ee = std::abs(l.rebound_speed / v - e_theory) / e_theory;
    GasSetup g;
    g.safety = s;
    g.steps = o.quick ? 500 : static_cast<long>(std::lround(1000.0 * 0.1 / s));  // same simulated time for every safety
    g.per_side = o.quick ? 5 : 10;
    const GasResult gas = wall_box_gas(g);
    fmt::print("{:7.3f} | {:12.3e} {:12.3e} {:9.4f} | {:12.3e} {:9.4f} | {:12.3e} {:9.3f} {:8d}\n", s, et, ed, h.wall_s, ee, l.wall_s,
               gas.max_relative_drift, gas.wall_s, gas.steps);
    csv << fmt::format("safety,{},hertz_contact_duration,{:.6e},{:.6g},{},{:.6g},\n", s, et, h.wall_s, h.steps, h.dt);
    csv << fmt::format("safety,{},hertz_peak_overlap,{:.6e},{:.6g},{},{:.6g},\n", s, ed, h.wall_s, h.steps, h.dt);
    csv << fmt::format("safety,{},linear_restitution_e0.5,{:.6e},{:.6g},{},{:.6g},\n", s, ee, l.wall_s, l.steps, l.dt);
    csv << fmt::format("safety,{},gas_energy_drift,{:.6e},{:.6g},{},{:.6g},{}\n", s, gas.max_relative_drift, gas.wall_s, gas.steps, gas.dt,
                       gas.neighbour_builds);
  }
  fmt::print("\nVerlet skin (gas of {} spheres, safety 0.1; trajectories do not depend on the skin)\n", o.quick ? 125 : 1000);
  fmt::print("{:>10} | {:>9} {:>9} {:>12}\n", "skin/R", "rebuilds", "wall s", "energy drift");
  const std::vector<double> skins = o.quick ? std::vector<double>{0.2, 0.5} : std::vector<double>{0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2};
  for (double k : skins) {
    GasSetup g;
    g.skin = k * 1e-3;
    g.steps = o.quick ? 500 : 4000;
    g.per_side = o.quick ? 5 : 10;
    const GasResult gas = wall_box_gas(g);
    fmt::print("{:10.2f} | {:9d} {:9.3f} {:12.3e}\n", k, gas.neighbour_builds, gas.wall_s, gas.max_relative_drift);
    csv << fmt::format("skin,{},neighbour_rebuilds,{:.6e},{:.6g},{},{:.6g},{}\n", k * 1e-3, gas.max_relative_drift, gas.wall_s, gas.steps,
                       gas.dt, gas.neighbour_builds);
  }
  fmt::print("\nwrote {}\n", o.csv);
  return 0;
}

}  // namespace porescale::app

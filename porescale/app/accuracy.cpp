// porescale accuracy: what accuracy costs in time, for the engine's knobs.
//   1. time-step safety factor -> error of the Hertz contact duration and peak overlap (binary
//      impact, Johnson 1985), restitution error of the linear law, energy drift of the undamped
//      gas in a wall box; with wall time and steps.
//      The same knob on an oblique Hertz-Mindlin impact (sphere on a wall, e = 0.5): rebound spin in
//      the sticking regime (45 deg, mu = 0.5) against the run at the smallest step, its spread over
//      where first contact falls within a step, and the sliding regime's (75 deg, mu = 0.1) tangential
//      impulse against Coulomb's mu times the integral of |F_N|.
//   2. Verlet skin -> neighbour rebuilds and wall time of the same gas (results do not depend on
//      the skin: the list is exact for any skin).
//   3. (--lab) the virtual lab's knobs on the triaxial test at sigma_3 = 0.69 MPa (Table 5.1
//      parameters, random packings of diameters 50-100 um, aspect H = 2 D as the seed's sample):
//      loading rate, density (mass) scaling, Cundall local damping, time-step safety and sample
//      size against peak strength and tangent E at 40% of peak, each relative to the reference
//      run of its table (the slowest rate, no scaling, the lightest damping, the smallest step,
//      the largest sample), with the wall time.
// Printed as tables and written as one CSV (knob, value, metric, error, wall_s, steps, ...).
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <unistd.h>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "contact/contact.h"
#include "contact/hertz_mindlin.h"
#include "verify/experiments.h"
#include "run/runner.h"
#include "scene/scene.h"

namespace porescale::app {

namespace {

// The reduced triaxial sample of the lab tables (Table 5.1 set with the chapter-5 scenes' beta = 0.2,
// data/scenes/triaxial_entrada.toml); {radius}, {height}, {rate}, {damping}, {safety}
// are filled in.
const char* kLabScene = R"([run]
name = "accuracy triaxial"
seed = 5
safety = {safety}
density_scale = {scale}

[output]
frames = 0

[damping]
local = {damping}

[contact]
law = "linear"

[[material]]
name = "entrada"
density = "2650 kg/m^3"
youngs = "4 GPa"
friction = 0.5
stiffness_ratio = 1.0

[particles]
source = "random"
region = "cylinder"
base = [0, 0, 0]
radius = "{radius} mm"
height = "{height} mm"
diameter_min = "50 um"
diameter_max = "100 um"
porosity = 0.44

[bonds]
when = "start"
gap_fraction = 0.05
youngs = "4 GPa"
stiffness_ratio = 1.0
lambda = 0.8
tensile_strength = "20 MPa"
shear_strength = "80 MPa"
moment_contribution = 0.2

[test]
kind = "triaxial"
confining_stress = "0.69 MPa"
membrane_segments = [{around}, {along}]
axial_strain_rate = "{rate} 1/s"
max_axial_strain = 0.04
)";

struct LabRun {
  double peak = NAN, youngs = NAN, wall_s = 0.0, kinetic = NAN;
  long steps = 0, particles = 0;
};

LabRun lab_run(double radius_mm, double rate, double damping, double safety, double scale) {
  const int around = std::max(4, static_cast<int>(std::lround(10 * radius_mm / 0.635)));
  const int along = std::max(3, static_cast<int>(std::lround(12 * radius_mm / 0.635)));
  const std::string text = fmt::format(fmt::runtime(kLabScene), fmt::arg("radius", radius_mm), fmt::arg("height", 4 * radius_mm),
                                       fmt::arg("rate", rate), fmt::arg("damping", damping), fmt::arg("safety", safety),
                                       fmt::arg("scale", scale), fmt::arg("around", around), fmt::arg("along", along));
  Simulation sim;
  Scene scene = load_scene_text(text, "<accuracy triaxial>", sim);
  RunOptions ro;
  std::string scratch = (std::filesystem::temp_directory_path() / "porelab-accuracy-XXXXXX").string();
  if (!::mkdtemp(scratch.data())) throw Error(fmt::format("accuracy: cannot create a private directory '{}'", scratch));
  ro.out = scratch;
  ro.progress = false;
  ro.install_signal_handlers = false;
  const RunResult rr = run_scene(scene, sim, ro);
  std::ifstream in(ro.out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::filesystem::remove_all(ro.out);
  LabRun r;
  const auto& t = j["test"];
  if (t.contains("peak_Pa")) r.peak = t["peak_Pa"];
  if (t.contains("youngs_Pa")) r.youngs = t["youngs_Pa"];
  r.kinetic = t["quasi_static"]["max_kinetic_ratio"];
  r.wall_s = rr.wall_s;
  r.steps = sim.steps();
  r.particles = static_cast<long>(sim.particles().size());
  return r;
}

void lab_tables(const AccuracyOptions& o, std::ofstream& csv) {
  struct Knob {
    const char* name;
    const char* unit;
    std::vector<double> values;  // reference last
  };
  const double base_radius = 0.25, base_rate = 100, base_damping = 0.7, base_safety = 0.2;
  const std::vector<Knob> knobs = {
      {"axial_strain_rate", "1/s", o.quick ? std::vector<double>{400, 100} : std::vector<double>{800, 400, 200, 100, 50, 25}},
      {"density_scale", "-", o.quick ? std::vector<double>{100, 1} : std::vector<double>{400, 100, 25, 4, 1}},
      {"local_damping", "-", o.quick ? std::vector<double>{0.7, 0.3} : std::vector<double>{0.9, 0.7, 0.5, 0.3}},
      {"safety", "-", o.quick ? std::vector<double>{0.4, 0.2} : std::vector<double>{0.35, 0.3, 0.25, 0.2, 0.1}},
      {"sample_radius", "mm", o.quick ? std::vector<double>{0.2, 0.25} : std::vector<double>{0.2, 0.25, 0.35, 0.45}},
  };
  fmt::print("\nVirtual lab: triaxial at sigma_3 = 0.69 MPa (Table 5.1 parameters, H = 4 R), peak and tangent E at 40% of peak\n"
             "relative to the last (reference) row of each table; base: R = {} mm, rate {} 1/s, damping {}, safety {}\n",
             base_radius, base_rate, base_damping, base_safety);
  for (const Knob& k : knobs) {
    std::vector<LabRun> runs;
    for (double v : k.values) {
      const std::string n = k.name;
      runs.push_back(lab_run(n == "sample_radius" ? v : base_radius, n == "axial_strain_rate" ? v : base_rate,
                             n == "local_damping" ? v : base_damping, n == "safety" ? v : base_safety,
                             n == "density_scale" ? v : 1.0));
    }
    const LabRun& ref = runs.back();
    fmt::print("{:>18} {:>4} | {:>9} {:>10} {:>9} {:>10} | {:>10} {:>8} {:>8} {:>9}\n", k.name, k.unit, "peak MPa", "peak err", "E GPa",
               "E err", "max KE/E", "spheres", "steps", "wall s");
    for (size_t q = 0; q < runs.size(); ++q) {
      const LabRun& r = runs[q];
      const double ep = r.peak / ref.peak - 1, ee = r.youngs / ref.youngs - 1;
      fmt::print("{:>23g} | {:9.4g} {:+9.2f}% {:9.4g} {:+9.2f}% | {:10.2e} {:8d} {:8d} {:9.2f}{}\n", k.values[q], 1e-6 * r.peak, 100 * ep,
                 1e-9 * r.youngs, 100 * ee, r.kinetic, r.particles, r.steps, r.wall_s, q + 1 == runs.size() ? "  (reference)" : "");
      csv << fmt::format("{},{},triaxial_peak,{:.6e},{:.6g},{},,\n", k.name, k.values[q], ep, r.wall_s, r.steps);
      csv << fmt::format("{},{},triaxial_youngs,{:.6e},{:.6g},{},,\n", k.name, k.values[q], ee, r.wall_s, r.steps);
    }
  }
}

// Oblique impacts against the time-step safety factor (header, item 1).
void oblique_table(const AccuracyOptions& o, const std::vector<double>& safeties, std::ofstream& csv) {
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e9;
  m.poisson = 0.3;
  m.restitution = 0.5;
  auto run = [&](double angle, double mu, double safety, double phase) {
    ObliqueImpactSetup s;
    s.impact.material = m;
    s.impact.material.friction = mu;
    s.impact.radius = 1e-3;
    s.impact.speed = 0.2;
    s.impact.wall = true;
    s.impact.safety = safety;
    s.angle_deg = angle;
    s.first_contact = phase;
    return oblique_impact(s);
  };
  const double mass = 2500 * 4.0 / 3.0 * M_PI * 1e-9;
  const double spin_ref = run(45, 0.5, 0.002, 0.0).spin_i;
  fmt::print("\nOblique impact, sphere on a wall, Hertz-Mindlin e = 0.5, 0.2 m/s (reference: safety 0.002)\n");
  fmt::print("{:>7} | {:>14} {:>14} {:>9} | {:>16} {:>9} {:>8}\n", "safety", "45 deg spin", "phase spread", "wall s", "75 deg J_t/mu|J|",
             "wall s", "steps");
  const int phases = o.quick ? 2 : 5;
  for (double sf : safeties) {
    double lo = INFINITY, hi = -INFINITY, wall = 0.0, spin0 = 0.0;
    for (int k = 0; k < phases; ++k) {
      const ObliqueImpactResult r = run(45, 0.5, sf, static_cast<double>(k) / phases);
      if (k == 0) spin0 = r.spin_i;
      lo = std::min(lo, r.spin_i);
      hi = std::max(hi, r.spin_i);
      wall += r.wall_s;
    }
    const ObliqueImpactResult sl = run(75, 0.1, sf, 0.0);
    const double j_t = 0.4 * mass * sl.spin_i;
    const double j_n = std::sqrt(sl.normal_impulse * sl.normal_impulse + sl.tangential_impulse * sl.tangential_impulse - j_t * j_t);
    const double ej = j_t / (0.1 * (j_n - 2.0 * sl.tensile_impulse)) - 1;
    const double es = spin0 / spin_ref - 1, spread = hi / lo - 1;
    fmt::print("{:7.3f} | {:+14.3e} {:14.3e} {:9.4f} | {:+16.3e} {:9.4f} {:8d}\n", sf, es, spread, wall / phases, ej, sl.wall_s,
               sl.contact_steps);
    csv << fmt::format("safety,{},oblique_sticking_spin,{:.6e},{:.6g},{},{:.6g},\n", sf, es, wall / phases, sl.contact_steps, sl.dt);
    csv << fmt::format("safety,{},oblique_first_contact_spread,{:.6e},{:.6g},{},{:.6g},\n", sf, spread, wall, sl.contact_steps, sl.dt);
    csv << fmt::format("safety,{},oblique_sliding_impulse,{:.6e},{:.6g},{},{:.6g},\n", sf, ej, sl.wall_s, sl.contact_steps, sl.dt);
  }
}

}  // namespace

int accuracy(const AccuracyOptions& o) {
  std::ofstream csv(o.csv);
  csv << "knob,value,metric,relative_error_1,wall_s,steps_1,dt_s,neighbour_builds_1\n";
  if (!o.engine) {
    lab_tables(o, csv);
    fmt::print("\nwrote {}\n", o.csv);
    return 0;
  }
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
  oblique_table(o, safeties, csv);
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
  if (o.lab) lab_tables(o, csv);
  fmt::print("\nwrote {}\n", o.csv);
  return 0;
}

}  // namespace porescale::app

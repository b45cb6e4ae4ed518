#include "scene/scene_bonds.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <utility>

#include "pack/agglomerate.h"
#include "bond/bond_model.h"
#include "bond/cement.h"
#include "bond/dissolution.h"
#include "pack/packing.h"

namespace porescale {
namespace {

struct Region {
  enum class Kind { all, box, layer } kind = Kind::all;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  int axis = 2;
  double from = 0, to = 0;
  bool contains(const Vec3& x) const {
    switch (kind) {
      case Kind::box: return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
      case Kind::layer: return x[axis] >= from && x[axis] <= to;
      default: return true;
    }
  }
};

Region read_region(const porelab::TomlTable& t) {
  Region r;
  if (t.has("lo") || t.has("hi")) {
    r.kind = Region::Kind::box;
    r.lo = t.vector("lo", porelab::dim::length);
    r.hi = t.vector("hi", porelab::dim::length);
    t.require((r.hi.array() > r.lo.array()).all(), "hi", "must exceed lo in every component");
  } else {
    r.kind = Region::Kind::layer;
    const std::string axis = t.string("axis");
    t.require(axis == "x" || axis == "y" || axis == "z", "axis", "must be \"x\", \"y\" or \"z\" (or give lo and hi for a box)");
    r.axis = axis[0] - 'x';
    r.from = t.quantity("from", porelab::dim::length);
    r.to = t.quantity("to", porelab::dim::length);
    t.require(r.to > r.from, "to", "must exceed 'from'");
  }
  t.finish();
  return r;
}

struct PropertySet {
  std::string name;
  int material = -1;
  Region region;
  BondMaterial m;
};

// Reads the bond material keys of t, defaults from `base`.
BondMaterial read_bond_material(const porelab::TomlTable& t, const BondMaterial* base) {
  BondMaterial m = base ? *base : BondMaterial{};
  auto q = [&](const char* key, const porelab::Dimension& d, double& value) {
    if (base) value = t.quantity(key, d, value);
    else value = t.quantity(key, d);
  };
  q("youngs", porelab::dim::pressure, m.youngs);
  t.require(m.youngs > 0, "youngs", "must be > 0 (bond modulus E_b)");
  m.stiffness_ratio = t.quantity("stiffness_ratio", porelab::dim::none, m.stiffness_ratio);
  t.require(m.stiffness_ratio > 0, "stiffness_ratio", "must be > 0 (bond k_T/k_N)");
  m.lambda = t.quantity("lambda", porelab::dim::none, m.lambda);
  t.require(m.lambda > 0 && m.lambda <= 1, "lambda", "must be in (0, 1] (R_b = lambda (R_i + R_j)/2)");
  q("tensile_strength", porelab::dim::pressure, m.tensile_strength);
  t.require(m.tensile_strength > 0, "tensile_strength", "must be > 0 (sigma_c)");
  q("shear_strength", porelab::dim::pressure, m.shear_strength);
  t.require(m.shear_strength > 0, "shear_strength", "must be > 0 (tau_c)");
  m.damping = t.quantity("damping", porelab::dim::none, m.damping);
  t.require(m.damping >= 0 && m.damping <= 1, "damping", "must be in [0, 1] (fraction of critical)");
  // moment contributions of the strength check: moment_contribution sets both, each key its own
  const auto fraction = [&](const char* key, double& value, const char* what) {
    value = t.quantity(key, porelab::dim::none, value);
    t.require(value >= 0 && value <= 1, key, fmt::format("must be in [0, 1] ({})", what));
  };
  if (t.has("moment_contribution")) {
    fraction("moment_contribution", m.bending_contribution, "beta: weight of the bending and twisting terms, Eqs. 2.61-2.62");
    m.twist_contribution = m.bending_contribution;
  }
  fraction("bending_contribution", m.bending_contribution, "beta_b: weight of the bending term in sigma, Eq. 2.61");
  fraction("twist_contribution", m.twist_contribution, "beta_t: weight of the twisting term in tau, Eq. 2.62");
  return m;
}

// Piecewise linear through (x, y), held constant outside.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const size_t k = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin());
  return y[k - 1] + (at - x[k - 1]) / (x[k] - x[k - 1]) * (y[k] - y[k - 1]);
}

struct LambdaSchedule {
  std::vector<double> times, lambdas;
  int set = -1;  // property set index, -1: none given
  Region region;
  double at(double t) const { return interpolate(times, lambdas, t); }
};

struct Plan {
  enum class When { start, time, step } when = When::start;
  double at_time = 0;
  long at_step = 0;
  double gap = 0, gap_fraction = 0;
  PropertySet base;
  std::vector<PropertySet> sets;
  enum class Scatter { none, normal, weibull } scatter = Scatter::none;
  double tensile_std = 0, shear_std = 0, weibull_modulus = 0;
  double soft_fraction = 0, soft_factor = 0.5;
  double remove_fraction = 0;
  Region remove_region;
  std::vector<LambdaSchedule> schedules;
  // crushable grains: every particle of [particles] replaced by an agglomerate of its diameter
  enum class Agglomerate { none, hcp, core_shell } agglomerate = Agglomerate::none;
  double size_ratio = 2;                               // r*, core_shell
  std::vector<double> tau_diameters, tau_values;       // tau_c(D) piecewise linear (Table 6.1)
  uint64_t seed = 0;
  bool done = false;
};

// Replaces every particle by an agglomerate of its diameter (same material, velocity dropped);
// returns the grain of each new particle and fills the grain diameters.
std::vector<uint32_t> make_agglomerates(const Plan& plan, Simulation& sim, std::vector<double>& grain_diameter) {
  const ParticleStore grains = sim.particles();
  ParticleStore fresh;
  std::vector<uint32_t> grain;
  grain_diameter.clear();
  for (size_t k = 0; k < grains.size(); ++k) {
    const double d = 2.0 * grains.radius[k];
    const PackingSpec spec = plan.agglomerate == Plan::Agglomerate::hcp
                                 ? hcp_agglomerate(grains.position[k], d, grains.material[k])
                                 : core_shell_agglomerate(grains.position[k], d, plan.size_ratio, grains.material[k]);
    add_to_store(spec, fresh, sim.materials());
    grain.insert(grain.end(), spec.size(), static_cast<uint32_t>(k));
    grain_diameter.push_back(d);
  }
  sim.particles() = std::move(fresh);
  return grain;
}

// Draws from uniform01 (pack/packing.h), not std::*_distribution (implementation-defined), so a
// seed gives the same strengths on every platform: Box-Muller (normal), inverse CDF (Weibull).
double draw(std::mt19937_64& rng, const Plan& p, double mean, double std) {
  switch (p.scatter) {
    case Plan::Scatter::normal:
      for (;;) {
        const double u1 = 1.0 - uniform01(rng), u2 = uniform01(rng);
        const double x = mean + std * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
        if (x > 0.01 * mean) return x;
      }
    case Plan::Scatter::weibull: {
      const double scale = mean / std::tgamma(1.0 + 1.0 / p.weibull_modulus);
      return scale * std::pow(-std::log(1.0 - uniform01(rng)), 1.0 / p.weibull_modulus);
    }
    default: return mean;
  }
}

void cement_now(const Plan& plan, Simulation& sim) {
  std::vector<uint32_t> grain;
  std::vector<double> grain_diameter;
  if (plan.agglomerate != Plan::Agglomerate::none) grain = make_agglomerates(plan, sim, grain_diameter);
  ParticleStore& P = sim.particles();
  BondModel& bonds = sim.bonds();
  if (!grain.empty()) bonds.build_layout(P.size());
  std::mt19937_64 rng(plan.seed ^ 0xB0D5EEDULL);
  // soft grains: a seeded choice by stable id (of the particles, or of the agglomerates)
  std::vector<uint8_t> soft(P.size(), 0);
  if (plan.soft_fraction > 0) {
    if (grain.empty()) {
      soft = choose_removed(P.id, std::vector<uint8_t>(P.size(), 1), plan.soft_fraction, plan.seed ^ 0x50F7ULL);
    } else {
      std::vector<int64_t> grain_id(grain_diameter.size());
      for (size_t g = 0; g < grain_id.size(); ++g) grain_id[g] = static_cast<int64_t>(g);
      const auto soft_grain =
          choose_removed(grain_id, std::vector<uint8_t>(grain_id.size(), 1), plan.soft_fraction, plan.seed ^ 0x50F7ULL);
      for (size_t k = 0; k < P.size(); ++k) soft[k] = soft_grain[grain[k]];
    }
  }
  auto values_for = [&](uint32_t a, uint32_t b) {
    const Vec3 mid = 0.5 * (P.position[a] + P.position[b]);
    const PropertySet* set = &plan.base;
    int index = 0;
    for (size_t s = 0; s < plan.sets.size(); ++s) {
      const PropertySet& c = plan.sets[s];
      if (c.material >= 0 && (P.material[a] != c.material || P.material[b] != c.material)) continue;
      if (!c.region.contains(mid)) continue;
      set = &c;
      index = static_cast<int>(s) + 1;
      break;
    }
    const BondMaterial& m = set->m;
    const double factor = soft[a] || soft[b] ? plan.soft_factor : 1.0;
    BondValues v;
    v.youngs = factor * m.youngs;
    v.shear_modulus = m.stiffness_ratio * v.youngs;
    v.lambda = m.lambda;
    v.tensile_strength = factor * draw(rng, plan, m.tensile_strength, plan.tensile_std);
    const double tau_mean =
        !grain.empty() && !plan.tau_diameters.empty() ? interpolate(plan.tau_diameters, plan.tau_values, grain_diameter[grain[a]]) : m.shear_strength;
    v.shear_strength = factor * draw(rng, plan, tau_mean, plan.shear_std);
    v.damping = m.damping;
    v.bending_contribution = m.bending_contribution;
    v.twist_contribution = m.twist_contribution;
    v.set = index;
    return v;
  };
  const double before = static_cast<double>(bonds.size());
  if (grain.empty())
    bonds.cement(P, plan.gap, plan.gap_fraction, values_for);
  else  // intra-grain bonds only
    bonds.cement(P, plan.gap, plan.gap_fraction, values_for, [&](uint32_t a, uint32_t b) { return grain[a] == grain[b]; });
  BondModel::CementationReport& rep = bonds.report;
  rep.time = sim.time();
  rep.bonds_made = static_cast<long>(bonds.size() - before);
  rep.particles = static_cast<long>(P.size());
  rep.lambda_mean = bonds.lambda_mean();
  if (plan.remove_fraction > 0) {
    std::vector<uint8_t> candidate(P.size(), 0);
    for (size_t k = 0; k < P.size(); ++k) candidate[k] = plan.remove_region.contains(P.position[k]);
    const std::vector<uint8_t> removed = choose_removed(P.id, candidate, plan.remove_fraction, plan.seed ^ 0xD155ULL);
    const size_t bonds_before = bonds.size();
    long count = 0;
    for (uint8_t r : removed) count += r;
    sim.remove_particles(removed);
    rep.removed_particles = count;
    rep.removed_bonds = static_cast<long>(bonds_before - bonds.size());
  }
}

void apply_schedules(const Plan& plan, Simulation& sim) {
  BondModel& bonds = sim.bonds();
  const ParticleStore& P = std::as_const(sim).particles();  // (read only: the steps stay fused)
  for (const LambdaSchedule& s : plan.schedules) {
    const double lambda = s.at(sim.time());
    for (size_t b = 0; b < bonds.size(); ++b) {
      if (s.set >= 0 && bonds.values()[b].set != s.set) continue;
      if (s.region.kind != Region::Kind::all && !s.region.contains(0.5 * (P.position[bonds.i()[b]] + P.position[bonds.j()[b]]))) continue;
      if (bonds.values()[b].lambda == lambda) continue;
      bonds.set_lambda(P, b, lambda);
    }
  }
}

// A-priori Gershgorin bound for bonds still to be made: 12 bonds on the smallest grain, each to
// the largest grain, stiffest set (soft factor included), largest lambda of sets and schedules.
double planned_omega2(const Plan& plan, const Simulation& sim) {
  const ParticleStore& P = sim.particles();
  if (P.size() == 0) return 0.0;
  size_t small = 0, large = 0;
  for (size_t k = 0; k < P.size(); ++k) {
    if (P.radius[k] < P.radius[small]) small = k;
    if (P.radius[k] > P.radius[large]) large = k;
  }
  double lambda = 0;
  for (const auto& s : plan.schedules) lambda = std::max(lambda, *std::max_element(s.lambdas.begin(), s.lambdas.end()));
  double worst = 0;
  auto consider = [&](const BondMaterial& m) {
    const double factor = plan.soft_fraction > 0 ? std::max(1.0, plan.soft_factor) : 1.0;
    const double l = std::max(lambda, m.lambda);
    const double rs = P.radius[small], rl = P.radius[large];
    const double ms = P.mass[small], ml = P.mass[large], is = 1 / P.inv_inertia[small], il = 1 / P.inv_inertia[large];
    const BondConstants c = bond_constants(factor * m.youngs, factor * m.stiffness_ratio * m.youngs, l * 0.5 * (rs + rl), rs + rl, m.damping,
                                           ms * ml / (ms + ml), is * il / (is + il));
    worst = std::max(worst, damped_omega2(12.0 * bond_gershgorin_row(c, ms, is, rs, ml, il, rl), m.damping));
  };
  consider(plan.base.m);
  for (const auto& s : plan.sets) consider(s.m);
  return worst;
}

}  // namespace

void read_bonds_section(const porelab::TomlTable& t, Simulation& sim, uint64_t seed) {
  auto plan = std::make_shared<Plan>();
  plan->seed = seed;
  const int given = t.has("when") + t.has("time") + t.has("step");
  t.require(given <= 1, "when", "give at most one of 'when' (= \"start\"), 'time' and 'step'");
  if (t.has("when")) t.require(t.string("when") == "start", "when", "must be \"start\" (or give 'time' or 'step')");
  if (t.has("time")) {
    plan->when = Plan::When::time;
    plan->at_time = t.quantity("time", porelab::dim::time);
    t.require(plan->at_time >= 0, "time", "must be >= 0");
  }
  if (t.has("step")) {
    plan->when = Plan::When::step;
    plan->at_step = t.integer("step");
    t.require(plan->at_step >= 0, "step", "must be >= 0");
  }
  plan->gap = t.quantity("gap", porelab::dim::length, 0.0);
  t.require(plan->gap >= 0, "gap", "must be >= 0 (gap tolerance, m)");
  plan->gap_fraction = t.quantity("gap_fraction", porelab::dim::none, 0.0);
  t.require(plan->gap_fraction >= 0 && plan->gap_fraction < 1, "gap_fraction", "must be in [0, 1) (of the smaller radius)");
  plan->base.name = "default";
  plan->base.m = read_bond_material(t, nullptr);
  const std::string scatter = t.string("strength_scatter", "none");
  if (scatter == "normal") {
    plan->scatter = Plan::Scatter::normal;
    plan->tensile_std = t.quantity("tensile_strength_std", porelab::dim::pressure);
    t.require(plan->tensile_std >= 0, "tensile_strength_std", "must be >= 0");
    plan->shear_std = t.quantity("shear_strength_std", porelab::dim::pressure);
    t.require(plan->shear_std >= 0, "shear_strength_std", "must be >= 0");
  } else if (scatter == "weibull") {
    plan->scatter = Plan::Scatter::weibull;
    plan->weibull_modulus = t.quantity("weibull_modulus", porelab::dim::none);
    t.require(plan->weibull_modulus > 0, "weibull_modulus", "must be > 0");
  } else {
    t.require(scatter == "none", "strength_scatter", "must be \"none\", \"normal\" or \"weibull\"");
  }
  plan->soft_fraction = t.quantity("soft_fraction", porelab::dim::none, 0.0);
  t.require(plan->soft_fraction >= 0 && plan->soft_fraction <= 1, "soft_fraction", "must be in [0, 1]");
  plan->soft_factor = t.quantity("soft_factor", porelab::dim::none, 0.5);
  t.require(plan->soft_factor > 0, "soft_factor", "must be > 0 (multiplies E_b, sigma_c, tau_c of bonds of soft grains)");
  const double bulk_volume = t.quantity("bulk_volume", porelab::Dimension{{3, 0, 0, 0}}, 0.0);
  t.require(bulk_volume >= 0, "bulk_volume", "must be > 0 (sample volume for porosities, m^3; absent: particle bounding box)");
  plan->remove_fraction = t.quantity("remove_fraction", porelab::dim::none, 0.0);
  t.require(plan->remove_fraction >= 0 && plan->remove_fraction < 1, "remove_fraction", "must be in [0, 1) (V_diss)");
  if (auto r = t.optional_table("remove_region")) plan->remove_region = read_region(*r);
  const std::string agglomerate = t.string("agglomerate", "none");
  if (agglomerate == "hcp") {
    plan->agglomerate = Plan::Agglomerate::hcp;
  } else if (agglomerate == "core_shell") {
    plan->agglomerate = Plan::Agglomerate::core_shell;
    plan->size_ratio = t.quantity("size_ratio", porelab::dim::none, plan->size_ratio);
    t.require(plan->size_ratio >= 1, "size_ratio", "must be >= 1 (r*, core over shell subgrain radius)");
  } else {
    t.require(agglomerate == "none", "agglomerate", "must be \"none\", \"hcp\" or \"core_shell\"");
  }
  if (plan->agglomerate != Plan::Agglomerate::none)
    t.require(plan->when == Plan::When::start, "agglomerate", "needs when = \"start\" (grains are replaced when the scene is built)");
  if (t.has("shear_strength_diameters")) {
    t.require(plan->agglomerate != Plan::Agglomerate::none, "shear_strength_diameters", "only with agglomerate = \"hcp\" or \"core_shell\"");
    plan->tau_diameters = t.quantities("shear_strength_diameters", porelab::dim::length);
    plan->tau_values = t.quantities("shear_strengths", porelab::dim::pressure);
    t.require(!plan->tau_diameters.empty() && plan->tau_diameters.size() == plan->tau_values.size(), "shear_strengths",
              "needs one strength per entry of 'shear_strength_diameters'");
    for (size_t k = 1; k < plan->tau_diameters.size(); ++k)
      t.require(plan->tau_diameters[k] > plan->tau_diameters[k - 1], "shear_strength_diameters", "must increase");
    for (double v : plan->tau_values) t.require(v > 0, "shear_strengths", "each must be > 0");
  }
  for (const porelab::TomlTable& s : t.tables("set")) {
    PropertySet set;
    set.name = s.string("name", fmt::format("set{}", plan->sets.size() + 1));
    if (s.has("material")) {
      set.material = sim.materials().find(s.string("material"));
      s.require(set.material >= 0, "material", "no [[material]] of this name");
    }
    if (auto r = s.optional_table("region")) set.region = read_region(*r);
    set.m = read_bond_material(s, &plan->base.m);
    s.finish();
    plan->sets.push_back(set);
  }
  for (const porelab::TomlTable& s : t.tables("lambda_schedule")) {
    LambdaSchedule ls;
    ls.times = s.quantities("times", porelab::dim::time);
    ls.lambdas = s.quantities("lambdas", porelab::dim::none);
    s.require(!ls.times.empty() && ls.times.size() == ls.lambdas.size(), "lambdas", "needs one lambda per entry of 'times' (at least one)");
    for (size_t k = 1; k < ls.times.size(); ++k) s.require(ls.times[k] > ls.times[k - 1], "times", "must increase");
    for (double l : ls.lambdas) s.require(l > 0 && l <= 1, "lambdas", "each must be in (0, 1]");
    if (s.has("set")) {
      const std::string name = s.string("set");
      for (size_t k = 0; k < plan->sets.size(); ++k)
        if (plan->sets[k].name == name) ls.set = static_cast<int>(k) + 1;
      s.require(ls.set >= 0, "set", "no [[bonds.set]] of this name");
    }
    if (auto r = s.optional_table("region")) ls.region = read_region(*r);
    s.finish();
    plan->schedules.push_back(ls);
  }
  t.finish();

  if (bulk_volume > 0) sim.bonds().report.bulk_volume = bulk_volume;
  if (plan->when == Plan::When::start) {
    cement_now(*plan, sim);
    plan->done = true;
  } else {
    sim.bonds();  // present (empty) from the start: outputs and checkpoints know about bonds
  }
  if (plan->when != Plan::When::start || !plan->schedules.empty()) sim.set_planned_bond_omega2(planned_omega2(*plan, sim));
  sim.add_step_hook([plan](Simulation& s) {
    // restored from a checkpoint written after the cementation: it is done
    if (!plan->done && !std::isnan(s.bonds().report.time)) plan->done = true;
    if (!plan->done) {
      const bool due = plan->when == Plan::When::time ? s.time() >= plan->at_time : s.steps() >= plan->at_step;
      if (due) {
        cement_now(*plan, s);
        plan->done = true;
      }
    }
    if (!plan->schedules.empty()) apply_schedules(*plan, s);
  });
}

}  // namespace porescale

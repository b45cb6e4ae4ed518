#include "io/bond_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "bond/fragments.h"
#include "bond/bond_model.h"
#include "bond/cement.h"
#include "engine/simulation.h"

namespace porescale {

std::vector<std::string> bond_series_columns() {
  return {"bonds_1",           "bonds_per_particle_1", "bonds_broken_tensile_1", "bonds_broken_shear_1", "bonds_broken_both_1",
          "bond_energy_J",     "fragments_1",          "fragment_harmonic_mean_diameter_m"};
}

std::vector<double> bond_series_row(const Simulation& sim) {
  const BondModel& b = *sim.bond_model();
  const FragmentAnalysis f = fragments(sim.particles().size(), b);
  return {static_cast<double>(b.size()),
          b.bonds_per_particle(sim.particles().size()),
          static_cast<double>(b.broken_count(BreakMode::tensile)),
          static_cast<double>(b.broken_count(BreakMode::shear)),
          static_cast<double>(b.broken_count(BreakMode::both)),
          sim.bond_energy(),
          static_cast<double>(f.count()),
          harmonic_mean(fragment_diameters(f, sim.particles()))};
}

nlohmann::json bond_summary(const Simulation& sim) {
  const BondModel& b = *sim.bond_model();
  const ParticleStore& P = sim.particles();
  nlohmann::json j;
  auto finite = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  j["made"] = b.made();
  j["intact"] = b.size();
  j["broken"] = b.breaks().size();
  j["broken_tensile"] = b.broken_count(BreakMode::tensile);
  j["broken_shear"] = b.broken_count(BreakMode::shear);
  j["broken_both"] = b.broken_count(BreakMode::both);
  j["bonds_per_particle"] = b.bonds_per_particle(P.size());
  j["energy_J"] = sim.bond_energy();
  j["cementation"] = {{"time_s", finite(b.report.time)},
                      {"bonds_made", b.report.bonds_made},
                      {"particles", b.report.particles},
                      {"removed_particles", b.report.removed_particles},
                      {"removed_bonds", b.report.removed_bonds},
                      {"lambda_mean", finite(b.report.lambda_mean)}};
  j["lambda_mean"] = finite(b.lambda_mean());
  {
    // the strength check's moment contributions (bond/bond_law.h), means over the intact bonds
    double sb = 0, st = 0;
    for (const auto& v : b.values()) {
      sb += v.bending_contribution;
      st += v.twist_contribution;
    }
    const double n = static_cast<double>(b.size());
    j["bending_contribution_mean"] = finite(b.empty() ? NAN : sb / n);
    j["twist_contribution_mean"] = finite(b.empty() ? NAN : st / n);
  }
  {
    const FragmentAnalysis f = fragments(P.size(), b);
    long largest = 0;
    for (long k : f.size) largest = std::max(largest, k);
    const FragmentDistribution psd = fragment_distribution(fragment_diameters(f, P));
    j["fragments"] = {{"count", f.count()},
                      {"largest_particles", largest},
                      {"harmonic_mean_diameter_m", finite(psd.harmonic_mean_m)},
                      {"size_classes_m", psd.size_m},
                      {"volume_percent_passing", psd.volume_percent_passing}};
  }
  double grains = 0;
  for (double r : P.radius) grains += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const Vec3 ext = sim.particle_box_hi() - sim.particle_box_lo();
  const bool given = std::isfinite(b.report.bulk_volume);
  const double bulk = given ? b.report.bulk_volume : ext.prod();
  j["grain_volume_m3"] = grains;
  j["bulk_volume_m3"] = bulk;
  j["bulk_volume_source"] = given ? "scene [bonds] bulk_volume" : "particle bounding box";
  const double ratio = P.size() ? static_cast<double>(b.size()) / static_cast<double>(P.size()) : 0.0;
  const double vc = b.empty() ? 0.0 : cement_volume_fraction(b.lambda_mean(), ratio);
  j["cement_volume_fraction_1"] = vc;
  if (std::isfinite(b.report.lambda_mean) && b.report.particles > 0) {
    j["cement_volume_fraction_at_cementation_1"] =
        cement_volume_fraction(b.report.lambda_mean, static_cast<double>(b.report.bonds_made) / static_cast<double>(b.report.particles));
    if (!b.empty())
      j["dissolved_cement_volume_m3"] = cement_volume(b.report.lambda_mean, ratio, grains) - cement_volume(b.lambda_mean(), ratio, grains);
  }
  if (bulk > 0) {
    const double phi = 1.0 - grains / bulk;
    j["porosity_without_cement_1"] = phi;
    j["porosity_with_cement_1"] = porosity_with_cement(phi, vc);
  }
  return j;
}

}  // namespace porescale

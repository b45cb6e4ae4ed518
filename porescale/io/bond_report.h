// What a run reports about its bonds (run/runner.cpp): series columns, summary.json block.
//   series: bonds_1 (intact), bonds_per_particle_1 (2 x intact / particles), bonds_broken_tensile_1,
//           bonds_broken_shear_1, bonds_broken_both_1 (cumulative counts), bond_energy_J,
//           fragments_1, fragment_harmonic_mean_diameter_m (D_a, Eq. 6.4, pack/agglomerate.h)
//   summary "bonds": made, intact, broken (total, tensile, shear, both), bonds_per_particle,
//           cementation (time_s, bonds_made, particles, removed_particles, removed_bonds,
//           lambda_mean), lambda_mean, cement volume (seed Eq. 4.3, bond/cement.h):
//           cement_volume_fraction_1 (now), cement_volume_fraction_at_cementation_1,
//           dissolved_cement_volume_m3 (for the change of mean lambda since cementation, at the
//           present bond count and grain volume), grain_volume_m3, bulk_volume_m3 and
//           bulk_volume_source ([bonds] bulk_volume, else the particle bounding box at the last
//           neighbour build), porosity_without_cement_1,
//           porosity_with_cement_1, energy_J, fragments (connected components over intact bonds:
//           count, largest_particles, harmonic_mean_diameter_m = D_a of seed Eq. 6.4 over the
//           volume-equivalent fragment diameters, and the size distribution of seed Fig. 6.6:
//           size_classes_m and volume_percent_passing (%, cumulative by volume);
//           fragment_distribution in pack/agglomerate.h).
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace porescale {

class Simulation;

std::vector<std::string> bond_series_columns();
std::vector<double> bond_series_row(const Simulation& sim);
nlohmann::json bond_summary(const Simulation& sim);

}  // namespace porescale

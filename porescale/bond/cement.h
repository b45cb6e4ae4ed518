// Cement volume of the bonded-particle model (its dissolution: bond/dissolution.h).
//
// Cement volume fraction, seed Eq. 4.3 (a bond is split into two halves, each sized in proportion
// to its particle with coefficient lambda; each particle carries N_contact/N_particle bonds):
//   V_c = [3 l^2 - 3 l^2 sqrt(1 - l^2) - (1 - sqrt(1 - l^2))^3] / [6 (4/3 + (1/6) N_c/N_p)] x N_c/N_p
// with l = lambda in (0, 1], N_c/N_p = bonds per particle count ratio (bonds / particles, not the
// coordination number 2 N_c / N_p).  V_c is the cement share of the solid (grains + cement), so
// porosity with cement = 1 - (1 - porosity of the grains) / (1 - V_c).  Seed check: lambda = 0.8,
// 7,928 particles, 23,178 bonds -> V_c = 0.188; porosity 39% without cement -> 24.9% with
// (the seed quotes 39% / 24%).
#pragma once
#include <cmath>

namespace porescale {

inline double cement_volume_fraction(double lambda, double bonds_per_particle_ratio) {
  const double s = std::sqrt(1.0 - lambda * lambda);
  const double cap = 3.0 * lambda * lambda - 3.0 * lambda * lambda * s - std::pow(1.0 - s, 3);
  return cap / (6.0 * (4.0 / 3.0 + bonds_per_particle_ratio / 6.0)) * bonds_per_particle_ratio;
}

// Cement volume for grains of total volume `grain_volume` (m^3): V_c / (1 - V_c) x grain volume.
inline double cement_volume(double lambda, double bonds_per_particle_ratio, double grain_volume) {
  const double vc = cement_volume_fraction(lambda, bonds_per_particle_ratio);
  return vc / (1.0 - vc) * grain_volume;
}

inline double porosity_with_cement(double grain_porosity, double cement_fraction) {
  return 1.0 - (1.0 - grain_porosity) / (1.0 - cement_fraction);
}

}  // namespace porescale

// Small numerical experiments with known answers, shared by the tests and `porescale accuracy`:
// a binary normal impact (Hertz theory / linear restitution) and an undamped gas of spheres in a
// wall box (energy conservation).  Each returns what was measured and the wall time it took.
#pragma once
#include <string>

#include "core/material.h"

namespace porescale {

struct ImpactSetup {
  std::string law = "hertz_mindlin";
  Material material;        // both bodies (and the wall)
  double radius = 1e-3;     // m
  double speed = 0.5;       // approach speed, m/s
  bool wall = false;        // sphere on a plane wall instead of two equal spheres
  double safety = 0.02;     // time-step safety factor
};

struct ImpactResult {
  double duration = 0.0;       // s, first touch to separation (interpolated between steps)
  double peak_overlap = 0.0;   // m
  double rebound_speed = 0.0;  // separation speed, m/s
  long steps = 0;
  double wall_s = 0.0;
  double dt = 0.0;
};

ImpactResult normal_impact(const ImpactSetup& setup);

struct GasSetup {
  int per_side = 10;         // spheres per lattice side (per_side^3 in all)
  double spacing = 2.4e-3;   // m
  double speed = 1.0;        // rms velocity per component, m/s
  long steps = 10000;
  double safety = 0.1;
  double skin = 0.0;         // m; 0: engine default
  unsigned seed = 12345;
};

struct GasResult {
  double max_relative_drift = 0.0;  // max over the run of |E - E0| / E0
  long neighbour_builds = 0;
  long steps = 0;
  double wall_s = 0.0;
  double dt = 0.0;
};

// Frictionless, undamped Hertz spheres (radius 0.9-1.1 mm) in a box of six plane walls.
GasResult wall_box_gas(const GasSetup& setup);

}  // namespace porescale

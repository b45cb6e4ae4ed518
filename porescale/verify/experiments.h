// Small numerical experiments with known answers, shared by the tests and `porescale accuracy`:
// a binary normal impact (Hertz theory / linear restitution), an oblique impact (rigid-body impact
// theory, Coulomb friction) and an undamped gas of spheres in a wall box (energy conservation).
// Each returns what was measured and the wall time it took.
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
  bool limit_damping = false;  // F_N >= 0 (ContactLaw::set_limit_damping)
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

// Oblique impact, initial spin zero, no gravity, no local damping.  Sphere-wall: the sphere moves
// at speed (sin theta, 0, -cos theta) onto the plane z = 0.  Pair: two equal spheres on the x axis,
// each at half the relative speed towards the other, the relative velocity at theta to the line of
// centres (tangent +y).  `first_contact` places first touch that fraction of a step's travel after
// a step boundary (the sphere starts one step and that fraction away from touching).
struct ObliqueImpactSetup {
  ImpactSetup impact;        // law, material (both bodies and the wall), radius, speed (relative), wall, safety
  double angle_deg = 45.0;   // angle between the relative velocity and the contact normal
  double first_contact = 0.0;  // in [0, 1)
};

// Velocities along the contact normal n (pointing into the sphere i; approach > 0 before, separation
// > 0 after) and the tangent t (along the initial relative tangential velocity); spins about the
// rolling axis n x t in the sense that rolls the sphere along t.  Pair values are relative (i minus j).
struct ObliqueImpactResult {
  double normal_before = 0.0, normal_after = 0.0;          // relative normal speed, m/s
  double tangential_before = 0.0, tangential_after = 0.0;  // relative tangential velocity of the centres, m/s
  double slip_before = 0.0, slip_after = 0.0;              // tangential velocity u of the contact point, m/s
  double spin_i = 0.0, spin_j = 0.0;                       // R w after, m/s (spin_j: pair only)
  double normal_impulse = 0.0, tangential_impulse = 0.0;   // on i, N s (tangential: against t, > 0)
  double capped_stick_impulse = 0.0;  // sum of dt |F_T| over steps where the spring stuck and spring + dashpot met the cap, N s
  double tensile_impulse = 0.0;  // sum of dt F_N over the steps where F_N < 0 (the dashpot pulling), N s, <= 0
  long contact_steps = 0, sliding_steps = 0;  // steps in contact; of those, with the spring at the Coulomb limit
  // Per-step friction checks, worst over the contact, from the spring history before and after each
  // step: slip = (previous spring, rotated into the tangent plane) + u dt - spring, the part of the
  // tangential displacement the spring did not store.
  double max_slip_work = 0.0;      // max of F_T . slip / (mu |F_N| |slip|): > 0 is friction pushing the slip
  double max_spring_slip = 0.0;    // max of -xi . slip / (|xi| |slip|): > 0 is the spring (the slider) pushing it
  double max_friction_ratio = 0.0; // max of |F_T| / (mu |F_N|)
  double max_slip_power = -1.0;    // max of F_T . u / (|F_T| |u|) over steps with u along the initial slip direction
  double dt = 0.0;
  double wall_s = 0.0;
};

ObliqueImpactResult oblique_impact(const ObliqueImpactSetup& setup);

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

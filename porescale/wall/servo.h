// Servo gain law (as PFC's wall servo): the wall's normal speed towards the particles is
//   v = clamp(G (sigma_target - sigma), -v_max, v_max),  G = alpha A / (sum_c (k_N,c + d_N,c/dt) dt)
// with A the wall area, k_N,c the normal contact stiffness and d_N,c the normal dashpot of each
// wall contact (a wall moving ds in one step changes the force by (k_N + d_N/dt) ds; leaving out
// the dashpot makes the controller overshoot into a period-2 oscillation) and alpha in
// (0, 1] the relaxation factor (`gain_factor`, default 0.5: the stress error is halved per step
// if the packing responds elastically).  An explicit `gain` (m/(s Pa)) replaces G.  Without
// contacts the wall approaches at v_max.  Force control (target_force > 0) is the same law on
// the total normal force: v = clamp(G (F_target - F_N)), G = alpha / (sum_c (k_N,c + d_N,c/dt) dt).
// Integral action (integral_factor beta > 0, PI control): v = clamp(G e + I), I += beta G e each
// step, I clamped to [-v_max, v_max].  A proportional servo following a sample that keeps moving
// (a membrane on a bulging sample) lags by e = v k dt / (alpha A); the integral removes that lag.
// beta << alpha keeps the loop stable (lab membranes use 0.02).
// Paired servo (`partner` = index of the opposing wall, both pointing at each other with the same
// settings): the two walls of an axis act as one controller on their mean stress,
//   sigma_m = (F_a + F_b) / (A_a + A_b),  G = alpha (A_a + A_b) / ((K_a + K_b) dt),
// and both move towards the particles at the same speed, so the pair's midpoint stays put.  Two
// independent servos on opposite sides leave the sample's rigid translation between them
// undetermined: any net push from a third boundary (a membrane) makes sample and walls drift.
//
#pragma once
#include <memory>
#include <vector>

#include "core/types.h"

namespace porescale {

class Wall;  // wall/wall.h

struct ServoSettings {
  double target_stress = 0.0;  // Pa, compressive > 0 (stress control)
  double target_force = 0.0;   // N, > 0 selects force control: sigma, A replaced by F_N, 1
  double max_velocity = 0.0;   // m/s
  double gain_factor = 0.5;    // alpha, -
  double gain = 0.0;           // m/(s Pa); > 0 replaces the automatic G
  double integral_factor = 0.0;  // beta, -; 0: proportional only
  int partner = -1;              // index of the paired wall in the simulation (-1: none)
};

// The normal speed of servo wall `wi` of `walls` for the next step, m/s, from the walls' forces
// and stiffness of the last step (updates the wall's integral term); lo, hi: the particles' extent
// (the area of infinite walls).  A pair is evaluated in index order, so both walls get the same
// numbers bit for bit.
double servo_velocity(const std::vector<std::unique_ptr<Wall>>& walls, size_t wi, const Vec3& lo, const Vec3& hi, double dt);

}  // namespace porescale

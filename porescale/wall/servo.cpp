#include "wall/servo.h"

#include <algorithm>
#include <cmath>

#include "wall/wall.h"

namespace porescale {

double servo_velocity(const std::vector<std::unique_ptr<Wall>>& walls, size_t wi, const Vec3& lo, const Vec3& hi, double dt) {
  Wall& W = *walls[wi];
  const ServoSettings& s = W.servo;
  const bool by_force = s.target_force > 0.0;
  // a pair acts on its summed force, area and stiffness, in index order (both walls get the
  // same numbers, bit for bit)
  const Wall* other = s.partner >= 0 ? walls[static_cast<size_t>(s.partner)].get() : nullptr;
  if (other && other->control != WallControl::servo) other = nullptr;  // pairs act only as two servos
  const bool other_first = other && static_cast<size_t>(s.partner) < wi;
  const Wall& a = other_first ? *other : W;
  const Wall* b = other_first ? &W : other;
  double area = by_force ? 1.0 : a.stress_area(lo, hi);
  double force = a.normal_force, stiffness = a.stiffness;
  if (b) {
    area += by_force ? 1.0 : b->stress_area(lo, hi);  // force control: the pair's mean force
    force += b->normal_force;
    stiffness += b->stiffness;
  }
  double gain = s.gain;
  if (gain <= 0.0) gain = stiffness > 0.0 ? s.gain_factor * area / (stiffness * dt) : INFINITY;
  const double measured = b ? force / area : (by_force ? W.normal_force : W.stress);
  const double error = (by_force ? s.target_force : s.target_stress) - measured;
  double v = std::isinf(gain) ? s.max_velocity : gain * error;
  if (s.integral_factor > 0.0 && !std::isinf(gain)) {
    W.servo_integral = std::clamp(W.servo_integral + s.integral_factor * gain * error, -s.max_velocity, s.max_velocity);
    v += W.servo_integral;
  }
  return std::clamp(v, -s.max_velocity, s.max_velocity);
}

}  // namespace porescale

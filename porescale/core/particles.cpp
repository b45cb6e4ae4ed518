#include "core/particles.h"

#include "core/groups.h"

namespace porescale {
namespace {
template <class T>
void apply_order(std::vector<T>& a, const std::vector<uint32_t>& order) {
  if (a.empty()) return;  // an optional array that is not in use
  std::vector<T> b(order.size());
  for (size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
  a.swap(b);
}
template <class T>
void erase_flagged(std::vector<T>& a, const std::vector<uint8_t>& remove) {
  size_t w = 0;
  for (size_t k = 0; k < a.size(); ++k)
    if (!remove[k]) a[w++] = a[k];
  a.resize(w);
}
template <class F>
void for_each_array(ParticleStore& p, F&& f) {
  f(p.position); f(p.velocity); f(p.angular_velocity); f(p.force); f(p.torque); f(p.orientation);
  f(p.radius); f(p.mass); f(p.inv_mass); f(p.inv_inertia); f(p.material); f(p.id); f(p.fixed);
  f(p.group_bits); f(p.interaction_force); f(p.initial_position); f(p.external_force); f(p.external_torque);
}
}  // namespace

void ParticleStore::permute(const std::vector<uint32_t>& order) {
  for_each_array(*this, [&](auto& a) { apply_order(a, order); });
}

void ParticleStore::enable_groups() {
  if (group_bits.size() == size()) return;
  group_bits.assign(size(), 0);
  interaction_force.assign(size(), Vec3::Zero());
  initial_position = position;
}

void ParticleStore::enable_external_loads() {
  if (external_force.size() == size()) return;
  external_force.assign(size(), Vec3::Zero());
  external_torque.assign(size(), Vec3::Zero());
}

void ParticleStore::zero_clamped_velocities() {
  for (size_t p = 0; p < size(); ++p) {
    const uint8_t f = fixed[p];
    if (!f) continue;
    for (int c = 0; c < 3; ++c)
      if (f & dof::kFixTranslation[c]) velocity[p][c] = 0.0;
    if (f & dof::kFixRotation) angular_velocity[p].setZero();
  }
}

void ParticleStore::remove_if(const std::vector<uint8_t>& remove) {
  for_each_array(*this, [&](auto& a) { erase_flagged(a, remove); });
}

}  // namespace porescale

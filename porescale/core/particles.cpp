#include "core/particles.h"

namespace porescale {
namespace {
template <class T>
void apply_order(std::vector<T>& a, const std::vector<uint32_t>& order) {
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
}
}  // namespace

void ParticleStore::permute(const std::vector<uint32_t>& order) {
  for_each_array(*this, [&](auto& a) { apply_order(a, order); });
}

void ParticleStore::remove_if(const std::vector<uint8_t>& remove) {
  for_each_array(*this, [&](auto& a) { erase_flagged(a, remove); });
}

}  // namespace porescale

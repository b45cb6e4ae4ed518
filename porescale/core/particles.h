// Particle store: rigid spheres, structure-of-arrays hot data (Newton-Euler, seed Eq. 2.47).
// Orientation is a unit quaternion (body to world).  Inertia of a solid sphere I = 2/5 m R^2, so
// the gyroscopic term w x I w of Eq. 2.47 vanishes.  Units: m, m/s, rad/s, kg, kg m^2, N, N m.
// `fixed` is a bit mask of clamped and prescribed degrees of freedom (core/groups.h: 0 = free,
// dof::kFixAll = not integrated).  The group arrays below are empty unless a scene has groups
// (enable_groups, enable_external_loads); when present they have one entry per particle and
// follow every re-sort and removal.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/material.h"
#include "core/types.h"

namespace porescale {

struct ParticleStore {
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  std::vector<Quat> orientation;
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<int32_t> material;
  std::vector<int64_t> id;      // stable id, survives spatial re-sorting
  std::vector<uint8_t> fixed;   // dof:: bits (core/groups.h); 0: free
  // --- groups (core/groups.h), empty without them
  std::vector<uint32_t> group_bits;        // bit k: member of group k
  std::vector<Vec3> interaction_force;     // N, contact + bond + wall force of the last evaluation
  std::vector<Vec3> initial_position;      // m, position when the groups were set up
  std::vector<Vec3> external_force;        // N, per particle, added every step
  std::vector<Vec3> external_torque;       // N m


  size_t size() const { return position.size(); }

  // Adds a sphere of the given material; mass from the material density.
  size_t add(const Vec3& x, double r, int mat, const MaterialTable& mats, const Vec3& v = Vec3::Zero(),
             const Vec3& w = Vec3::Zero()) {
    const double m = mats[mat].density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    position.push_back(x);
    velocity.push_back(v);
    angular_velocity.push_back(w);
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    orientation.push_back(Quat::Identity());
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    material.push_back(mat);
    id.push_back(next_id_++);
    fixed.push_back(0);
    if (!group_bits.empty()) {
      group_bits.push_back(0);
      interaction_force.push_back(Vec3::Zero());
      initial_position.push_back(x);
    }
    if (!external_force.empty()) {
      external_force.push_back(Vec3::Zero());
      external_torque.push_back(Vec3::Zero());
    }
    return size() - 1;
  }

  bool has_groups() const { return !group_bits.empty(); }
  bool has_external_loads() const { return !external_force.empty(); }
  // Allocates the group arrays (no memberships; initial positions = the current ones).
  void enable_groups();
  // Allocates the external force and torque (zero).
  void enable_external_loads();
  // Sets the velocity of every clamped component (and the angular velocity of a clamped rotation) to 0.
  void zero_clamped_velocities();

  // Reorders every per-particle array so that new index k holds old particle order[k].
  void permute(const std::vector<uint32_t>& order);

  // Removes the particles whose flag is set, keeping the order of the rest.
  void remove_if(const std::vector<uint8_t>& remove);

  int64_t next_id() const { return next_id_; }
  void set_next_id(int64_t n) { next_id_ = n; }

 private:
  int64_t next_id_ = 0;
};

}  // namespace porescale

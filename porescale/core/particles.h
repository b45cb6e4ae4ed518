// Particle store: rigid spheres, structure-of-arrays hot data (Newton-Euler, seed Eq. 2.47).
// Orientation is a unit quaternion (body to world).  Inertia of a solid sphere I = 2/5 m R^2, so
// the gyroscopic term w x I w of Eq. 2.47 vanishes.  Units: m, m/s, rad/s, kg, kg m^2, N, N m.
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
  std::vector<uint8_t> fixed;   // 1: not integrated (clamped particle)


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

    return size() - 1;
  }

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

// Particle groups: named sets of particles that a scene clamps, loads, drives and measures
// (the `[[group]]` section, scene/scene_groups.h).  The engine's side is per particle and lives in
// ParticleStore (core/particles.h), so it follows the particles through re-sorting, removal and
// checkpoints:
//   fixed            bit mask per particle (below): clamped or prescribed degrees of freedom
//   group_bits       bit k set: the particle belongs to group k (at most kMaxGroups groups; a
//                    particle may belong to several)
//   external_force   N, and external_torque, N m, per particle: added to the particle's force
//                    and torque every step (each particle carries its own load, as LAMMPS
//                    `fix addforce` and PFC `ball attribute force-app`; not a group total)
//   interaction_force  N: the contact, bond and wall forces on the particle at the last force
//                    evaluation (before gravity, external loads and damping), for the reports
//   initial_position m: where the particle was when the groups were set up, for displacements
// All of these are empty (and cost nothing in the step) unless a scene has groups; the external
// loads only when some group has a force or torque.
//
// Degrees of freedom, ParticleStore::fixed:
//   kFixX, kFixY, kFixZ  clamped translation component: neither kicked nor drifted (the
//                        particle keeps that coordinate exactly; its velocity component is 0)
//   kFixRotation         clamped rotation: angular velocity held (0) and orientation kept
//   kFixAll              all four: the particle is not integrated at all (the engine's original
//                        meaning of a fixed particle)
//   kPrescribedX/Y/Z     prescribed velocity component: never kicked, so the particle moves at
//                        the velocity it was given regardless of forces (LAMMPS `fix move linear`)
// A component is either clamped or prescribed, never both.
// Group measurements (GroupState): force = sum of interaction_force over the members (N; for a
// clamped group the load it transmits to its support, the support's reaction being its
// negative), displacement = mean of (position - initial_position) over the members (m).
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace porescale {

struct ParticleStore;

namespace dof {
inline constexpr uint8_t kFixX = 1, kFixY = 2, kFixZ = 4, kFixRotation = 8, kFixAll = 15;
inline constexpr uint8_t kPrescribedX = 16, kPrescribedY = 32, kPrescribedZ = 64;
inline constexpr uint8_t kFixTranslation[3] = {kFixX, kFixY, kFixZ};
inline constexpr uint8_t kPrescribed[3] = {kPrescribedX, kPrescribedY, kPrescribedZ};
}  // namespace dof

// A clamp code: letters x, y, z (translation components) and r (rotation), each at most once, in
// any order ("xyzr" clamps everything); "-" clamps nothing.  Returns false (with `why`) for
// anything else.
bool parse_fixed_code(std::string_view code, uint8_t& mask, std::string& why);
// The code of the clamp bits of `mask` ("xz", "xyzr", "-").
std::string fixed_code(uint8_t mask);

struct GroupState {
  long particles = 0;
  Vec3 force = Vec3::Zero();         // N
  Vec3 displacement = Vec3::Zero();  // m
};

class ParticleGroups {
 public:
  static constexpr int kMaxGroups = 32;  // bits of ParticleStore::group_bits

  // Registers a group name; returns its bit.  Throws Error for a duplicate or a 33rd name.
  int add(const std::string& name);
  int find(const std::string& name) const;  // -1 if none
  const std::vector<std::string>& names() const { return names_; }
  size_t size() const { return names_.size(); }

  // Force and mean displacement of every group, summed in particle order.
  std::vector<GroupState> measure(const ParticleStore& P) const;

 private:
  std::vector<std::string> names_;
};

}  // namespace porescale

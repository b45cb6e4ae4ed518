// The [[group]] sections of a scene: named sets of particles with initial velocities, clamps,
// constant external loads and prescribed velocities, each measured in the run's series and
// summary (core/groups.h holds the engine's side).
//
//   [[group]]
//   name = "clamp"                        # required, unique; letters, digits, '_' and '-'
//   # the selection, exactly one of:
//   region = { type = "box", min = [x, y, z], max = [x, y, z] }       # particle centre inside
//   region = { type = "sphere", centre = [x, y, z], radius = "1 mm" }
//   region = { type = "cylinder", base = [x, y, z], radius = r, height = h }  # axis along z
//   ids = [first, last]                   # particle ids, inclusive (ids count from 0 in the
//                                         #   order [particles] made them: the file's row order)
//   file_group = "tip"                    # the particle file's `group` column
//   all = true
//   # what the group does (all optional):
//   velocity = [vx, vy, vz]               # initial velocity, m/s (set once, at the start)
//   angular_velocity = [wx, wy, wz]       # initial angular velocity, rad/s
//   fixed = "xyzr"                        # clamp: letters x, y, z (translation components) and
//                                         #   r (rotation); a clamped component has velocity 0
//                                         #   and its coordinate never changes
//   prescribed_velocity = [vx, vy, vz]    # held velocity, m/s, whatever the forces (LAMMPS `fix
//   prescribed_velocity = { z = "-1 mm/s" }  #   move linear`); a table sets only the components it names
//   force = [fx, fy, fz]                  # constant external force on EACH particle of the
//   torque = [tx, ty, tz]                 #   group, N and N m (not a total split among them)
// Quantities take units ("0.2 m/s", "1 mN", "5 rad/s", "1 uN m").
//
// Order: the particle file's columns first (velocities, its `fixed` clamps), then the groups'
// initial velocities in the order the groups are written (a later group overrides an earlier one
// for a particle in both), then clamps and prescribed velocities, which set the velocity of the
// components they hold.  Loads of overlapping groups add up.  Errors (naming file, line, section
// and key): a selection that selects no particle; a component clamped and prescribed (in one group,
// across groups, or against the file's `fixed` column); two different prescribed velocities for
// one component; a non-zero initial velocity on a component the same group clamps or prescribes;
// `file_group` when the file has no group column; unknown keys; duplicate names.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/simulation.h"
#include "scene/scene_particles.h"
#include "porelab/toml_reader.h"

namespace porescale {

// Reads every [[group]] of the scene and sets the groups up in sim (particles must exist).
void read_group_sections(const std::vector<porelab::TomlTable>& groups, Simulation& sim, const ParticleFileLabels& file);

}  // namespace porescale

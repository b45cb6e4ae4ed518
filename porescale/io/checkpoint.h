// Restart checkpoints: the complete dynamic state of a Simulation in an HDF5 group `checkpoint/`,
// enough to continue bit-identically (LAMMPS-style restart check: the same trajectory with and
// without a round trip through the file).
//
// Written: particles (every ParticleStore array, incl. force, torque, orientation,
// velocities, fixed, id, mass, inverse mass and inertia, next_id; with groups (core/groups.h) the
// group names, memberships, interaction forces, initial positions and external loads); pairs (i, j, tangential spring
// history, touching; the per-pair forces are recomputed by the next pair pass); the neighbour
// reference positions and build count; the particle bounding box of the last build; the bonds
// and their break records (bond/bond_io.h), when the scene has bonds; every engine
// setting; time, step count, dt; per wall its control and servo settings and its movable state
// (plane point, cylinder point and radius, velocities, measured force / stress / displacement /
// stiffness / contacts, moved_since_build, candidate list, per-particle history).
// Keys are names, never positions; `format` is bumped when the layout changes.
//
// Not written, so the reading side must supply it: materials, contact law and walls come from
// the scene.  read_checkpoint restores into a Simulation built from the same scene and checks that
// the contact law, the material names and the walls (count, order, kind, name) agree, throwing
// Error on the first mismatch.
#pragma once
#include <filesystem>
#include <functional>

#include "porelab/h5.h"

namespace porescale {

class Simulation;

// Writes `checkpoint/` into an open file, replacing an earlier one, and flushes.  (HDF5 does not
// reclaim the replaced group's space; for frequent checkpoints prefer the file form below.)
void write_checkpoint(porelab::h5::File& file, const Simulation& sim);
// Writes a checkpoint file: into a private temporary beside `path` (mkstemp), closed, synced
// and renamed over `path`, so a crash or a full disk while writing leaves the previous checkpoint
// intact.  `extra` adds attributes to `checkpoint/` (the runner's lab-test state and scene hash)
// before the group is sealed.
void write_checkpoint(const std::filesystem::path& path, const Simulation& sim, const std::function<void(porelab::h5::Group&)>& extra = {});

// The group carries a SHA-256 of its content (h5::Group::seal), checked before anything is read.
// Restores the state in `checkpoint/` into sim (built from the same scene, initialized or not)
// and calls sim.resume(time, steps, dt).
void read_checkpoint(const porelab::h5::File& file, Simulation& sim);
void read_checkpoint(const std::filesystem::path& path, Simulation& sim);

}  // namespace porescale

// The [particles] section of a scene: where the spheres come from.
//   source = "lattice": lattice = "simple_cubic" | "fcc" | "hcp", radius, spacing?, jitter?,
//                       min = [...], max = [...] (box filled)
//   source = "random":  region = "box" (min, max) | "cylinder" (base, radius, height),
//                       diameter (mono) | diameter_min + diameter_max (uniform by number) |
//                       diameters + fractions (list), porosity, count?
//   source = "file":    file = "particles.txt": CSV or whitespace, the plain `x y z radius
//                       [material]` in m or named columns with units in a header
//                       (pack/particle_file.h: position, radius or diameter, material,
//                       velocity, angular velocity, orientation, fixed, group); velocities,
//                       orientations and clamps are taken from the file
//   source = "frame":   file = "run.h5", frame = -1 — a frame of an earlier run (io/output.h
//                       layout): frame = k >= 0 is the k-th frame written, a negative k counts
//                       from the end (-1: the last).  Positions, radii, velocities, angular velocities,
//                       orientations, ids and materials are taken from it; each material index is
//                       turned into a name through the file's root `materials` list and matched by
//                       name to this scene's [[material]]s (masses from this scene's densities), so
//                       the scene may list them in another order or change their parameters; a name
//                       it lacks is an error naming the run file.  Time restarts at 0; contact
//                       history is not carried over (for an exact continuation use --restart).
// Common (not with "frame"): material (name; required with several materials), velocity = [...]
// (initial, m/s; not with a file that has velocity columns).  Relative file names are relative to
// the scene file's folder.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/simulation.h"
#include "porelab/toml_reader.h"

namespace porescale {

// What [particles] tells the [[group]]s (scene/scene_groups.h) about a particle file.
struct ParticleFileLabels {
  std::string file;                // path of the particle file ("" for other sources)
  bool has_group_column = false;
  std::vector<int64_t> id;         // particle id of each file row
  std::vector<std::string> group;  // its `group` value (when the file has the column)
};

ParticleFileLabels add_scene_particles(const porelab::TomlTable& t, Simulation& sim, uint64_t seed, const std::string& base_dir);

}  // namespace porescale

// The [particles] section of a scene: where the spheres come from.
//   source = "lattice": lattice = "simple_cubic" | "fcc" | "hcp", radius, spacing?, jitter?,
//                       min = [...], max = [...] (box filled)
//   source = "random":  region = "box" (min, max) | "cylinder" (base, radius, height),
//                       diameter (mono) | diameter_min + diameter_max (uniform by number) |
//                       diameters + fractions (list), porosity, count?
//   source = "file":    file = "particles.txt" (x y z radius [material], CSV or whitespace)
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
// (initial, m/s).  Relative file names are relative to the scene file's folder.
#pragma once
#include <cstdint>
#include <string>

#include "core/simulation.h"
#include "scene/toml_reader.h"

namespace porescale {

void add_scene_particles(const TomlTable& t, Simulation& sim, uint64_t seed, const std::string& base_dir);

}  // namespace porescale

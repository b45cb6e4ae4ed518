// The [particles] section of a scene: where the spheres come from.
//   source = "lattice": lattice = "simple_cubic" | "fcc" | "hcp", radius, spacing?, jitter?,
//                       min = [...], max = [...] (box filled)
//   source = "random":  region = "box" (min, max) | "cylinder" (base, radius, height),
//                       diameter (mono) | diameter_min + diameter_max (uniform by number) |
//                       diameters + fractions (list), porosity, count?
//   source = "file":    file = "particles.txt" (x y z radius [material], CSV or whitespace)
//   source = "frame":   file = "run.h5", frame = -1 (last) — a frame of an earlier run
// Common: material (name; required with several materials), velocity = [...] (initial, m/s).
#pragma once
#include <cstdint>
#include <string>

#include "core/simulation.h"
#include "scene/toml_reader.h"

namespace porescale {

void add_scene_particles(const TomlTable& t, Simulation& sim, uint64_t seed, const std::string& base_dir);

}  // namespace porescale

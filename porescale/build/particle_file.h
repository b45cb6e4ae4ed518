// Particle files: one sphere per line, `x y z radius [material]`, SI units (m), either
// comma-separated (CSV) or separated by whitespace.  '#' starts a comment (whole line or the rest
// of a line); blank lines are skipped.  An optional header line (the first non-comment line, when
// its first field is not a number) names the columns: x, y, z, radius (or r) and optionally
// material, in that order.  The material column is a material name or a 0-based index into the
// scene's material table; it is resolved by to_packing.  All data lines must have the same number
// of columns (4 or 5).  Every error names the file, the line number and what is wrong.
#pragma once
#include <string>
#include <vector>

#include "build/packing.h"
#include "core/material.h"
#include "core/types.h"

namespace porescale {

struct ParticleFile {
  std::string path;
  std::vector<Vec3> position;       // m
  std::vector<double> radius;       // m, > 0
  std::vector<std::string> material;  // as written (name or index); empty when the file has 4 columns
  std::vector<int> line;            // 1-based line number of each sphere, for later messages
  bool has_material() const { return !material.empty(); }
  size_t size() const { return position.size(); }
};

ParticleFile read_particle_file(const std::string& path);

// Resolves the material column against `materials` (names first, then 0-based indices); spheres
// of a 4-column file get `default_material`.  Errors name the file and line.
PackingSpec to_packing(const ParticleFile& file, const MaterialTable& materials, int default_material = 0);

// Writes `x,y,z,radius,material` CSV with a header; material names from `materials` when given
// (and every index is in range), indices otherwise.  17 significant digits: reading the file back
// gives the same doubles.
void write_particle_file(const std::string& path, const PackingSpec& spec, const MaterialTable* materials = nullptr);

}  // namespace porescale

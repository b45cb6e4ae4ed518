// Particle files: one sphere per line, either comma-separated (CSV) or separated by whitespace.
// '#' starts a comment (whole line or the rest of a line); blank lines are skipped.
//
// Plain form: `x y z radius [material]` in m, no header or a header line naming those columns
// (x, y, z, radius or r, material).  All data lines have the same number of columns (4 or 5).
//
// Named form: a header line (the first non-comment line, when its first field is not a number)
// names the columns in any order, each optionally with its unit in brackets right after the name
// (no blank inside the brackets of a whitespace-separated file), e.g.
//   x[mm], y[mm], z[mm], radius[um], material, vx[m/s], vy, vz, wx[rad/s], wy, wz, q0, q1, q2, q3, fixed, group
// Columns (names case-insensitive; a column without a unit is in SI):
//   x, y, z                 position, required; a length unit (m, mm, um, ...)
//   radius | r              radius, or diameter | d (one of the two, required); a length unit
//   material                a material name or a 0-based index into the scene's materials
//   vx, vy, vz              initial velocity (all three or none); a velocity unit (m/s, mm/s, ...)
//   wx, wy, wz              initial angular velocity (all three or none); a rate unit (rad/s, 1/s, Hz)
//   qw, qx, qy, qz          orientation, unit quaternion body -> world, scalar first (q0, q1, q2,
//     or q0, q1, q2, q3     q3 is the same order); all four or none; no unit; normalised when
//                           within 1e-6 of unit norm, an error otherwise
//   fixed                   clamp code per sphere: letters x, y, z (translation components) and
//                           r (rotation), "-" for none (core/groups.h); a clamped component's velocity is 0
//   group                   a name, for a scene's [[group]] file_group = "name" (scene/scene_groups.h)
// Every data line has as many columns as the header.  Errors name the file and the line (the
// header's line for a bad column: an unknown or repeated name, a unit of the wrong dimension such
// as radius[m/s], a unit on a text or dimensionless column, an incomplete vector) and what is wrong.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "pack/packing.h"
#include "core/material.h"
#include "core/types.h"

namespace porescale {

struct ParticleFile {
  std::string path;
  std::vector<Vec3> position;       // m
  std::vector<double> radius;       // m, > 0
  std::vector<std::string> material;  // as written (name or index); empty when the file has 4 columns
  std::vector<int> line;            // 1-based line number of each sphere, for later messages
  // optional columns (named form); each empty when the file lacks it
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<Quat> orientation;       // unit
  std::vector<uint8_t> fixed;          // dof:: clamp bits (core/groups.h)
  std::vector<std::string> group;      // names
  int header_line = 0;                 // 0: no header
  std::vector<std::string> columns;    // the header's column names, as written (without units)
  bool has_material() const { return !material.empty(); }
  bool has_group() const { return !group.empty(); }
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

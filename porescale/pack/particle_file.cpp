#include "pack/particle_file.h"

#include "core/groups.h"
#include "porelab/units.h"
#include "porelab/resources.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace porescale {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Fields of a line: comma-separated (CSV) or separated by whitespace outside brackets (so that a
// header's `vx[m/s]` stays one field).
std::vector<std::string_view> split(std::string_view s, bool csv) {
  std::vector<std::string_view> out;
  if (csv) {
    size_t start = 0;
    for (;;) {
      const size_t comma = s.find(',', start);
      out.push_back(trim(s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  } else {
    size_t k = 0;
    while (k < s.size()) {
      while (k < s.size() && std::isspace(static_cast<unsigned char>(s[k]))) ++k;
      const size_t b = k;
      int depth = 0;
      while (k < s.size() && (depth > 0 || !std::isspace(static_cast<unsigned char>(s[k])))) {
        depth += s[k] == '[' ? 1 : s[k] == ']' ? -1 : 0;
        ++k;
      }
      if (k > b) out.push_back(s.substr(b, k - b));
    }
  }
  return out;
}

bool parse_number(std::string_view s, double& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(value);
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// What a column holds.  Vector columns (position, velocity, ...) carry their component.
enum class Kind { position, radius, diameter, material, velocity, angular_velocity, orientation, fixed, group };

struct Column {
  std::string name;   // as the file writes it (without the unit), or the plain form's name
  Kind kind = Kind::position;
  int component = 0;  // x y z (0 1 2); orientation w x y z (0 1 2 3)
  double factor = 1.0;
  bool has_unit = false;
};

struct KnownColumn {
  const char* name;
  Kind kind;
  int component;
};

constexpr KnownColumn kKnown[] = {
    {"x", Kind::position, 0},          {"y", Kind::position, 1},          {"z", Kind::position, 2},
    {"radius", Kind::radius, 0},       {"r", Kind::radius, 0},            {"diameter", Kind::diameter, 0},
    {"d", Kind::diameter, 0},          {"material", Kind::material, 0},   {"vx", Kind::velocity, 0},
    {"vy", Kind::velocity, 1},         {"vz", Kind::velocity, 2},         {"wx", Kind::angular_velocity, 0},
    {"wy", Kind::angular_velocity, 1}, {"wz", Kind::angular_velocity, 2}, {"qw", Kind::orientation, 0},
    {"qx", Kind::orientation, 1},      {"qy", Kind::orientation, 2},      {"qz", Kind::orientation, 3},
    {"q0", Kind::orientation, 0},      {"q1", Kind::orientation, 1},      {"q2", Kind::orientation, 2},
    {"q3", Kind::orientation, 3},      {"fixed", Kind::fixed, 0},         {"group", Kind::group, 0},
};

const char* kKnownList = "x, y, z, radius (r) or diameter (d), material, vx, vy, vz, wx, wy, wz, qw, qx, qy, qz (or q0..q3), fixed, group";

// The dimension a column's unit must have; none for orientation, and text columns take no unit.
bool column_dimension(Kind kind, porelab::Dimension& d) {
  switch (kind) {
    case Kind::position: case Kind::radius: case Kind::diameter: d = porelab::dim::length; return true;
    case Kind::velocity: d = porelab::dim::velocity; return true;
    case Kind::angular_velocity: d = porelab::dim::rate; return true;
    default: return false;
  }
}

bool numeric(Kind kind) { return kind != Kind::material && kind != Kind::fixed && kind != Kind::group; }

// The columns of a header line; `fail` names the file and line.
template <class Fail>
std::vector<Column> header_columns(const std::vector<std::string_view>& fields, Fail&& fail) {
  std::vector<Column> cols;
  for (size_t c = 0; c < fields.size(); ++c) {
    std::string_view field = fields[c], unit;
    if (const size_t open = field.find('['); open != std::string_view::npos) {
      if (field.back() != ']' || field.find('[', open + 1) != std::string_view::npos)
        throw fail(fmt::format("header column {} '{}': write a unit in brackets after the name, e.g. 'x[mm]'", c + 1, field));
      unit = trim(field.substr(open + 1, field.size() - open - 2));
      field = trim(field.substr(0, open));
      if (unit.empty()) throw fail(fmt::format("header column {} '{}': empty unit brackets", c + 1, fields[c]));
    }
    const std::string name = lower(field);
    const KnownColumn* known = nullptr;
    for (const KnownColumn& k : kKnown)
      if (name == k.name) known = &k;
    if (!known) throw fail(fmt::format("header column {} '{}' is not a known column ({})", c + 1, field, kKnownList));
    Column col{std::string(field), known->kind, known->component, 1.0, !unit.empty()};
    for (const Column& other : cols) {
      const bool same_radius = (col.kind == Kind::radius || col.kind == Kind::diameter) &&
                               (other.kind == Kind::radius || other.kind == Kind::diameter);
      if ((other.kind == col.kind && other.component == col.component) || same_radius)
        throw fail(fmt::format("header column {} '{}' repeats column '{}'", c + 1, field, other.name));
    }
    if (col.has_unit) {
      porelab::Dimension d;
      if (!column_dimension(col.kind, d))
        throw fail(fmt::format("header column {} '{}': {} takes no unit", c + 1, fields[c],
                               numeric(col.kind) ? "an orientation quaternion (dimensionless)" : "a text column"));
      try {
        col.factor = porelab::parse_quantity("1 " + std::string(unit), d);
      } catch (const std::invalid_argument& e) {
        throw fail(fmt::format("header column {} '{}': unit '{}' is not a {} unit ({})", c + 1, fields[c], unit,
                               d == porelab::dim::length ? "length" : d == porelab::dim::velocity ? "velocity" : "rate", e.what()));
      }
    }
    cols.push_back(std::move(col));
  }
  // complete vectors and the required columns
  const auto count = [&](Kind kind) {
    size_t n = 0;
    for (const Column& col : cols) n += col.kind == kind;
    return n;
  };
  const struct {
    Kind kind;
    size_t need;
    const char* what;
  } groups[] = {{Kind::position, 3, "position: x, y and z"},
                {Kind::velocity, 3, "velocity: vx, vy and vz"},
                {Kind::angular_velocity, 3, "angular velocity: wx, wy and wz"},
                {Kind::orientation, 4, "orientation: qw, qx, qy and qz (or q0..q3)"}};
  for (const auto& g : groups) {
    const size_t n = count(g.kind);
    if (n != 0 && n != g.need) throw fail(fmt::format("header has {} of the {} columns of the {}; give all or none", n, g.need, g.what));
  }
  if (count(Kind::position) == 0) throw fail("header lacks the position columns x, y, z");
  if (count(Kind::radius) + count(Kind::diameter) == 0) throw fail("header lacks a radius (radius or r) or diameter (diameter or d) column");
  return cols;
}

std::string column_list(const std::vector<Column>& cols) {
  std::string s;
  for (const Column& c : cols) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

}  // namespace

ParticleFile read_particle_file(const std::string& path) {
  // rows of at least ~40 bytes: the memory of the spheres they can hold is checked before reading
  const double bytes = porelab::require_file_size(path, 2.0 * 1073741824.0, "particle file");
  porelab::require_memory(bytes / 40.0 * porelab::kBytesPerParticle, fmt::format("particle file '{}'", path));
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("particle file '{}': cannot open it for reading", path));
  ParticleFile file;
  file.path = path;
  std::string text;
  int line_no = 0;
  std::vector<Column> cols;  // fixed by the header or the first data line
  bool seen_first = false;
  auto fail = [&](const std::string& what) -> Error { return Error(fmt::format("particle file '{}', line {}: {}", path, line_no, what)); };
  bool has_velocity = false, has_spin = false, has_orientation = false, has_fixed = false;
  const auto setup = [&] {
    for (const Column& c : cols) {
      has_velocity |= c.kind == Kind::velocity;
      has_spin |= c.kind == Kind::angular_velocity;
      has_orientation |= c.kind == Kind::orientation;
      has_fixed |= c.kind == Kind::fixed;
    }
  };
  while (std::getline(in, text)) {
    ++line_no;
    std::string_view line(text);
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const bool csv = line.find(',') != std::string_view::npos;
    const std::vector<std::string_view> fields = split(line, csv);
    double value;
    if (!seen_first && !parse_number(fields[0], value)) {
      seen_first = true;
      cols = header_columns(fields, fail);
      for (const Column& c : cols) file.columns.push_back(c.name);
      file.header_line = line_no;
      setup();
      continue;
    }
    seen_first = true;
    if (cols.empty()) {
      // no header: the plain form, x y z radius [material] in m
      if (fields.size() != 4 && fields.size() != 5)
        throw fail(fmt::format("{} columns; expected 4 or 5 (x, y, z, radius[, material])", fields.size()));
      cols = {{"x", Kind::position, 0}, {"y", Kind::position, 1}, {"z", Kind::position, 2}, {"radius", Kind::radius, 0}};
      if (fields.size() == 5) cols.push_back({"material", Kind::material, 0});
      setup();
    } else if (fields.size() != cols.size()) {
      if (file.header_line > 0)
        throw fail(fmt::format("{} columns; expected {} like the header (line {}: {})", fields.size(), cols.size(), file.header_line,
                               column_list(cols)));
      throw fail(fmt::format("{} columns; expected {} like the lines before ({})", fields.size(), cols.size(), column_list(cols)));
    }
    Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
    double q[4] = {1, 0, 0, 0};
    double radius = 0.0;
    uint8_t fixed = 0;
    for (size_t c = 0; c < cols.size(); ++c) {
      const Column& col = cols[c];
      if (!numeric(col.kind)) {
        if (fields[c].empty()) throw fail(fmt::format("column {} ({}) is empty", c + 1, col.name));
        if (col.kind == Kind::material) file.material.emplace_back(fields[c]);
        if (col.kind == Kind::group) file.group.emplace_back(fields[c]);
        if (col.kind == Kind::fixed) {
          std::string why;
          if (!parse_fixed_code(fields[c], fixed, why)) throw fail(fmt::format("column {} ({}): {}", c + 1, col.name, why));
        }
        continue;
      }
      double number;
      if (!parse_number(fields[c], number))
        throw fail(fmt::format("column {} ({}): '{}' is not a finite number", c + 1, col.name, fields[c]));
      if (col.has_unit) number *= col.factor;
      switch (col.kind) {
        case Kind::position: x[col.component] = number; break;
        case Kind::radius:
          if (!(number > 0.0)) throw fail(fmt::format("radius {} {} must be > 0", fields[c], col.has_unit ? "(" + col.name + ")" : "m"));
          radius = number;
          break;
        case Kind::diameter:
          if (!(number > 0.0)) throw fail(fmt::format("diameter {} must be > 0", fields[c]));
          radius = 0.5 * number;
          break;
        case Kind::velocity: v[col.component] = number; break;
        case Kind::angular_velocity: w[col.component] = number; break;
        case Kind::orientation: q[col.component] = number; break;
        default: break;
      }
    }
    file.position.push_back(x);
    file.radius.push_back(radius);
    file.line.push_back(line_no);
    if (has_velocity) file.velocity.push_back(v);
    if (has_spin) file.angular_velocity.push_back(w);
    if (has_fixed) file.fixed.push_back(fixed);
    if (has_orientation) {
      Quat o(q[0], q[1], q[2], q[3]);
      const double norm = o.norm();
      if (!(std::abs(norm - 1.0) < 1e-6)) throw fail(fmt::format("orientation ({}, {}, {}, {}) is not a unit quaternion (norm {:.6g})", q[0], q[1], q[2], q[3], norm));
      if (std::abs(norm - 1.0) > 1e-12) o.normalize();
      file.orientation.push_back(o);
    }
  }
  if (in.bad()) throw Error(fmt::format("particle file '{}': read error after line {}", path, line_no));
  if (file.size() == 0) throw Error(fmt::format("particle file '{}': no particles ({} lines, all blank, comments or a header)", path, line_no));
  return file;
}

PackingSpec to_packing(const ParticleFile& file, const MaterialTable& materials, int default_material) {
  PackingSpec spec;
  spec.position = file.position;
  spec.radius = file.radius;
  spec.material.reserve(file.size());
  for (size_t k = 0; k < file.size(); ++k) {
    if (!file.has_material()) {
      if (default_material < 0 || default_material >= materials.size())
        throw Error(fmt::format("particle file '{}': default material index {} is not in the table ({} materials)", file.path,
                                default_material, materials.size()));
      spec.material.push_back(default_material);
      continue;
    }
    const std::string& token = file.material[k];
    int m = materials.find(token);
    if (m < 0) {
      int index = -1;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), index);
      if (ec == std::errc() && end == token.data() + token.size()) {
        if (index < 0 || index >= materials.size())
          throw Error(fmt::format("particle file '{}', line {}: material index {} is out of range (the table has {} materials)", file.path,
                                  file.line[k], index, materials.size()));
        m = index;
      } else {
        std::string known;
        for (const Material& mat : materials.all()) known += (known.empty() ? "" : ", ") + mat.name;
        throw Error(fmt::format("particle file '{}', line {}: material '{}' unknown; known: {}", file.path, file.line[k], token,
                                known.empty() ? "(none)" : known));
      }
    }
    spec.material.push_back(m);
  }
  return spec;
}

void write_particle_file(const std::string& path, const PackingSpec& spec, const MaterialTable* materials) {
  bool names = materials != nullptr;
  for (int m : spec.material)
    if (!materials || m < 0 || m >= materials->size()) names = false;
  if (names)  // a name the reader could not split back off (or one that reads as an index)
    for (const Material& mat : materials->all()) {
      int dummy;
      const auto [end, ec] = std::from_chars(mat.name.data(), mat.name.data() + mat.name.size(), dummy);
      if (mat.name.empty() || mat.name.find_first_of(",# \t\r\n") != std::string::npos ||
          (ec == std::errc() && end == mat.name.data() + mat.name.size()))
        names = false;
    }
  std::ofstream out(path);
  if (!out) throw Error(fmt::format("particle file '{}': cannot open it for writing", path));
  out << "x,y,z,radius,material\n";
  for (size_t k = 0; k < spec.size(); ++k) {
    const Vec3& x = spec.position[k];
    const int m = k < spec.material.size() ? spec.material[k] : 0;
    out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},", x.x(), x.y(), x.z(), spec.radius[k]);
    if (names)
      out << (*materials)[m].name << '\n';
    else
      out << m << '\n';
  }
  if (!out) throw Error(fmt::format("particle file '{}': write failed", path));
}

}  // namespace porescale

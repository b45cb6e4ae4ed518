#include "build/particle_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

namespace porescale {

namespace {

constexpr const char* column_names[5] = {"x", "y", "z", "radius", "material"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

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
      while (k < s.size() && !std::isspace(static_cast<unsigned char>(s[k]))) ++k;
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

}  // namespace

ParticleFile read_particle_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("particle file '{}': cannot open it for reading", path));
  ParticleFile file;
  file.path = path;
  std::string text;
  int line_no = 0;
  size_t columns = 0;  // fixed by the header or the first data line
  bool seen_first = false;
  auto fail = [&](const std::string& what) -> Error { return Error(fmt::format("particle file '{}', line {}: {}", path, line_no, what)); };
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
      // header line
      seen_first = true;
      if (fields.size() != 4 && fields.size() != 5)
        throw fail(fmt::format("header has {} columns; expected x, y, z, radius[, material]", fields.size()));
      for (size_t c = 0; c < fields.size(); ++c) {
        const std::string name = lower(fields[c]);
        const bool ok = name == column_names[c] || (c == 3 && name == "r");
        if (!ok) throw fail(fmt::format("header column {} is '{}'; expected '{}' (columns x, y, z, radius[, material])", c + 1, fields[c], column_names[c]));
      }
      columns = fields.size();
      continue;
    }
    seen_first = true;
    if (columns == 0) {
      if (fields.size() != 4 && fields.size() != 5)
        throw fail(fmt::format("{} columns; expected 4 or 5 (x, y, z, radius[, material])", fields.size()));
      columns = fields.size();
    } else if (fields.size() != columns) {
      throw fail(fmt::format("{} columns; expected {} like the {} (x, y, z, radius{})", fields.size(), columns,
                             file.size() ? "lines before" : "header", columns == 5 ? ", material" : ""));
    }
    double v[4];
    for (size_t c = 0; c < 4; ++c) {
      if (!parse_number(fields[c], v[c]))
        throw fail(fmt::format("column {} ({}): '{}' is not a finite number", c + 1, column_names[c], fields[c]));
    }
    if (!(v[3] > 0.0)) throw fail(fmt::format("radius {} m must be > 0", fields[3]));
    file.position.emplace_back(v[0], v[1], v[2]);
    file.radius.push_back(v[3]);
    file.line.push_back(line_no);
    if (columns == 5) {
      if (fields[4].empty()) throw fail("column 5 (material) is empty");
      file.material.emplace_back(fields[4]);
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

#include "scene/scene_groups.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <set>
#include <unordered_map>

#include "pack/packing.h"
#include "core/groups.h"

namespace porescale {
namespace {

const porelab::Dimension kTorque{{2, 1, -2, 0}};  // N m
const char* const kAxis[3] = {"x", "y", "z"};

// One [[group]] as read, before it is applied.
struct GroupSpec {
  const porelab::TomlTable* table = nullptr;
  std::string name;
  std::vector<uint32_t> members;  // particle indices, ascending
  std::optional<Vec3> velocity, angular_velocity, force, torque;
  uint8_t clamp = 0;                            // dof::kFix* bits
  std::optional<double> prescribed[3];          // m/s per component
  std::string selection_key;
};

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::vector<uint32_t> select_region(const porelab::TomlTable& t, const ParticleStore& P) {
  const porelab::TomlTable r = t.table("region");
  const std::string type = r.string("type");
  std::vector<uint32_t> out;
  if (type == "sphere") {
    const Vec3 centre = r.vector("centre", porelab::dim::length);
    const double radius = r.quantity("radius", porelab::dim::length);
    r.require(radius > 0, "radius", "must be > 0");
    r.finish();
    for (size_t p = 0; p < P.size(); ++p)
      if ((P.position[p] - centre).squaredNorm() <= radius * radius) out.push_back(static_cast<uint32_t>(p));
    return out;
  }
  Region region;
  if (type == "box") {
    BoxRegion b;
    b.lo = r.vector("min", porelab::dim::length);
    b.hi = r.vector("max", porelab::dim::length);
    r.require((b.hi - b.lo).minCoeff() >= 0, "max", "no component may be below the one of 'min'");
    region = b;
  } else if (type == "cylinder") {
    CylinderRegion c;
    c.base = r.vector("base", porelab::dim::length);
    c.radius = r.quantity("radius", porelab::dim::length);
    r.require(c.radius > 0, "radius", "must be > 0");
    c.height = r.quantity("height", porelab::dim::length);
    r.require(c.height > 0, "height", "must be > 0");
    region = c;
  } else {
    r.fail("type", "must be \"box\", \"sphere\" or \"cylinder\"");
  }
  r.finish();
  for (size_t p = 0; p < P.size(); ++p)
    if (region_contains(region, P.position[p])) out.push_back(static_cast<uint32_t>(p));
  return out;
}

std::vector<uint32_t> select_ids(const porelab::TomlTable& t, const ParticleStore& P) {
  const std::vector<double> ids = t.quantities("ids", porelab::dim::none);
  t.require(ids.size() == 2, "ids", "expected [first, last] (particle ids, inclusive)");
  for (double v : ids) t.require(v >= 0 && v == std::floor(v) && v < 9e15, "ids", "expected non-negative integers");
  t.require(ids[0] <= ids[1], "ids", "first must not exceed last");
  const auto first = static_cast<int64_t>(ids[0]), last = static_cast<int64_t>(ids[1]);
  std::vector<uint32_t> out;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.id[p] >= first && P.id[p] <= last) out.push_back(static_cast<uint32_t>(p));
  return out;
}

std::vector<uint32_t> select_file_group(const porelab::TomlTable& t, const ParticleStore& P, const ParticleFileLabels& file) {
  const std::string label = t.string("file_group");
  if (file.file.empty()) t.fail("file_group", "needs [particles] source = \"file\" with a group column");
  if (!file.has_group_column) t.fail("file_group", fmt::format("the particle file '{}' has no group column", file.file));
  std::unordered_map<int64_t, uint32_t> index;
  for (size_t p = 0; p < P.size(); ++p) index.emplace(P.id[p], static_cast<uint32_t>(p));
  std::vector<uint32_t> out;
  std::set<std::string> known;
  for (size_t k = 0; k < file.id.size(); ++k) {
    known.insert(file.group[k]);
    if (file.group[k] != label) continue;
    const auto it = index.find(file.id[k]);
    if (it != index.end()) out.push_back(it->second);
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) {
    std::string list;
    for (const auto& g : known) list += (list.empty() ? "" : ", ") + g;
    t.fail("file_group", fmt::format("no particle of '{}' has this group (its groups: {})", file.file, list.empty() ? "(none)" : list));
  }
  return out;
}

GroupSpec read_group(const porelab::TomlTable& t, const ParticleStore& P, const ParticleFileLabels& file) {
  GroupSpec g;
  g.table = &t;
  g.name = t.string("name");
  t.require(valid_name(g.name), "name", "letters, digits, '_' and '-' only (it names series columns)");
  const char* const selections[] = {"region", "ids", "file_group", "all"};
  int given = 0;
  for (const char* k : selections)
    if (t.has(k)) {
      ++given;
      g.selection_key = k;
    }
  if (given != 1) t.fail(given ? g.selection_key : "region", "give exactly one selection: region, ids, file_group or all = true");
  if (g.selection_key == "region") {
    g.members = select_region(t, P);
  } else if (g.selection_key == "ids") {
    g.members = select_ids(t, P);
  } else if (g.selection_key == "file_group") {
    g.members = select_file_group(t, P, file);
  } else {
    t.require(t.boolean("all", false), "all", "must be true (or absent, with another selection)");
    for (size_t p = 0; p < P.size(); ++p) g.members.push_back(static_cast<uint32_t>(p));
  }
  if (g.members.empty()) t.fail(g.selection_key, fmt::format("selects no particle (of {})", P.size()));

  if (t.has("velocity")) g.velocity = t.vector("velocity", porelab::dim::velocity);
  if (t.has("angular_velocity")) g.angular_velocity = t.vector("angular_velocity", porelab::dim::rate);
  if (t.has("force")) g.force = t.vector("force", porelab::dim::force);
  if (t.has("torque")) g.torque = t.vector("torque", kTorque);
  if (t.has("fixed")) {
    std::string why;
    if (!parse_fixed_code(t.string("fixed"), g.clamp, why)) t.fail("fixed", why);
  }
  if (t.has("prescribed_velocity")) {
    if (t.is_table("prescribed_velocity")) {
      const auto sub = t.optional_table("prescribed_velocity");
      for (int c = 0; c < 3; ++c)
        if (sub->has(kAxis[c])) g.prescribed[c] = sub->quantity(kAxis[c], porelab::dim::velocity);
      sub->finish();
      if (!(g.prescribed[0] || g.prescribed[1] || g.prescribed[2]))
        t.fail("prescribed_velocity", "name at least one component: { x = ..., y = ..., z = ... }");
    } else {
      const Vec3 v = t.vector("prescribed_velocity", porelab::dim::velocity);
      for (int c = 0; c < 3; ++c) g.prescribed[c] = v[c];
    }
  }
  for (int c = 0; c < 3; ++c)
    if (g.prescribed[c] && (g.clamp & dof::kFixTranslation[c]))
      t.fail("prescribed_velocity", fmt::format("component {} is also clamped by 'fixed' = \"{}\": a component is either clamped or "
                                                "prescribed", kAxis[c], fixed_code(g.clamp)));
  if (g.velocity)
    for (int c = 0; c < 3; ++c)
      if ((*g.velocity)[c] != 0.0 && ((g.clamp & dof::kFixTranslation[c]) || g.prescribed[c]))
        t.fail("velocity", fmt::format("component {} is {} by this group: its initial velocity would be lost", kAxis[c],
                                       g.prescribed[c] ? "prescribed" : "clamped"));
  if (g.angular_velocity && g.angular_velocity->squaredNorm() > 0 && (g.clamp & dof::kFixRotation))
    t.fail("angular_velocity", "the rotation is clamped by this group ('fixed' has r)");
  t.finish();
  return g;
}

}  // namespace

void read_group_sections(const std::vector<porelab::TomlTable>& tables, Simulation& sim, const ParticleFileLabels& file) {
  if (tables.empty()) return;
  ParticleStore& P = sim.particles();
  std::vector<GroupSpec> specs;
  specs.reserve(tables.size());
  std::set<std::string> names;
  for (const porelab::TomlTable& t : tables) {
    specs.push_back(read_group(t, P, file));
    if (!names.insert(specs.back().name).second) t.fail("name", "another [[group]] has this name");
  }
  ParticleGroups& groups = sim.groups();
  P.enable_groups();
  bool loads = false;
  for (const GroupSpec& g : specs) loads = loads || g.force || g.torque;
  if (loads) P.enable_external_loads();

  // initial velocities, in group order
  for (const GroupSpec& g : specs)
    for (uint32_t p : g.members) {
      if (g.velocity) P.velocity[p] = *g.velocity;
      if (g.angular_velocity) P.angular_velocity[p] = *g.angular_velocity;
    }
  // clamps and prescribed velocities; who set each bit, for the conflict messages
  std::vector<int> owner(P.size() * 7, -1);  // per particle and bit (x, y, z, r, px, py, pz): the group, or -2 for the file
  for (size_t p = 0; p < P.size(); ++p)
    for (int b = 0; b < 7; ++b)
      if (P.fixed[p] & (1u << b)) owner[7 * p + b] = -2;
  const auto who = [&](int o) { return o == -2 ? std::string("the particle file's 'fixed' column") : fmt::format("[[group]] '{}'", specs[o].name); };
  for (size_t k = 0; k < specs.size(); ++k) {
    const GroupSpec& g = specs[k];
    const int bit = groups.add(g.name);
    const porelab::TomlTable& t = *g.table;
    for (uint32_t p : g.members) {
      P.group_bits[p] |= uint32_t{1} << bit;
      for (int c = 0; c < 3; ++c) {
        if ((g.clamp & dof::kFixTranslation[c]) && (P.fixed[p] & dof::kPrescribed[c]))
          t.fail("fixed", fmt::format("particle {}: component {} already has a prescribed velocity from {}", P.id[p], kAxis[c],
                                      who(owner[7 * p + 4 + c])));
        if (g.prescribed[c]) {
          if (P.fixed[p] & dof::kFixTranslation[c])
            t.fail("prescribed_velocity", fmt::format("particle {}: component {} is clamped by {}", P.id[p], kAxis[c], who(owner[7 * p + c])));
          if ((P.fixed[p] & dof::kPrescribed[c]) && P.velocity[p][c] != *g.prescribed[c])
            t.fail("prescribed_velocity", fmt::format("particle {}: component {} already has a different prescribed velocity from {}",
                                                      P.id[p], kAxis[c], who(owner[7 * p + 4 + c])));
          P.fixed[p] |= dof::kPrescribed[c];
          P.velocity[p][c] = *g.prescribed[c];
          owner[7 * p + 4 + c] = static_cast<int>(k);
        }
      }
      for (int b = 0; b < 4; ++b)
        if (g.clamp & (1u << b)) {
          if (!(P.fixed[p] & (1u << b))) owner[7 * p + b] = static_cast<int>(k);
          P.fixed[p] |= static_cast<uint8_t>(1u << b);
        }
      if (g.force) P.external_force[p] += *g.force;
      if (g.torque) P.external_torque[p] += *g.torque;
    }
  }
  P.zero_clamped_velocities();
}

}  // namespace porescale

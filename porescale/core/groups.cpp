#include "core/groups.h"

#include <fmt/format.h>

#include "core/particles.h"

namespace porescale {

bool parse_fixed_code(std::string_view code, uint8_t& mask, std::string& why) {
  mask = 0;
  if (code == "-") return true;
  if (code.empty()) {
    why = "an empty clamp code (use letters x, y, z, r, or \"-\" for none)";
    return false;
  }
  for (const char c : code) {
    uint8_t bit = 0;
    switch (c) {
      case 'x': case 'X': bit = dof::kFixX; break;
      case 'y': case 'Y': bit = dof::kFixY; break;
      case 'z': case 'Z': bit = dof::kFixZ; break;
      case 'r': case 'R': bit = dof::kFixRotation; break;
      default:
        why = fmt::format("'{}' is not a clamp code: letters x, y, z (translation) and r (rotation), or \"-\" for none", code);
        return false;
    }
    if (mask & bit) {
      why = fmt::format("clamp code '{}' names '{}' twice", code, c);
      return false;
    }
    mask |= bit;
  }
  return true;
}

std::string fixed_code(uint8_t mask) {
  std::string s;
  if (mask & dof::kFixX) s += 'x';
  if (mask & dof::kFixY) s += 'y';
  if (mask & dof::kFixZ) s += 'z';
  if (mask & dof::kFixRotation) s += 'r';
  return s.empty() ? "-" : s;
}

int ParticleGroups::add(const std::string& name) {
  if (find(name) >= 0) throw Error(fmt::format("group '{}' is defined twice", name));
  if (static_cast<int>(names_.size()) >= kMaxGroups) throw Error(fmt::format("group '{}': at most {} groups", name, kMaxGroups));
  names_.push_back(name);
  return static_cast<int>(names_.size()) - 1;
}

int ParticleGroups::find(const std::string& name) const {
  for (size_t k = 0; k < names_.size(); ++k)
    if (names_[k] == name) return static_cast<int>(k);
  return -1;
}

std::vector<GroupState> ParticleGroups::measure(const ParticleStore& P) const {
  std::vector<GroupState> out(names_.size());
  if (P.group_bits.size() != P.size()) return out;
  const bool forces = P.interaction_force.size() == P.size(), moved = P.initial_position.size() == P.size();
  for (size_t p = 0; p < P.size(); ++p) {
    const uint32_t bits = P.group_bits[p];
    if (!bits) continue;
    for (size_t k = 0; k < names_.size(); ++k) {
      if (!(bits & (uint32_t{1} << k))) continue;
      GroupState& g = out[k];
      ++g.particles;
      if (forces) g.force += P.interaction_force[p];
      if (moved) g.displacement += P.position[p] - P.initial_position[p];
    }
  }
  for (GroupState& g : out)
    if (g.particles > 0) g.displacement /= static_cast<double>(g.particles);
  return out;
}

}  // namespace porescale

#include "lab/lab_test.h"
#include "porelab/toml_reader.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

namespace porescale {

LabTestRegistry& LabTestRegistry::instance() {
  static LabTestRegistry registry;
  return registry;
}

std::unique_ptr<LabTest> LabTestRegistry::create(const std::string& kind) const {
  auto it = factories_.find(kind);
  if (it == factories_.end()) throw Error(fmt::format("unknown lab test '{}' (known: {})", kind, fmt::join(kinds(), ", ")));
  return it->second();
}

std::vector<std::string> LabTestRegistry::kinds() const {
  std::vector<std::string> k;
  for (const auto& [name, f] : factories_) k.push_back(name);
  return k;
}

namespace lab {

double kinetic_ratio(const Simulation& sim) {
  const double kinetic = sim.translational_energy() + sim.rotational_energy();
  const double stored = sim.elastic_energy() + sim.bond_energy();
  return stored > 0.0 ? kinetic / stored : (kinetic > 0.0 ? INFINITY : 0.0);
}

nlohmann::json to_json(const StageStats& s) {
  nlohmann::json j;
  j["name"] = s.name;
  j["first_step"] = s.first_step;
  j["steps"] = s.steps;
  j["max_kinetic_ratio"] = s.max_kinetic_ratio;
  j["end"] = s.end;
  return j;
}

StageStats stage_from_json(const nlohmann::json& j) {
  StageStats s;
  s.name = j.at("name").get<std::string>();
  s.first_step = j.at("first_step").get<long>();
  s.steps = j.at("steps").get<long>();
  s.max_kinetic_ratio = j.at("max_kinetic_ratio").get<double>();
  s.end = j.at("end");
  return s;
}

CellMaterials cell_materials(const porelab::TomlTable& t, Simulation& sim) {
  const auto named = [&](const char* key) {
    const int m = sim.materials().find(t.string(key));
    if (m < 0) t.fail(key, "no [[material]] of this name");
    return m;
  };
  int base = -1;
  if (t.has("wall_material")) {
    base = named("wall_material");
  } else if (!t.has("platen_material") || !t.has("lateral_material")) {
    base = sim.materials().find("lab_wall");
    if (base < 0) {
      Material m = sim.materials().all().front();
      m.name = "lab_wall";
      m.friction = 0.0;
      base = sim.materials().add(m);
    }
  }
  CellMaterials c;
  c.platen = t.has("platen_material") ? named("platen_material") : base;
  c.lateral = t.has("lateral_material") ? named("lateral_material") : base;
  return c;
}

EquilibriumCriterion read_equilibrium(const porelab::TomlTable& t) {
  EquilibriumCriterion c;
  c.stress_tolerance = t.quantity("equilibrium_stress_tolerance", porelab::dim::none, c.stress_tolerance);
  t.require(c.stress_tolerance > 0 && c.stress_tolerance < 1, "equilibrium_stress_tolerance", "must be in (0, 1) (relative)");
  c.kinetic_tolerance = t.quantity("equilibrium_kinetic_ratio", porelab::dim::none, c.kinetic_tolerance);
  t.require(c.kinetic_tolerance > 0, "equilibrium_kinetic_ratio", "must be > 0 (kinetic / stored elastic energy)");
  c.max_steps = t.integer("equilibrium_max_steps", c.max_steps);
  t.require(c.max_steps > 0, "equilibrium_max_steps", "must be > 0");
  return c;
}

nlohmann::json Equilibrium::end() const {
  return {{"criterion", fmt::format("stress within {:g} of target and kinetic/elastic energy below {:g} for {} checks {} steps apart",
                                    criterion.stress_tolerance, criterion.kinetic_tolerance, criterion.hold, criterion.check_every)},
          {"stress_deviation", last_deviation},
          {"kinetic_ratio", last_kinetic}};
}

}  // namespace lab
}  // namespace porescale

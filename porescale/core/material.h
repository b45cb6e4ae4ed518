// Material (species) parameters, kept apart from per-contact state (tangential history lives with
// the contact).  Units: density kg/m^3, youngs Pa, poisson -, friction -, restitution -.
// Which fields a contact law reads is stated in its header; validation happens where materials are
// read from a scene (scene/scene.cpp), so a Material here is already checked.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/types.h"

namespace porescale {

// A dimensionless material coefficient that a contact sub-model adds to the scene's [[material]]
// (e.g. a rolling-resistance coefficient, contact/rolling.h): key, default, allowed range [lo, hi]
// and meaning.  The scene reader reads the keys of the scene's contact law (ContactLaw::
// material_keys) into Material::model.
struct MaterialKey {
  std::string key;
  double fallback = 0.0, lo = 0.0, hi = 0.0;
  std::string meaning;
};

struct Material {
  std::string name;
  double density = 2650.0;     // kg/m^3
  double youngs = 7e9;         // Pa; Hertz: particle modulus E; linear: contact modulus E_c (Eq. 2.50)
  double poisson = 0.25;       // -, in [0, 0.5)
  double friction = 0.5;       // Coulomb coefficient mu, Eq. 2.52
  double restitution = 0.5;    // normal coefficient of restitution e in (0, 1]
  double stiffness_ratio = 1.0;  // linear law: k_T / k_N
  std::map<std::string, double> model;  // sub-model coefficients by MaterialKey::key

  // A sub-model's coefficient; throws Error naming the material and the key when it was not read.
  double coefficient(const std::string& key) const {
    const auto it = model.find(key);
    if (it == model.end()) throw Error("material '" + name + "' has no coefficient '" + key + "' (the contact law reads it)");
    return it->second;
  }
};

class MaterialTable {
 public:
  int add(Material m) {
    materials_.push_back(std::move(m));
    return static_cast<int>(materials_.size()) - 1;
  }
  const Material& operator[](int i) const { return materials_.at(static_cast<size_t>(i)); }
  int size() const { return static_cast<int>(materials_.size()); }
  int find(const std::string& name) const {
    for (size_t i = 0; i < materials_.size(); ++i)
      if (materials_[i].name == name) return static_cast<int>(i);
    return -1;
  }
  const std::vector<Material>& all() const { return materials_; }

 private:
  std::vector<Material> materials_;
};

}  // namespace porescale

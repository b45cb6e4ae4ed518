// Material (species) parameters, kept apart from per-contact state (tangential history lives with
// the contact).  Units: density kg/m^3, youngs Pa, poisson -, friction -, restitution -.
// Which fields a contact law reads is stated in its header; validation happens where materials are
// read from a scene (scene/scene.cpp), so a Material here is already checked.
#pragma once
#include <string>
#include <vector>

#include "core/types.h"

namespace porescale {

struct Material {
  std::string name;
  double density = 2650.0;     // kg/m^3
  double youngs = 7e9;         // Pa; Hertz: particle modulus E; linear: contact modulus E_c (Eq. 2.50)
  double poisson = 0.25;       // -, in [0, 0.5)
  double friction = 0.5;       // Coulomb coefficient mu, Eq. 2.52
  double restitution = 0.5;    // normal coefficient of restitution e in (0, 1]
  double stiffness_ratio = 1.0;  // linear law: k_T / k_N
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

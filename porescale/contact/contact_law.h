// Contact laws as registered models.  A law is a stateless kernel struct (linear.h,
// hertz_mindlin.h) wrapped by ContactLawImpl<Kernel>, which owns the per-material-pair parameter
// table and runs the pair pass with the kernel inlined.  A scene names a law by its keyword
// (`[contact] law = "hertz_mindlin"`); adding a law means one header + one .cpp with a registrar.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact.h"
#include "core/material.h"
#include "core/particles.h"

namespace porescale {

struct PairList;

// The stiffest-contact time scale the automatic step is taken from.
struct TimeScale {
  double time = 0.0;   // s; dt = safety * time
  std::string limit;   // what set it, for the summary ("Rayleigh time of R = 0.97 mm, material 'glass'")
};

class ContactLaw {
 public:
  virtual ~ContactLaw() = default;
  virtual const char* name() const = 0;
  virtual void set_materials(const MaterialTable& materials) = 0;

  // One contact (particle-wall, tests): force on i, history updated with the step dt.
  virtual void contact(int mat_i, int mat_j, const ContactInput& c, Vec3& history, double dt,
                       ContactOutput& out) const = 0;
  // Stored elastic energy of one contact, J.
  virtual double energy(int mat_i, int mat_j, double overlap, double r_eff, double r_sum,
                        const Vec3& history) const = 0;

  // Particle-particle pass.  With force == nullptr (threaded): every listed pair's force and
  // torques are written to the pair arrays and gathered per particle afterwards, so threads never
  // write the same particle.  Otherwise (one thread) they are added straight to force/torque
  // (zeroed by the caller) as +F on i and -F on j, in pair order: for each particle that is the
  // same sequence of additions as the gather's, so both paths give bit-identical sums.
  // Returns the largest overlap / smaller radius.
  virtual double pair_pass(const ParticleStore& p, PairList& pairs, double dt, Vec3* force, Vec3* torque) const = 0;

  // Characteristic time of the stiffest contact the scene can produce (translational and
  // rotational), for overlaps up to max_overlap_fraction * R.
  virtual TimeScale time_scale(const ParticleStore& p, const MaterialTable& materials,
                               const std::vector<int>& wall_materials, double max_overlap_fraction) const = 0;
};

class ContactLawRegistry {
 public:
  using Factory = std::function<std::unique_ptr<ContactLaw>()>;
  static ContactLawRegistry& instance();
  void add(const std::string& name, Factory f) { factories_[name] = std::move(f); }
  // Throws Error naming the known laws when `name` is not registered.
  std::unique_ptr<ContactLaw> create(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, Factory> factories_;
};

}  // namespace porescale

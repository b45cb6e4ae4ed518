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
  // Mixes the parameters of every material pair; call after set_limit_damping.
  virtual void set_materials(const MaterialTable& materials) = 0;
  // The [[material]] coefficients its sub-models read (Material::model), beyond the common ones.
  virtual std::vector<MaterialKey> material_keys() const = 0;
  // Whether each contact keeps a rolling spring beside its tangential one (a rolling model with
  // history, contact/rolling.h): the pair list's and the walls' `rolling` slots.
  virtual bool rolling_history() const = 0;
  // Normal force floor.  false (default, as LIGGGHTS and LAMMPS): F_N = k delta - d v_n may turn
  // attractive just before separation (the dashpot pulling), which keeps the restitution exactly e;
  // true (LAMMPS `limit_damping`, LIGGGHTS `limitForce on`): F_N >= 0, so friction in a sliding
  // impact gives J_t = mu J_n, and the restitution comes out above e.
  void set_limit_damping(bool on) { limit_damping_ = on; }
  bool limit_damping() const { return limit_damping_; }

  // One contact (particle-wall, tests): force on i, history updated with the step dt.
  virtual void contact(int mat_i, int mat_j, const ContactInput& c, Vec3& history, double dt,
                       ContactOutput& out) const = 0;
  // Stored elastic energy of one contact, J (rolling: its rolling spring, zero without one).
  virtual double energy(int mat_i, int mat_j, double overlap, double r_eff, double r_sum,
                        const Vec3& history, const Vec3& rolling) const = 0;

  // Particle-particle pass; force/torque are zeroed by the caller.  Each touching pair adds +F to
  // i and -F to j (and its torques) in pair order.  One thread: straight into force/torque.
  // Threaded: each thread scatters the pairs of the particles it owns (pairs.owner_start) into its
  // own particles; the results of pairs that touch a boundary particle (pairs.boundary) also go to
  // the pair arrays, from which the caller gathers those particles in the same order.  For each particle that is
  // the same sequence of additions on every path, so the sums are bit-identical.
  // Returns the largest overlap / smaller radius.
  virtual double pair_pass(const ParticleStore& p, PairList& pairs, double dt, Vec3* force, Vec3* torque, int threads) const = 0;
  // The threaded pass in pieces, for a step that runs it inside its own parallel region:
  // prepare_pairs (serial: the threads' split, scratch), then pair_share(t) on each thread t of
  // nthreads (> 1).  Same results as pair_pass.
  virtual void prepare_pairs(const ParticleStore& p, PairList& pairs, int nthreads) const = 0;
  virtual double pair_share(const ParticleStore& p, PairList& pairs, double dt, Vec3* force, Vec3* torque, size_t thread) const = 0;

  // Particle-wall contacts of the candidates [c0, c1) of one wall (material wall_material), from
  // the batch's geometry; each candidate's spring history is history[particle] and its rolling
  // spring rolling[particle] (read only when rolling_history(); both zeroed when it does not touch).  The same arithmetic as contact() with the wall as a body of infinite mass
  // and radius (r_eff = R, r_sum = 2 R, m_eff = m).  Returns the largest overlap / radius.
  virtual double wall_pass(const ParticleStore& p, int wall_material, const WallBatch& b, size_t c0, size_t c1, Vec3* history,
                           Vec3* rolling, double dt) const = 0;

  // Characteristic time of the stiffest contact the scene can produce (translational and
  // rotational), for overlaps up to max_overlap_fraction * R.
  virtual TimeScale time_scale(const ParticleStore& p, const MaterialTable& materials,
                               const std::vector<int>& wall_materials, double max_overlap_fraction) const = 0;

 protected:
  bool limit_damping_ = false;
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

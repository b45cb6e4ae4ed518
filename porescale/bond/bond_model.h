// Bonds of the bonded-particle model (bond_law.h for the equations, units and limits): a
// structure-of-arrays store, the bond pass, breakage records and cementation.
//
// Pass (Simulation::compute_forces): every intact bond's force and torques go to per-bond arrays
// (OpenMP over bonds, no atomics); the engine's per-particle gather then adds them through a CSR
// list (bonds of particle p in bond order), so results do not depend on the thread count.  A bond
// whose stress exceeds its strength in a pass carries nothing in that pass and is removed by
// commit_breaks, which records it once (time, midpoint, particle ids, mode, stresses); its
// particles then interact through the contact law only.  Bonds and contacts act in parallel.
//
// Time step: omega2_bound is a Gershgorin bound on the largest eigenfrequency^2 (rad^2/s^2) of
// the bonded network (translational and rotational rows, axial, shear, twist and bending
// stiffness, damping reduction as the contact laws), added to the contact law's.
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bond/bond_law.h"
#include "core/load_balance.h"
#include "core/particles.h"

namespace porescale {

struct BondBreak {
  double time = 0;          // s
  Vec3 midpoint;            // m
  int64_t id_i = 0, id_j = 0;
  BreakMode mode = BreakMode::intact;
  double sigma = 0, tau = 0;  // Pa, at break
};

// Per-bond material values after scatter (the property set, strengths drawn per bond).
struct BondValues {
  double youngs = 0, shear_modulus = 0, lambda = 0, tensile_strength = 0, shear_strength = 0, damping = 0;
  int32_t set = 0;                 // property set index (scene order), for reports and lambda schedules
  double bending_contribution = 1, twist_contribution = 1;  // beta_b, beta_t of the strength check (bond/bond_law.h)
};

class BondModel {
 public:
  // --- store (structure of arrays; index b), read-only from outside: bonds change through add,
  // cement, set_lambda, restore, the pass and commit_breaks, reorder, remove_particles and
  // reindex, which keep the derived constants, the ids and the per-particle layout in step ---
  const std::vector<uint32_t>& i() const { return s_.i; }  // particle indices
  const std::vector<uint32_t>& j() const { return s_.j; }
  const std::vector<int64_t>& id_i() const { return s_.id_i; }  // stable particle ids
  const std::vector<int64_t>& id_j() const { return s_.id_j; }
  const std::vector<Vec3>& arm_i() const { return s_.arm_i; }  // BondReference, body frames, m
  const std::vector<Vec3>& arm_j() const { return s_.arm_j; }
  const std::vector<Quat>& q_ref() const { return s_.q_ref; }
  const std::vector<double>& length() const { return s_.length; }  // L0, m
  const std::vector<BondValues>& values() const { return s_.values; }
  const std::vector<BondConstants>& constants() const { return constants_; }  // derived from values, length, radii, masses
  // pass outputs (per bond): force on j, torques on i and j, stresses, broken in this pass (0 or 1)
  const std::vector<Vec3>& force_j() const { return force_j_; }
  const std::vector<Vec3>& torque_i() const { return torque_i_; }
  const std::vector<Vec3>& torque_j() const { return torque_j_; }
  const std::vector<double>& sigma() const { return sigma_; }
  const std::vector<double>& tau() const { return tau_; }
  const std::vector<uint8_t>& broken() const { return broken_; }

  // A whole store (a checkpoint): every array of one length, indices below p.size(), ids those of
  // the indexed particles; the constants and the layout are derived here.  Throws Error naming
  // `where` and the bond otherwise.
  struct Arrays {
    std::vector<uint32_t> i, j;
    std::vector<int64_t> id_i, id_j;
    std::vector<Vec3> arm_i, arm_j;
    std::vector<Quat> q_ref;
    std::vector<double> length;
    std::vector<BondValues> values;
  };
  void restore(Arrays a, const ParticleStore& p, const std::string& where);

  size_t size() const { return s_.i.size(); }
  bool empty() const { return s_.i.empty(); }

  // Bonds particles a and b of `p` in their current state.
  void add(const ParticleStore& p, uint32_t a, uint32_t b, const BondValues& v);
  // Bonds every pair whose surface gap is below gap_tolerance + gap_fraction x the smaller radius
  // (m; overlapping pairs included) and that is not bonded yet, in (first, second) index order;
  // `values_for` gives each new bond's material.  Returns the number made.
  // `allow` (optional) restricts which pairs may bond (e.g. only within one agglomerate).
  size_t cement(const ParticleStore& p, double gap_tolerance, double gap_fraction,
                const std::function<BondValues(uint32_t a, uint32_t b)>& values_for,
                const std::function<bool(uint32_t a, uint32_t b)>& allow = {});
  size_t cement(const ParticleStore& p, double gap_tolerance, const std::function<BondValues(uint32_t a, uint32_t b)>& values_for) {
    return cement(p, gap_tolerance, 0.0, values_for);
  }

  // What the scene's cementation did (scene/scene_bonds.cpp); time NaN: not yet.  Checkpointed.
  struct CementationReport {
    double time = NAN;           // s
    long bonds_made = 0, particles = 0;  // at cementation
    long removed_particles = 0, removed_bonds = 0;
    double lambda_mean = NAN;    // mean lambda of the bonds made
    double bulk_volume = NAN;    // m^3, the scene's sample volume for porosities (NaN: bounding box)
  } report;
  double lambda_mean() const;    // of the intact bonds (NaN without bonds)
  // Bond b's lambda (seed Eq. 2.56), its constants re-derived (bond/dissolution.h).
  void set_lambda(const ParticleStore& p, size_t b, double lambda) {
    s_.values[b].lambda = lambda;
    update_constants(p, b);
  }

  // Per-bond forces of the intact bonds; marks (and zeroes) bonds over their strength.
  void pass(const ParticleStore& p, int threads = 1);
  // The same pass in pieces, for a caller's own parallel region (Simulation's fused step):
  // begin_pass (serial), pass_share(p, t) on each thread t of `threads` (true: some bond of the
  // share needs the exact redo), then, once every share is done, finish_pass (serial).
  void begin_pass(int threads);
  bool pass_share(const ParticleStore& p, size_t thread);
  void finish_pass(const ParticleStore& p, bool redo);
  // Adds the bond forces on particle p (after pass), in bond order.
  void gather(size_t p, Vec3& force, Vec3& torque) const {
    for (uint32_t e = start_[p]; e < start_[p + 1]; ++e) {
      const uint32_t k = entry_[e] >> 1;
      if (entry_[e] & 1u) {
        force += force_j_[k];
        torque += torque_j_[k];
      } else {
        force -= force_j_[k];
        torque += torque_i_[k];
      }
    }
  }
  // Records and removes the bonds the last pass broke; returns how many.
  size_t commit_breaks(const ParticleStore& p, double time);

  // Particles were re-sorted: new index k holds old particle order[k]; the bonds are re-sorted
  // by their particles' new indices.
  void reorder(const std::vector<uint32_t>& order);
  // Particles flagged in `removed` are about to be erased (ParticleStore::remove_if): their bonds
  // go (not recorded as breaks) and the other indices shift.  Returns the bonds deleted.
  size_t remove_particles(const std::vector<uint8_t>& removed);
  // Re-derives indices from the stable ids (after a restore of the particle arrays); throws
  // Error when a bonded id is missing.
  void reindex(const ParticleStore& p);
  // (Re)builds the per-particle CSR for n particles.
  void build_layout(size_t n);

  double energy(const ParticleStore& p) const;
  // Gershgorin bound, rad^2/s^2, over the present bonds; `what` names the particle that sets it.
  double omega2_bound(const ParticleStore& p, std::string& what) const;

  // Breakage record and counts.
  const std::vector<BondBreak>& breaks() const { return breaks_; }
  std::vector<BondBreak>& breaks() { return breaks_; }
  long broken_count(BreakMode m) const;
  long made() const { return made_; }  // bonds ever made
  void set_made(long m) { made_ = m; }
  // Bonds per particle (intact bonds x 2 / particles).
  double bonds_per_particle(size_t particles) const { return particles ? 2.0 * static_cast<double>(size()) / static_cast<double>(particles) : 0.0; }

 private:
  // Re-derives the constants of every bond / of bond b from its values, length and particles.
  void update_constants(const ParticleStore& p);
  void update_constants(const ParticleStore& p, size_t b);
  void erase_flagged(const std::vector<uint8_t>& drop);
  // Keeps bonds from[0], from[1], ... in that order (every per-bond array; pass outputs cleared).
  void select(const std::vector<uint32_t>& from);
  bool pass_range(const ParticleStore& p, size_t b0, size_t b1);  // bonds [b0, b1); true: a redo is due
  Arrays s_;  // the store
  std::vector<BondConstants> constants_;
  std::vector<Vec3> force_j_, torque_i_, torque_j_;
  std::vector<double> sigma_, tau_;
  std::vector<uint8_t> broken_;
  std::vector<uint8_t> exact_due_;  // pass scratch: bonds turned beyond the kernel's series, redone exactly
  LoadBalance load_;  // threads' ranges of the pass (performance only)
  bool damped_ = false;  // some bond has damping constants (set by update_constants; erasing bonds keeps it)
  std::vector<uint32_t> start_, entry_;
  std::vector<BondBreak> breaks_;
  long made_ = 0;
};

// One bond's rows of the Gershgorin bound for particle p (mass m_p, inertia I_p, arm a_p) bonded
// to q: returns max(translational row, rotational row), rad^2/s^2, before the damping factor.
double bond_gershgorin_row(const BondConstants& c, double m_p, double inertia_p, double arm_p, double m_q, double inertia_q,
                           double arm_q);
// Damping reduction of the stable step for damping ratio D: omega2 / (sqrt(1 + D^2) - D)^2.
inline double damped_omega2(double omega2, double damping) {
  const double f = std::sqrt(1.0 + damping * damping) - damping;
  return omega2 / (f * f);
}

}  // namespace porescale

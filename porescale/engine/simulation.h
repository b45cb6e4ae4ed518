// The DEM engine: Newton-Euler dynamics of spheres (seed Eq. 2.47) with velocity-Verlet
// integration, contacts through a registered contact law, optional walls, gravity and Cundall
// local damping.  Only what was added is stepped: no walls, no wall loop; no gravity, none applied.
//
// Step (velocity Verlet, LAMMPS/LIGGGHTS nve/sphere order):
//   walls advance (servo from the last step's wall forces)
//   v += dt/2 F/m,  w += dt/2 T/I,  x += dt v,  q = exp(w dt/2) q   (kick, drift, rotate)
//   neighbour list rebuilt if needed
//   forces: pair pass, bonds, then per particle its walls, gravity, local damping (the gather)
//   v += dt/2 F/m,  w += dt/2 T/I
// Contact forces use the half-step velocities (as LIGGGHTS).  Each particle's forces are summed
// in a fixed order (its pairs in pair order, bonds, walls in wall order), so serial and threaded
// runs agree bit for bit.
// Threads: each owns a contiguous, cell-sorted range of particles and the pairs of its particles
// (PairList::owner_start).  A step that cannot need a rebuild (the travel bound below half the
// skin) runs as one parallel region (fused_step) with point-to-point flags where threads meet;
// other steps run the drift, pair pass, bond pass and gather as separate regions
// (engine/schedule.cpp).  Both give the same numbers.  The thread count is settings().threads
// (0: OpenMP's default), read once per step.
//
// What may change between steps (the contract the travel bound relies on): the engine keeps, from
// each step, a bound on how far any particle can have moved since the neighbour build after the
// next drift.  Whoever changes the particles' state (positions, velocities, forces, masses,
// clamps) does it through the mutable accessors particles(), groups(), pairs(), neighbor() or
// remove_particles(), and each of those drops the bound, so that the next step runs the separate
// passes and checks the actual displacements.  Controls read during the step (walls' velocities,
// servo targets, spans and areas; bond values, cementation, bond removal; gravity and damping)
// may change freely: step hooks (add_step_hook) and lab tests set those between steps and keep
// the steps fused.  Reading through a const Simulation (or std::as_const) keeps the bound.
//
// Cundall local damping (PFC "local damping"): each component of the unbalanced force and torque
// is reduced by alpha |F_c| sign(v_c), alpha in [0, 1) (`local_damping`).
//
// Particle groups (core/groups.h), only when a scene has them: the closing sum records each
// particle's interaction force (pairs, bonds, walls), then adds gravity and the particle's
// external force and torque, then damping; kick and drift skip clamped components (and rotation)
// and do not kick prescribed ones.  Without groups the step runs the plain kernels (compile-time
// variants), so a scene without groups does the same arithmetic as before, bit for bit.
//
// Time step: dt = safety * T, T from ContactLaw::time_scale (stiffest contact, translational and
// rotational), combined with the bonds' bound (BondModel::omega2_bound) as
// omega^2 = (pi/T_contact)^2 + omega_bonds^2, T = pi/omega.  A scene may set a smaller dt, never a larger one.  Each step checks for NaN, for a
// particle moving more than `max_step_travel` of its radius in one step (runaway kinetic energy)
// and for an overlap beyond `max_overlap_fraction` of the smaller radius; any of these stops the
// run with InstabilityError naming the particle (by id) and the time.
#pragma once
#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_law.h"
#include "core/groups.h"
#include "core/material.h"
#include "core/neighbor.h"
#include "core/particles.h"
#include "wall/wall.h"

namespace porescale {

class BondModel;  // bond/bond_model.h

struct EngineSettings {
  bool gravity_on = false;
  Vec3 gravity = Vec3::Zero();         // m/s^2
  double local_damping = 0.0;          // Cundall alpha, -
  double safety = 0.2;                 // fraction of the contact time scale, (0, 0.5]
  double dt = 0.0;                     // s; 0: automatic; otherwise must not exceed it
  double skin = 0.0;                   // Verlet skin, m; 0: half the mean radius
  double max_overlap_fraction = 0.1;   // of the smaller radius
  double max_step_travel = 0.25;       // |v| dt / R
  int sort_interval = 25;              // neighbour builds between spatial re-sorts; 0: never
  bool limit_damping = false;          // contacts: F_N >= 0 (ContactLaw::set_limit_damping)
  int threads = 0;                     // threads of every parallel pass; 0: OpenMP's default
  bool fuse_steps = true;              // one parallel region per step where allowed (false: separate passes; same numbers)
};

class Simulation {
 public:
  Simulation();
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  MaterialTable& materials() { return materials_; }
  const MaterialTable& materials() const { return materials_; }
  // mutable access drops the travel bound (see "What may change between steps" above)
  ParticleStore& particles() {
    travel_bound_ = INFINITY;
    return particles_;
  }
  const ParticleStore& particles() const { return particles_; }
  EngineSettings& settings() { return settings_; }
  const EngineSettings& settings() const { return settings_; }

  void set_contact_law(const std::string& name);
  const ContactLaw& contact_law() const { return *law_; }
  Wall& add_wall(std::unique_ptr<Wall> w);
  // Re-derives the per-particle lists of wall candidates (wall order); call after a wall's
  // `candidates` were replaced from outside (a checkpoint restore).  The neighbour build calls it.
  void build_wall_slots();
  void ensure_wall_slots();  // build_wall_slots() if a wall was added or the particle count changed
  std::vector<std::unique_ptr<Wall>>& walls() { return walls_; }
  const std::vector<std::unique_ptr<Wall>>& walls() const { return walls_; }

  // Chooses the time step, builds the neighbour list and computes the initial forces.
  void initialize();
  // Marks a restored state (particles with forces, pairs, neighbour reference, walls) as ready
  // without recomputing anything, so a restart continues bit-identically.
  void resume(double time, long steps, double dt);
  // One step: hooks, walls, then (with threads, fuse_steps, and a travel bound that rules out a
  // neighbour rebuild) one parallel region (fused_step), otherwise the separate passes.
  void step();
  // Sets the clock only (used when writing back a saved last good state).
  void set_clock(double time, long steps) {
    time_ = time;
    steps_ = steps;
  }
  void run(long steps);  // `steps` steps

  double time() const { return time_; }
  long steps() const { return steps_; }
  double dt() const { return dt_; }
  double dt_automatic() const { return dt_auto_; }
  const TimeScale& time_scale() const { return time_scale_; }
  double skin() const { return neighbor_.skin(); }
  long neighbor_builds() const { return neighbor_.builds(); }
  long fused_steps() const { return fused_steps_; }  // steps run as one parallel region
  // Threads of the passes: settings().threads, or OpenMP's default when that is 0.  Read once at
  // each entry (initialize, resume, step, remove_particles) and handed to every pass.
  int threads() const;
  bool initialized() const { return initialized_; }

  // Energies, J, and momenta at the current (full) step.
  double translational_energy() const;
  double rotational_energy() const;
  double elastic_energy() const;        // contacts, particle-particle and particle-wall
  double gravitational_energy() const;  // -sum m g.x
  Vec3 linear_momentum() const;
  Vec3 angular_momentum() const;        // about the origin
  long touching_pairs() const;          // particle-particle contacts
  double max_overlap_fraction() const { return last_overlap_; }
  // Index of the particle with the given stable id, or -1.
  long index_of(int64_t id) const;
  // Names of the modules this run steps ("contact:hertz_mindlin", "walls", "gravity", ...).
  std::vector<std::string> modules() const;

  // --- bonded-particle model (bond/): none unless bonds() is called; costs nothing without ---
  BondModel& bonds();                        // created on first use
  BondModel* bond_model() { return bonds_.get(); }
  const BondModel* bond_model() const { return bonds_.get(); }
  double bond_energy() const;                // J
  // Bond stiffness still to come (a scheduled cementation), rad^2/s^2: added to the time-step bound.
  void set_planned_bond_omega2(double w2) { planned_bond_omega2_ = w2; }
  // Called at the start of every step, before the kick (cementation, lambda schedules, removal):
  // a hook that changes only controls keeps the step fused (see above).
  void add_step_hook(std::function<void(Simulation&)> hook) { step_hooks_.push_back(std::move(hook)); }
  // --- particle groups (core/groups.h): none unless groups() is called; cost nothing without ---
  // The names of the groups whose members, clamps and loads ParticleStore holds; created on first
  // use.  Clamps, prescribed velocities and loads set before initialize() (or restored by a
  // checkpoint) take effect: initialize() and resume() choose the step's per-degree-of-freedom
  // kernels when there are groups, external loads or a clamp of some but not all of a particle's
  // degrees of freedom.
  ParticleGroups& groups();  // drops the travel bound (clamps and prescribed motion change the drift)
  const ParticleGroups* particle_groups() const { return groups_.get(); }
  // Removes the flagged particles (and their bonds) and recomputes pairs and forces.
  void remove_particles(const std::vector<uint8_t>& remove);

  PairList& pairs() {
    travel_bound_ = INFINITY;
    return pairs_;
  }
  const PairList& pairs() const { return pairs_; }
  // the pair pass's thread split balance (performance data only: keeps the travel bound)
  LoadBalance& pair_load() { return pairs_.load; }
  NeighborSearch& neighbor() {
    travel_bound_ = INFINITY;
    return neighbor_;
  }
  const NeighborSearch& neighbor() const { return neighbor_; }
  // Bounding box of the particles (position +- radius) at the last neighbour build, m: the area
  // of infinite walls.  Part of the restart state (io/checkpoint.cpp).
  const Vec3& particle_box_lo() const { return box_lo_; }
  const Vec3& particle_box_hi() const { return box_hi_; }
  void set_particle_box(const Vec3& lo, const Vec3& hi) { box_lo_ = lo; box_hi_ = hi; }

 private:
  void rebuild();
  void choose_time_scale();
  // Servo update (wall/servo.h) and motion of the walls; returns the largest wall motion since
  // the last build.
  double advance_walls();
  // --- the thread schedule (engine/schedule.cpp) ---
  // Whether this step may run as one parallel region (fused_step): threads, fuse_steps, no
  // rebuild possible (travel bound and wall motion below half the skin).
  bool can_fuse(double wall_moved) const;
  // First half kick, drift and rotation of all particles over the threads' ranges; returns the
  // largest displacement since the last neighbour build, m.
  double drift();
  // Forces (pair pass, bonds, walls, gathered per particle) and the closing kick; moved: the largest
  // displacement since the build (for travel_bound_).
  void compute_forces(double history_dt, bool kick, double moved);
  // The threaded step after the walls moved, when no rebuild can be due: one parallel region.
  void fused_step();
  // --- what a step computes (engine/simulation.cpp) ---
  // Kick, drift and rotation of particles [p0, p1) (forces and torques zeroed for the scatter);
  // largest squared displacement since the build and (half turn)^2 into moved2, turn2.
  void drift_range(size_t p0, size_t p1, double& moved2, double& turn2);
  template <bool Dof>
  void drift_block(size_t p0, size_t p1, double& moved2, double& turn2);
  void choose_dof_kernels();
  static constexpr int kGatherAll = 0, kGatherInner = 1, kGatherBoundary = 2;
  // Sums the forces of particles [p0, p1) (all, those not on a thread boundary, or only those),
  // adds walls, gravity and local damping, and kicks; bad: a runaway or NaN; travel2: largest
  // squared speed the next drift will move with.
  void gather_range(size_t p0, size_t p1, int which, bool kick, bool& bad, double& travel2);
  void gather_block(size_t p0, size_t p1, int which, bool kick, bool& bad, double& travel2);
  // After the gather: wall totals, overlap and speed checks, bond breaks.
  void finish_forces(double worst, bool bad, double travel_bound);
  // Wall contacts of the candidates of particles [p0, p1), wall by wall in SIMD lanes, into the
  // walls' scratch (Wall::contact_geometry, then ContactLaw::wall_pass); returns the largest
  // overlap / radius.
  double wall_contacts(size_t p0, size_t p1, double history_dt);
  // Walls' totals (force, normal force, stiffness, contacts, stress) from their scratch.
  void sum_walls();
  void check_overlap(double worst) const;
  [[noreturn]] void fail_particle(size_t p, const std::string& what) const;
  void diagnose_particles() const;

  MaterialTable materials_;
  ParticleStore particles_;
  EngineSettings settings_;
  std::unique_ptr<ContactLaw> law_;
  std::vector<std::unique_ptr<Wall>> walls_;
  NeighborSearch neighbor_;
  PairList pairs_;
  TimeScale time_scale_;
  double dt_ = 0.0, dt_auto_ = 0.0, time_ = 0.0;
  long steps_ = 0;
  int threads_ = 1;  // threads() at the current entry
  bool initialized_ = false;
  bool forces_zeroed_ = false;  // force/torque cleared by the drift for the one-thread scatter
  double last_overlap_ = 0.0;
  Vec3 box_lo_ = Vec3::Zero(), box_hi_ = Vec3::Zero();
  // Wall candidates per particle (CSR: slots wall_slot_start_[p] .. [p + 1]), wall order; the
  // gather evaluates them for its own particles (no separate wall pass, barrier or serial sum).
  std::vector<uint32_t> wall_slot_start_, wall_slot_wall_, wall_slot_candidate_;
  std::vector<uint32_t> wall_particles_;  // the particles with wall candidates, ascending
  // Largest displacement since the last build that the next drift can produce, m (upper bound:
  // displacement now + dt |v + dt/2 F/m|); infinite when unknown.
  double travel_bound_ = INFINITY;
  // fused_step's point-to-point flags (per thread: drifted its boundary particles, finished its
  // pair share), each on its own cache line, holding the number of the fused step
  struct alignas(64) SyncFlags {
    std::atomic<long> epoch{0};
  };
  std::unique_ptr<SyncFlags[]> sync_;
  size_t sync_threads_ = 0;
  long sync_epoch_ = 0;
  long fused_steps_ = 0;
  LoadBalance gather_load_;  // threads' particle ranges of the gather and kick (performance only)
  LoadBalance drift_load_;   // and of the drift
  // Per wall, its candidates' geometry and contact results (WallBatch planes), each written by
  // the thread that owns the particle, summed in a fixed order after the gather.
  struct WallScratch {
    std::vector<double> planes;
    std::vector<uint8_t> reach, touch;
    std::vector<uint32_t> active;
    WallBatch batch{};  // into the above
    void resize(const std::vector<uint32_t>& candidates);
  };
  std::vector<WallScratch> wall_scratch_;
  std::unique_ptr<BondModel> bonds_;
  std::unique_ptr<ParticleGroups> groups_;
  bool dof_kernels_ = false;  // per-degree-of-freedom drift and kick, interaction forces, external loads
  double planned_bond_omega2_ = 0.0;
  std::vector<std::function<void(Simulation&)>> step_hooks_;
};

}  // namespace porescale

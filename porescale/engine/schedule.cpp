// The thread schedule of a step: which thread runs which particles, pairs and walls, and where
// threads wait for each other.  engine/simulation.cpp holds what a step computes (kick, drift,
// gather, wall contacts, checks); this file only splits that work.
//
// Separate passes (any step): drift over the threads' particle ranges (split by measured busy
// time, core/load_balance.h: per-particle updates, so any split is exact), neighbour rebuild
// when due, the contact law's pair pass (each thread the pairs of its own cell-sorted slab of
// particles, PairList::owner_start), the bond pass, then the gather (walls, sums, closing kick)
// over the particle ranges.  Fused step (a step that cannot need a rebuild, with threads): all of
// it in one parallel region with point-to-point flags where the threads' slabs meet, and, with
// bonds, barriers around the bond share and its serial redo (a bond reads two particles anywhere).
// Both give the same numbers, bit for bit.
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "bond/bond_model.h"
#include "engine/simulation.h"

namespace porescale {

bool Simulation::can_fuse(double wall_moved) const {
  // each particle's displacement since the build is at most travel_bound_ after this drift, with a
  // margin far above rounding, so the drift's own test would find no rebuild either
  const double half_skin = 0.5 * neighbor_.skin();
  return settings_.fuse_steps && threads_ > 1 && travel_bound_ < half_skin * (1.0 - 1e-9) && !(wall_moved > half_skin) &&
         !omp_in_parallel() && !omp_get_dynamic();
}

double Simulation::drift() {
  const int nthreads = threads_;
  double moved2 = 0.0, turn2 = 0.0;
  const size_t n = particles_.size();
  drift_load_.fit(nthreads);
#pragma omp parallel reduction(max : moved2, turn2) num_threads(nthreads)
  {
    const size_t tid = static_cast<size_t>(omp_get_thread_num());
    const BusyTimer timer(drift_load_, tid);
    drift_range(drift_load_.first(tid, n), drift_load_.first(tid + 1, n), moved2, turn2);
  }
  drift_load_.adjust();
  forces_zeroed_ = true;
  return std::sqrt(moved2);
}

void Simulation::compute_forces(double history_dt, bool kick, double moved) {
  ParticleStore& P = particles_;
  const size_t n = P.size();
  Vec3* f = P.force.data();
  Vec3* t = P.torque.data();
  // The pair pass adds straight into force/torque (zeroed here unless the drift already did it);
  // with threads, boundary particles are gathered from the per-pair results.  Same sums either way.
  if (!forces_zeroed_) {
    std::fill(P.force.begin(), P.force.end(), Vec3::Zero());
    std::fill(P.torque.begin(), P.torque.end(), Vec3::Zero());
  }
  forces_zeroed_ = false;
  double worst = law_->pair_pass(P, pairs_, history_dt, f, t, threads_);
  BondModel* bonds = bonds_ && !bonds_->empty() ? bonds_.get() : nullptr;
  if (bonds) bonds->pass(P, threads_);
  const bool have_walls = !walls_.empty();
  ensure_wall_slots();
  bool bad = false;
  double travel2 = 0.0;
  // per-particle sums: any split of the particles among the threads gives the same result, so
  // the split follows the threads' measured times
  const int nthreads = threads_;
  gather_load_.fit(nthreads);
  double worst_wall = 0.0;
#pragma omp parallel reduction(|| : bad) reduction(max : worst_wall, travel2) num_threads(nthreads)
  {
    const size_t tid = static_cast<size_t>(omp_get_thread_num());
    const BusyTimer timer(gather_load_, tid);
    const size_t p0 = gather_load_.first(tid, n), p1 = gather_load_.first(tid + 1, n);
    if (have_walls) worst_wall = wall_contacts(p0, p1, history_dt);
    gather_range(p0, p1, kGatherAll, kick, bad, travel2);
  }
  gather_load_.adjust();
  finish_forces(std::max(worst, worst_wall), bad, kick ? moved + dt_ * std::sqrt(travel2) : INFINITY);
}

namespace {
// Spins until `flag` holds `epoch` (a release store by another thread of the step); returns the
// seconds waited.
double wait_for(const std::atomic<long>& flag, long epoch) {
  if (flag.load(std::memory_order_acquire) == epoch) return 0.0;
  const double t0 = omp_get_wtime();
  while (flag.load(std::memory_order_acquire) != epoch) _mm_pause();
  return omp_get_wtime() - t0;
}
}  // namespace

void Simulation::fused_step() {
  ++fused_steps_;
  // The step in one parallel region (no neighbour rebuild).  Thread t owns the particles
  // [owner_start[t], owner_start[t+1]) of the pair pass's split for all of it: drift, its pairs,
  // its particles' walls and gather, so that a particle's data stays with one thread.  Where
  // threads meet, point-to-point flags instead of barriers: thread t's pairs read the positions
  // and velocities of higher threads' boundary particles (drifted first and flagged), and a
  // boundary particle is gathered only after the lower threads' pair shares are flagged done.
  // Bonds: after the pair share, a barrier (every particle drifted), the thread's share of the
  // bonds (their own split, BondModel::pass_share), a barrier, the serial redo of the bonds beyond
  // the kernel's series, a barrier, then the gather.  Each thread's busy time (waits and bonds excluded)
  // balances the particle split.  The arithmetic of every particle, pair and bond is that of the
  // separate passes: results are bit-identical.
  ParticleStore& P = particles_;
  const int nthreads = threads_;
  const size_t nt = static_cast<size_t>(nthreads);
  law_->prepare_pairs(P, pairs_, nthreads);
  ensure_wall_slots();
  if (sync_threads_ != nt) {
    sync_ = std::make_unique<SyncFlags[]>(2 * nt);
    sync_threads_ = nt;
  }
  const long epoch = ++sync_epoch_;
  SyncFlags* drifted = sync_.get();
  SyncFlags* paired = sync_.get() + nt;
  const uint32_t* own = pairs_.owner_start.data();
  const uint32_t* bend = pairs_.boundary_end.data();
  const uint32_t* reach = pairs_.reach_end.data();
  LoadBalance& load = pairs_.load;
  const double dt = dt_;
  const bool have_walls = !walls_.empty();
  BondModel* bonds = bonds_ && !bonds_->empty() ? bonds_.get() : nullptr;
  if (bonds) bonds->begin_pass(nthreads);
  std::atomic<bool> redo{false};
  Vec3* f = P.force.data();
  Vec3* tq = P.torque.data();
  double moved2 = 0.0, turn2 = 0.0, worst = 0.0, travel2 = 0.0;
  bool bad = false;
#pragma omp parallel reduction(max : moved2, turn2, worst, travel2) reduction(|| : bad) num_threads(nthreads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    const double begin = omp_get_wtime();
    double waited = 0.0;
    const size_t p0 = own[t], p1 = own[t + 1], pb = bend[t];
    drift_range(p0, pb, moved2, turn2);
    drifted[t].epoch.store(epoch, std::memory_order_release);
    drift_range(pb, p1, moved2, turn2);
    for (size_t u = t + 1; u < nt && own[u] < reach[t]; ++u) waited += wait_for(drifted[u].epoch, epoch);
    worst = law_->pair_share(P, pairs_, dt, f, tq, t);
    paired[t].epoch.store(epoch, std::memory_order_release);
    if (bonds) {
      const auto barrier = [&waited] {
        const double t0 = omp_get_wtime();
#pragma omp barrier
        waited += omp_get_wtime() - t0;
      };
      barrier();
      const double b0 = omp_get_wtime();
      if (bonds->pass_share(P, t)) redo.store(true, std::memory_order_relaxed);
      waited += omp_get_wtime() - b0;  // (timed for the bonds' own split)
      barrier();
      if (t == 0) bonds->finish_pass(P, redo.load(std::memory_order_relaxed));
      barrier();
    }
    if (have_walls) worst = std::max(worst, wall_contacts(p0, p1, dt));
    gather_range(p0, p1, kGatherInner, true, bad, travel2);
    for (size_t u = 0; u < t; ++u)
      if (reach[u] > p0) waited += wait_for(paired[u].epoch, epoch);
    gather_range(p0, pb, kGatherBoundary, true, bad, travel2);
    load.busy[t] += omp_get_wtime() - begin - waited;
  }
  forces_zeroed_ = false;
  finish_forces(worst, bad, std::sqrt(moved2) + dt * std::sqrt(travel2));
}

}  // namespace porescale

// Verlet neighbour list over a uniform cell grid.  Pairs (i < j) whose gap is below the skin are
// listed, grouped by i with j ascending, so the list is the same for any thread count.  The list is
// rebuilt when some particle has moved more than skin/2 since the last build; the tangential
// spring history (and the rolling spring, where the list has one) of pairs present in both lists
// is carried over.  Every `sort_interval` builds the
// particles are re-sorted in cell order so that neighbours sit close in memory.
#pragma once
#include <cstdint>
#include <vector>

#include "core/load_balance.h"
#include "core/particles.h"
#include "core/types.h"

namespace porescale {

struct PairList {
  std::vector<uint32_t> i, j;          // pair k couples particles i[k] < j[k]
  std::vector<uint32_t> start;         // pairs with first particle p: [start[p], start[p+1])
  std::vector<uint32_t> as_j_start;    // CSR of the pairs in which p is the second particle
  std::vector<uint32_t> as_j;
  std::vector<Vec3> history;           // tangential spring xi of i relative to j, m
  std::vector<Vec3> rolling;           // rolling spring torque on i, N m (empty unless the law keeps one)
  // Written by the threaded pair pass for the pairs of boundary particles, read by the gather:
  // force on i (on j: -force), torques on i and j; zero for pairs not touching.
  std::vector<Vec3> force, torque_i, torque_j;
  std::vector<uint8_t> touching;
  std::vector<uint32_t> active;         // scratch of the pair pass: touching pairs of this step
  std::vector<double> active_out;       // and, per thread, one block of their results
  // Threaded passes: thread t owns the particles [owner_start[t], owner_start[t+1]) and the pairs
  // whose first particle it owns, ranges balanced by the pair pass's work.  A particle is on a
  // boundary when a lower thread's pair reaches it (`boundary`); every other particle gets all its
  // pair forces from its owner's scatter, in pair order, as with one thread.
  std::vector<uint32_t> owner_start;
  std::vector<uint8_t> boundary;
  // Per thread t: its boundary particles all lie in [owner_start[t], boundary_end[t]); its pairs
  // reach no particle at or beyond reach_end[t] (the step's point-to-point waits, simulation.cpp).
  std::vector<uint32_t> boundary_end, reach_end;
  // Feedback on the split (performance only: results do not depend on it): each thread's share of
  // the estimated work and its time in the pair pass.
  LoadBalance load;

  size_t size() const { return i.size(); }
  // Splits the particles among `nthreads` threads (see owner_start); positions x and radii r give
  // the pairs touching now, which cost more than listed ones.
  void partition(const Vec3* x, const double* r, size_t n, int nthreads);
  // Called before each threaded pair pass: re-partitions when `load` moved the shares.
  void rebalance(const Vec3* x, const double* r, size_t n) {
    if (load.adjust()) partition(x, r, n, static_cast<int>(load.share.size()));
  }
  bool partitioned(size_t n, int nthreads) const {
    return owner_start.size() == static_cast<size_t>(nthreads) + 1 && boundary.size() == n && start.size() == n + 1 &&
           reach_end.size() == static_cast<size_t>(nthreads);
  }
  void resize_outputs() {
    load.restart();
    force.assign(size(), Vec3::Zero());
    torque_i.assign(size(), Vec3::Zero());
    torque_j.assign(size(), Vec3::Zero());
    touching.assign(size(), 1);  // 1: the first pair pass clears non-touching pairs (and their history)
  }
};

class NeighborSearch {
 public:
  explicit NeighborSearch(double skin = 0.0) : skin_(skin) {}
  double skin() const { return skin_; }
  void set_skin(double s) { skin_ = s; }
  void set_sort_interval(int n) { sort_interval_ = n; }

  // Rebuilds `pairs` (keeping history).  May re-sort the particles; then `order` holds the
  // permutation applied (new index k = old order[k]) and the return value is true.  threads: of
  // the build (any count gives the same list).
  bool build(ParticleStore& p, PairList& pairs, std::vector<uint32_t>& order, int threads = 1);

  // State needed to continue bit-identically after a restart.
  const std::vector<Vec3>& reference_positions() const { return reference_; }
  void set_reference_positions(std::vector<Vec3> r) { reference_ = std::move(r); }
  long builds() const { return builds_; }
  void set_builds(long b) { builds_ = b; }
  // Drops the reference positions, e.g. after particles were removed or added.
  void invalidate() { reference_.clear(); }

 private:
  void bin(const ParticleStore& p);
  std::vector<uint32_t> cell_order(const ParticleStore& p) const;

  double skin_;
  int sort_interval_ = 25;
  long builds_ = 0;
  std::vector<Vec3> reference_;
  // cell grid
  Vec3 lo_ = Vec3::Zero();
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<uint32_t> cell_start_, cell_particles_;
  std::vector<uint32_t> cell_of_;
};

}  // namespace porescale

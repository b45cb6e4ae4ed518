// LoadBalance: how a threaded loop is split among the threads, learnt from the time each thread
// spends in it.  Performance only: every loop that uses it gives results that do not depend on the
// split (per-item outputs, or per-particle sums in a fixed order), so the split may follow the
// timings.  On this project's 2-vCPU VM one vCPU is often slower than the other for long
// stretches, and a settling pile's contacts crowd into one thread's share; a static split leaves
// the other thread waiting at the next barrier.
//
// Rule: each thread t holds a share s_t of the work (sum 1).  After `every` calls, when the
// slowest thread's busy time exceeds the fastest's by more than `tolerance`, s_t <- s_t sqrt(mean /
// busy_t), renormalised (the square root damps the correction, so the split settles instead of
// oscillating).
#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace porescale {

struct LoadBalance {
  std::vector<double> share;  // of each thread, sum 1
  std::vector<double> busy;   // s in the loop since the last adjustment, per thread
  int calls = 0;
  int every = 100;
  double tolerance = 1.03;

  // Equal shares when the thread count changed.
  void fit(int nthreads) {
    const size_t nt = static_cast<size_t>(std::max(nthreads, 1));
    if (share.size() != nt) share.assign(nt, 1.0 / static_cast<double>(nt));
    if (busy.size() != nt) busy.assign(nt, 0.0);
  }
  // Fraction of the work below thread t (t = thread count: 1).
  double below(size_t t) const {
    double s = 0.0;
    for (size_t u = 0; u < t && u < share.size(); ++u) s += share[u];
    return t >= share.size() ? 1.0 : s;
  }
  // First item of thread t when n equal items are split; its range is [first(t), first(t + 1)).
  size_t first(size_t t, size_t n) const { return static_cast<size_t>(std::llround(below(t) * static_cast<double>(n))); }
  void restart() {
    busy.assign(busy.size(), 0.0);
    calls = 0;
  }
  // Called once after each call (a no-op with one thread); true when the shares changed.
  bool adjust() {
    if (busy.size() < 2 || ++calls < every) return false;
    double mean = 0.0, lo = INFINITY, hi = 0.0;
    for (double b : busy) {
      mean += b / static_cast<double>(busy.size());
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
    const bool move = lo > 0.0 && hi > tolerance * lo;
    if (move) {
      double sum = 0.0;
      for (size_t t = 0; t < share.size(); ++t) sum += share[t] *= std::sqrt(mean / busy[t]);
      for (double& s : share) s /= sum;
    }
    restart();
    return move;
  }
};

// Times the enclosing scope for thread t of `b` (inside a parallel region).
class BusyTimer {
 public:
  BusyTimer(LoadBalance& b, size_t t) : b_(b), t_(t), t0_(omp_get_wtime()) {}
  ~BusyTimer() { b_.busy[t_] += omp_get_wtime() - t0_; }
  BusyTimer(const BusyTimer&) = delete;
  BusyTimer& operator=(const BusyTimer&) = delete;

 private:
  LoadBalance& b_;
  size_t t_;
  double t0_;
};

}  // namespace porescale

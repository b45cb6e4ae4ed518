#include "core/neighbor.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace porescale {

void NeighborSearch::bin(const ParticleStore& p) {
  const size_t n = p.size();
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  double rmax = 0.0;
  for (size_t k = 0; k < n; ++k) {
    lo = lo.cwiseMin(p.position[k]);
    hi = hi.cwiseMax(p.position[k]);
    rmax = std::max(rmax, p.radius[k]);
  }
  if (n == 0) lo = hi = Vec3::Zero();
  cell_ = std::max(2.0 * rmax + skin_, 1e-300);
  // Cap the grid so a few stray particles far away cannot make it huge.
  const Vec3 ext = hi - lo;
  auto dim = [&](double e) { return std::clamp(static_cast<int>(e / cell_) + 1, 1, 1 << 20); };
  const double max_cells = 8.0 * static_cast<double>(n) + 4096.0;
  for (;;) {
    nx_ = dim(ext.x()); ny_ = dim(ext.y()); nz_ = dim(ext.z());
    if (static_cast<double>(nx_) * ny_ * nz_ <= max_cells) break;
    cell_ *= 1.25;
  }
  lo_ = lo;
  const size_t ncell = static_cast<size_t>(nx_) * ny_ * nz_;
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (size_t k = 0; k < n; ++k) {
    const Vec3 s = (p.position[k] - lo_) / cell_;
    const int cx = std::clamp(static_cast<int>(s.x()), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>(s.y()), 0, ny_ - 1);
    const int cz = std::clamp(static_cast<int>(s.z()), 0, nz_ - 1);
    cell_of_[k] = static_cast<uint32_t>((static_cast<size_t>(cz) * ny_ + cy) * nx_ + cx);
    ++cell_start_[cell_of_[k] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t k = 0; k < n; ++k) cell_particles_[fill[cell_of_[k]]++] = static_cast<uint32_t>(k);
}

std::vector<uint32_t> NeighborSearch::cell_order(const ParticleStore& p) const {
  // The binning already lists particles cell by cell (in index order inside a cell).
  return cell_particles_;
}

namespace {
// Regroups a pair list after particle indices changed: pairs renamed through `inverse`, oriented
// i < j (the springs of a swapped pair change sign), grouped by i and sorted by j.
void remap_pairs(PairList& pl, const std::vector<uint32_t>& inverse, size_t n) {
  const size_t m = pl.size();
  std::vector<uint32_t> ni(m), nj(m);
  std::vector<Vec3> nh(m);
  const bool rolling = pl.rolling.size() == m;
  std::vector<Vec3> nr(rolling ? m : 0);
  for (size_t k = 0; k < m; ++k) {
    uint32_t a = inverse[pl.i[k]], b = inverse[pl.j[k]];
    Vec3 h = pl.history[k];
    const bool swap = a > b;
    if (swap) { std::swap(a, b); h = -h; }
    ni[k] = a; nj[k] = b; nh[k] = h;
    if (rolling) nr[k] = swap ? Vec3(-pl.rolling[k]) : pl.rolling[k];
  }
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t k = 0; k < m; ++k) ++start[ni[k] + 1];
  for (size_t q = 0; q < n; ++q) start[q + 1] += start[q];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1), idx(m);
  for (size_t k = 0; k < m; ++k) idx[fill[ni[k]]++] = static_cast<uint32_t>(k);
  for (size_t q = 0; q < n; ++q)
    std::sort(idx.begin() + start[q], idx.begin() + start[q + 1], [&](uint32_t a, uint32_t b) { return nj[a] < nj[b]; });
  pl.i.resize(m); pl.j.resize(m); pl.history.resize(m);
  for (size_t k = 0; k < m; ++k) { pl.i[k] = ni[idx[k]]; pl.j[k] = nj[idx[k]]; pl.history[k] = nh[idx[k]]; }
  if (rolling)
    for (size_t k = 0; k < m; ++k) pl.rolling[k] = nr[idx[k]];
  pl.start = std::move(start);
}
}  // namespace

void PairList::partition(const Vec3* x, const double* r, size_t n, int nthreads) {
  // work of particle p: its drift and kick (1/2), its listed pairs (1 each) and touching pairs (4
  // more each: their force), measured shares of a settling pile's step
  std::vector<double> cum(n + 1, 0.0);
  for (size_t p = 0; p < n; ++p) {
    double w = 0.5 + static_cast<double>(start[p + 1] - start[p]);
    for (uint32_t k = start[p]; k < start[p + 1]; ++k) {
      const double rs = r[p] + r[j[k]];
      w += 4.0 * ((x[p] - x[j[k]]).squaredNorm() < rs * rs);
    }
    cum[p + 1] = cum[p] + w;
  }
  const size_t nt = static_cast<size_t>(std::max(nthreads, 1));
  load.fit(nthreads);
  load.restart();
  owner_start.assign(nt + 1, 0);
  for (size_t t = 1; t < nt; ++t) {
    const double target = cum[n] * load.below(t);
    owner_start[t] = static_cast<uint32_t>(std::lower_bound(cum.begin(), cum.end(), target) - cum.begin());
    owner_start[t] = std::clamp(owner_start[t], owner_start[t - 1], static_cast<uint32_t>(n));
  }
  owner_start[nt] = static_cast<uint32_t>(n);
  boundary.assign(n, 0);
  boundary_end.assign(owner_start.begin(), owner_start.end() - 1);
  reach_end.assign(owner_start.begin() + 1, owner_start.end());
  for (size_t t = 1; t < nt; ++t)
    for (size_t p = owner_start[t]; p < owner_start[t + 1]; ++p)
      for (uint32_t s = as_j_start[p]; s < as_j_start[p + 1]; ++s)
        if (i[as_j[s]] < owner_start[t]) {
          boundary[p] = 1;
          boundary_end[t] = static_cast<uint32_t>(p + 1);
          break;
        }
  for (size_t t = 0; t < nt; ++t)
    for (uint32_t k = start[owner_start[t]]; k < start[owner_start[t + 1]]; ++k) reach_end[t] = std::max(reach_end[t], j[k] + 1);
}

bool NeighborSearch::build(ParticleStore& p, PairList& pairs, std::vector<uint32_t>& order, int nthreads) {
  const size_t n = p.size();
  bin(p);
  bool sorted = false;
  order.clear();
  if (sort_interval_ > 0 && builds_ % sort_interval_ == 0 && n > 0) {
    order = cell_order(p);
    bool identity = true;
    for (size_t k = 0; k < n && identity; ++k) identity = order[k] == k;
    if (!identity) {
      std::vector<uint32_t> inverse(n);
      for (size_t k = 0; k < n; ++k) inverse[order[k]] = static_cast<uint32_t>(k);
      p.permute(order);
      if (pairs.start.size() == n + 1) remap_pairs(pairs, inverse, n);
      else pairs = PairList{};
      bin(p);
      sorted = true;
    } else {
      order.clear();
    }
  }
  const bool have_old = pairs.start.size() == n + 1;
  // the rolling springs are carried where the old list has them (a law with a rolling history)
  const bool rolling = have_old && !pairs.rolling.empty() && pairs.rolling.size() == pairs.size();

  // Each thread builds the pairs of a contiguous range of first particles; concatenating the
  // thread buffers in thread order gives a list grouped by i, identical for any thread count.
  std::vector<std::vector<uint32_t>> bi(nthreads), bj(nthreads);
  std::vector<std::vector<Vec3>> bh(nthreads), br(nthreads);
  std::vector<uint32_t> count(n + 1, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    auto& li = bi[t]; auto& lj = bj[t]; auto& lh = bh[t]; auto& lr = br[t];
    std::vector<uint32_t> cand;
#pragma omp for schedule(static)
    for (size_t a = 0; a < n; ++a) {
      const Vec3 xa = p.position[a];
      const double ra = p.radius[a];
      const uint32_t c = cell_of_[a];
      const int cx = static_cast<int>(c % nx_), cy = static_cast<int>((c / nx_) % ny_), cz = static_cast<int>(c / (static_cast<size_t>(nx_) * ny_));
      cand.clear();
      for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, nz_ - 1); ++z)
        for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny_ - 1); ++y)
          for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, nx_ - 1); ++x) {
            const size_t cc = (static_cast<size_t>(z) * ny_ + y) * nx_ + x;
            for (uint32_t s = cell_start_[cc]; s < cell_start_[cc + 1]; ++s) {
              const uint32_t b = cell_particles_[s];
              if (b <= a) continue;
              const double cut = ra + p.radius[b] + skin_;
              if ((p.position[b] - xa).squaredNorm() < cut * cut) cand.push_back(b);
            }
          }
      std::sort(cand.begin(), cand.end());
      // carry history over from the old list (both sorted by j)
      uint32_t o = have_old ? pairs.start[a] : 0;
      const uint32_t oend = have_old ? pairs.start[a + 1] : 0;
      for (uint32_t b : cand) {
        Vec3 h = Vec3::Zero(), q = Vec3::Zero();
        while (o < oend && pairs.j[o] < b) ++o;
        if (o < oend && pairs.j[o] == b) {
          h = pairs.history[o];
          if (rolling) q = pairs.rolling[o];
        }
        li.push_back(static_cast<uint32_t>(a));
        lj.push_back(b);
        lh.push_back(h);
        if (rolling) lr.push_back(q);
      }
      count[a + 1] = static_cast<uint32_t>(cand.size());
    }
  }
  PairList out;
  size_t total = 0;
  for (int t = 0; t < nthreads; ++t) total += bi[t].size();
  out.i.reserve(total); out.j.reserve(total); out.history.reserve(total);
  for (int t = 0; t < nthreads; ++t) {
    out.i.insert(out.i.end(), bi[t].begin(), bi[t].end());
    out.j.insert(out.j.end(), bj[t].begin(), bj[t].end());
    out.history.insert(out.history.end(), bh[t].begin(), bh[t].end());
    out.rolling.insert(out.rolling.end(), br[t].begin(), br[t].end());
  }
  for (size_t a = 0; a < n; ++a) count[a + 1] += count[a];
  out.start = std::move(count);
  // pairs in which each particle is the second member, for the gather
  out.as_j_start.assign(n + 1, 0);
  for (size_t k = 0; k < total; ++k) ++out.as_j_start[out.j[k] + 1];
  for (size_t a = 0; a < n; ++a) out.as_j_start[a + 1] += out.as_j_start[a];
  out.as_j.resize(total);
  {
    std::vector<uint32_t> fill(out.as_j_start.begin(), out.as_j_start.end() - 1);
    for (size_t k = 0; k < total; ++k) out.as_j[fill[out.j[k]]++] = static_cast<uint32_t>(k);
  }
  out.resize_outputs();
  out.load = pairs.load;  // the balance learnt so far
  if (nthreads > 1) out.partition(p.position.data(), p.radius.data(), n, nthreads);
  pairs = std::move(out);
  reference_ = p.position;
  ++builds_;
  return sorted;
}

}  // namespace porescale

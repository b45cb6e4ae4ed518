#include "bond/bond_model.h"

#include <omp.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

namespace porescale {

void BondModel::add(const ParticleStore& p, uint32_t a, uint32_t b, const BondValues& v) {
  if (!(v.youngs > 0 && v.shear_modulus > 0 && v.lambda > 0 && v.lambda <= 1 && v.tensile_strength > 0 && v.shear_strength > 0 &&
        v.damping >= 0 && v.bending_contribution >= 0 && v.bending_contribution <= 1 && v.twist_contribution >= 0 &&
        v.twist_contribution <= 1))
    throw Error(fmt::format("bond between particles {} and {}: E_b = {:g} Pa, G_b = {:g} Pa, lambda = {:g}, sigma_c = {:g} Pa, "
                            "tau_c = {:g} Pa, D = {:g}, beta_b = {:g}, beta_t = {:g}: need E_b, G_b, sigma_c, tau_c > 0, "
                            "lambda in (0, 1], D >= 0, beta_b and beta_t in [0, 1]",
                            p.id[a], p.id[b], v.youngs, v.shear_modulus, v.lambda, v.tensile_strength, v.shear_strength, v.damping,
                            v.bending_contribution, v.twist_contribution));
  if (a == b || (p.position[a] - p.position[b]).norm() == 0.0)
    throw Error(fmt::format("bond between particles {} and {}: the particles must be distinct and apart", p.id[a], p.id[b]));
  const BondReference r = bond_reference(p.position[a], p.position[b], p.radius[a], p.radius[b], p.orientation[a], p.orientation[b]);
  i.push_back(a);
  j.push_back(b);
  id_i.push_back(p.id[a]);
  id_j.push_back(p.id[b]);
  arm_i.push_back(r.arm_i);
  arm_j.push_back(r.arm_j);
  q_ref.push_back(r.q_ref);
  length.push_back(r.length);
  values.push_back(v);
  constants.emplace_back();
  update_constants(p, size() - 1);
  ++made_;
}

void BondModel::update_constants(const ParticleStore& p, size_t b) {
  const uint32_t a = i[b], c = j[b];
  const BondValues& v = values[b];
  const double mr = p.mass[a] * p.mass[c] / (p.mass[a] + p.mass[c]);
  const double ia = 1.0 / p.inv_inertia[a], ic = 1.0 / p.inv_inertia[c];
  constants[b] = bond_constants(v.youngs, v.shear_modulus, v.lambda * 0.5 * (p.radius[a] + p.radius[c]), length[b], v.damping, mr,
                                ia * ic / (ia + ic), v.bending_contribution, v.twist_contribution);
  constants[b].tensile_strength = v.tensile_strength;
  constants[b].shear_strength = v.shear_strength;
  const BondConstants& k = constants[b];
  damped_ = damped_ || k.c_n != 0.0 || k.c_s != 0.0 || k.c_t != 0.0 || k.c_b != 0.0;
}

void BondModel::update_constants(const ParticleStore& p) {
  damped_ = false;
  for (size_t b = 0; b < size(); ++b) update_constants(p, b);
}

size_t BondModel::cement(const ParticleStore& p, double gap_tolerance, double gap_fraction,
                         const std::function<BondValues(uint32_t, uint32_t)>& values_for,
                         const std::function<bool(uint32_t, uint32_t)>& allow) {
  const size_t n = p.size();
  if (n < 2) return 0;
  std::set<std::pair<int64_t, int64_t>> existing;
  for (size_t b = 0; b < size(); ++b) existing.insert(std::minmax(id_i[b], id_j[b]));
  double rmax = 0;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (size_t k = 0; k < n; ++k) {
    rmax = std::max(rmax, p.radius[k]);
    lo = lo.cwiseMin(p.position[k]);
    hi = hi.cwiseMax(p.position[k]);
  }
  const double cell = (2.0 + gap_fraction) * rmax + gap_tolerance;
  const Vec3 ext = hi - lo;
  int dims[3];
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, std::min(1024, static_cast<int>(ext[d] / cell) + 1));
  auto cell_of = [&](const Vec3& x, int d) { return std::min(dims[d] - 1, static_cast<int>((x[d] - lo[d]) / cell)); };
  std::unordered_map<long, std::vector<uint32_t>> grid;
  auto key = [&](int a, int b, int c) { return (static_cast<long>(a) * dims[1] + b) * dims[2] + c; };
  for (size_t k = 0; k < n; ++k)
    grid[key(cell_of(p.position[k], 0), cell_of(p.position[k], 1), cell_of(p.position[k], 2))].push_back(static_cast<uint32_t>(k));
  // candidates in a fixed order: by first particle, then second
  std::vector<std::pair<uint32_t, uint32_t>> found;
  for (size_t a = 0; a < n; ++a) {
    const int c0 = cell_of(p.position[a], 0), c1 = cell_of(p.position[a], 1), c2 = cell_of(p.position[a], 2);
    for (int d0 = std::max(0, c0 - 1); d0 <= std::min(dims[0] - 1, c0 + 1); ++d0)
      for (int d1 = std::max(0, c1 - 1); d1 <= std::min(dims[1] - 1, c1 + 1); ++d1)
        for (int d2 = std::max(0, c2 - 1); d2 <= std::min(dims[2] - 1, c2 + 1); ++d2) {
          auto it = grid.find(key(d0, d1, d2));
          if (it == grid.end()) continue;
          for (uint32_t b : it->second) {
            if (b <= a) continue;
            const double gap = (p.position[a] - p.position[b]).norm() - p.radius[a] - p.radius[b];
            if (gap < gap_tolerance + gap_fraction * std::min(p.radius[a], p.radius[b])) found.emplace_back(static_cast<uint32_t>(a), b);
          }
        }
  }
  std::sort(found.begin(), found.end());
  size_t made = 0;
  for (const auto& [a, b] : found) {
    if (existing.count(std::minmax(p.id[a], p.id[b]))) continue;
    if (allow && !allow(a, b)) continue;
    add(p, a, b, values_for(a, b));
    ++made;
  }
  build_layout(n);
  return made;
}

// Bond b: its response written to the pass's arrays; a bond that breaks now transmits nothing.
// Returns false (and marks broken[b] with 2) when Exact is off and the relative rotation is beyond
// the kernel's series, so that the bond is redone with Exact on.
template <bool Exact, bool Damped>
[[gnu::always_inline]] inline bool bond_slot(size_t b, const uint32_t* __restrict bi, const uint32_t* __restrict bj,
                                             const BondConstants* __restrict con, const double* __restrict X, const double* __restrict V,
                                             const double* __restrict W, const double* __restrict Q, const double* __restrict AI,
                                             const double* __restrict AJ, const double* __restrict QR, double* __restrict FJ,
                                             double* __restrict TI, double* __restrict TJ, double* __restrict sg, double* __restrict ta,
                                             uint8_t* __restrict br) {
  const int32_t a3 = 3 * static_cast<int32_t>(bi[b]), c3 = 3 * static_cast<int32_t>(bj[b]);
  const int32_t a4 = 4 * static_cast<int32_t>(bi[b]), c4 = 4 * static_cast<int32_t>(bj[b]);
  const int32_t b3 = 3 * static_cast<int32_t>(b), b4 = 4 * static_cast<int32_t>(b);
  BondResponse o;
  const bool ok = bond_kernel<Exact, Damped>(con[b], X, V, W, Q, a3, c3, a4, c4, AI, AJ, b3, QR, b4, o) || Exact;
  sg[b] = o.sigma;
  ta[b] = o.tau;
  const bool breaks = (o.sigma > con[b].tensile_strength) | (o.tau > con[b].shear_strength);
  br[b] = ok ? breaks : 2;
  const double keep = breaks ? 0.0 : 1.0;
  for (int k = 0; k < 3; ++k) {
    FJ[3 * b + k] = keep * o.fj[k];
    TI[3 * b + k] = keep * o.ti[k];
    TJ[3 * b + k] = keep * o.tj[k];
  }
  return ok;
}

void BondModel::pass(const ParticleStore& p, int nthreads) {
  const size_t m = size();
  force_j.resize(m);
  torque_i.resize(m);
  torque_j.resize(m);
  sigma.resize(m);
  tau.resize(m);
  broken.resize(m);
  const Vec3* x = p.position.data();
  const Vec3* v = p.velocity.data();
  const Vec3* w = p.angular_velocity.data();
  const Quat* q = p.orientation.data();
  const uint32_t* bi = i.data();
  const uint32_t* bj = j.data();
  const Vec3* ai = arm_i.data();
  const Vec3* aj = arm_j.data();
  const Quat* qr = q_ref.data();
  const double* len = length.data();
  const BondConstants* con = constants.data();
  Vec3* fj = force_j.data();
  Vec3* ti = torque_i.data();
  Vec3* tj = torque_j.data();
  double* sg = sigma.data();
  double* ta = tau.data();
  uint8_t* br = broken.data();
  // SIMD lanes over bonds (plain doubles, restrict pointers: the particle states are gathered);
  // the few bonds turned beyond the kernel's series are redone exactly, one by one.
  const double *X = x->data(), *V = v->data(), *W = w->data(), *Q = q->coeffs().data();
  const double *AI = ai->data(), *AJ = aj->data(), *QR = qr->coeffs().data();
  double *FJ = fj->data(), *TI = ti->data(), *TJ = tj->data();
  (void)len;
  double redo = 0.0;
  // without bond damping anywhere (the seed's scenes) the kernel skips the velocity loads
  const bool damped = damped_;
  // contiguous ranges of bonds per thread, split by the measured time (per-bond results: the split
  // does not change them)
  load_.fit(nthreads);
#pragma omp parallel reduction(max : redo) num_threads(nthreads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    const BusyTimer timer(load_, t);
    const size_t b0 = load_.first(t, m), b1 = load_.first(t + 1, m);
    if (damped) {
#pragma omp simd reduction(max : redo)
      for (size_t b = b0; b < b1; ++b)
        redo = std::max(redo, bond_slot<false, true>(b, bi, bj, con, X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sg, ta, br) ? 0.0 : 1.0);
    } else {
#pragma omp simd reduction(max : redo)
      for (size_t b = b0; b < b1; ++b)
        redo = std::max(redo, bond_slot<false, false>(b, bi, bj, con, X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sg, ta, br) ? 0.0 : 1.0);
    }
  }
  load_.adjust();
  if (redo > 0.0)
    for (size_t b = 0; b < m; ++b)
      if (br[b] == 2) bond_slot<true, true>(b, bi, bj, con, X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sg, ta, br);
}

size_t BondModel::commit_breaks(const ParticleStore& p, double time) {
  size_t count = 0;
  for (size_t b = 0; b < broken.size(); ++b) {
    if (!broken[b]) continue;
    BondBreak r;
    r.time = time;
    r.midpoint = 0.5 * (p.position[i[b]] + p.orientation[i[b]] * arm_i[b] + p.position[j[b]] + p.orientation[j[b]] * arm_j[b]);
    r.id_i = id_i[b];
    r.id_j = id_j[b];
    r.mode = break_mode(sigma[b], tau[b], values[b].tensile_strength, values[b].shear_strength);
    r.sigma = sigma[b];
    r.tau = tau[b];
    breaks_.push_back(r);
    ++count;
  }
  if (count) {
    std::vector<uint8_t> drop = broken;
    erase_flagged(drop);
    build_layout(p.size());
  }
  return count;
}

void BondModel::erase_flagged(const std::vector<uint8_t>& drop) {
  std::vector<uint32_t> kept;
  kept.reserve(size());
  for (size_t b = 0; b < size(); ++b)
    if (!drop[b]) kept.push_back(static_cast<uint32_t>(b));
  select(kept);
}

void BondModel::select(const std::vector<uint32_t>& from) {
  // a compaction (from[k] >= k, increasing) moves in place; any other order goes through a copy
  bool compaction = true;
  for (size_t k = 0; k < from.size() && compaction; ++k) compaction = from[k] >= k && (k == 0 || from[k] > from[k - 1]);
  const auto pick = [&](auto& a) {
    if (compaction) {
      for (size_t k = 0; k < from.size(); ++k)
        if (from[k] != k) a[k] = a[from[k]];
      a.resize(from.size());
      return;
    }
    std::remove_reference_t<decltype(a)> out(from.size());
    for (size_t k = 0; k < from.size(); ++k) out[k] = a[from[k]];
    a.swap(out);
  };
  pick(i);
  pick(j);
  pick(id_i);
  pick(id_j);
  pick(arm_i);
  pick(arm_j);
  pick(q_ref);
  pick(length);
  pick(values);
  pick(constants);
  const size_t k = from.size();
  force_j.resize(k);
  torque_i.resize(k);
  torque_j.resize(k);
  sigma.resize(k);
  tau.resize(k);
  broken.assign(k, 0);
}

void BondModel::reorder(const std::vector<uint32_t>& order) {
  std::vector<uint32_t> new_of(order.size());
  for (uint32_t k = 0; k < order.size(); ++k) new_of[order[k]] = k;
  for (size_t b = 0; b < size(); ++b) {
    i[b] = new_of[i[b]];
    j[b] = new_of[j[b]];
  }
  // bonds follow their particles' new order (by lower, then higher index), so that the pass
  // reads the particle arrays nearly in sequence and each thread's range of bonds touches mostly
  // its own particles; the order is a function of the state alone (reproducible, restartable)
  std::vector<uint32_t> by(size());
  for (uint32_t b = 0; b < by.size(); ++b) by[b] = b;
  const auto key = [&](uint32_t b) { return std::minmax(i[b], j[b]); };
  std::sort(by.begin(), by.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  select(by);
  build_layout(order.size());
}

size_t BondModel::remove_particles(const std::vector<uint8_t>& removed) {
  std::vector<uint32_t> new_of(removed.size());
  uint32_t k = 0;
  for (size_t a = 0; a < removed.size(); ++a) new_of[a] = removed[a] ? UINT32_MAX : k++;
  std::vector<uint8_t> drop(size(), 0);
  size_t dropped = 0;
  for (size_t b = 0; b < size(); ++b) {
    if (removed[i[b]] || removed[j[b]]) {
      drop[b] = 1;
      ++dropped;
    } else {
      i[b] = new_of[i[b]];
      j[b] = new_of[j[b]];
    }
  }
  erase_flagged(drop);
  build_layout(k);
  return dropped;
}

void BondModel::reindex(const ParticleStore& p) {
  std::unordered_map<int64_t, uint32_t> index;
  for (size_t k = 0; k < p.size(); ++k) index[p.id[k]] = static_cast<uint32_t>(k);
  for (size_t b = 0; b < size(); ++b) {
    auto a = index.find(id_i[b]), c = index.find(id_j[b]);
    if (a == index.end() || c == index.end())
      throw Error(fmt::format("bond {} joins particle ids {} and {}, but particle {} does not exist", b, id_i[b], id_j[b],
                              a == index.end() ? id_i[b] : id_j[b]));
    i[b] = a->second;
    j[b] = c->second;
  }
  build_layout(p.size());
}

void BondModel::build_layout(size_t n) {
  start_.assign(n + 1, 0);
  for (size_t b = 0; b < size(); ++b) {
    ++start_[i[b] + 1];
    ++start_[j[b] + 1];
  }
  for (size_t k = 0; k < n; ++k) start_[k + 1] += start_[k];
  entry_.resize(start_[n]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t b = 0; b < size(); ++b) {
    entry_[fill[i[b]]++] = static_cast<uint32_t>(b << 1);
    entry_[fill[j[b]]++] = static_cast<uint32_t>((b << 1) | 1u);
  }
}

double BondModel::energy(const ParticleStore& p) const {
  double e = 0;
  for (size_t b = 0; b < size(); ++b) {
    const uint32_t a = i[b], c = j[b];
    const BondReference ref{arm_i[b], arm_j[b], q_ref[b], length[b]};
    const BondKinematics s{p.position[a], p.position[c], p.velocity[a], p.velocity[c], p.angular_velocity[a], p.angular_velocity[c],
                           p.orientation[a], p.orientation[c]};
    BondResponse out;
    bond_response(constants[b], ref, s, out);
    e += out.energy;
  }
  return e;
}

double bond_gershgorin_row(const BondConstants& c, double mp, double ip, double ap, double mq, double iq, double aq) {
  const double kt = std::max(c.k_n, c.k_s), kr = std::max(c.k_t, c.k_b);
  const double trans = kt / mp + c.k_s * ap / std::sqrt(mp * ip) + kt / std::sqrt(mp * mq) + c.k_s * aq / std::sqrt(mp * iq);
  const double rot = (c.k_s * ap * ap + kr) / ip + c.k_s * ap / std::sqrt(ip * mp) + c.k_s * ap / std::sqrt(ip * mq) +
                     (c.k_s * ap * aq + kr) / std::sqrt(ip * iq);
  return std::max(trans, rot);
}

double BondModel::omega2_bound(const ParticleStore& p, std::string& what) const {
  // rows are sums over a particle's bonds; translational and rotational rows are bounded
  // together (their max), which over-estimates by at most a factor 2
  std::vector<double> row(p.size(), 0.0);
  for (size_t b = 0; b < size(); ++b) {
    const uint32_t a = i[b], c = j[b];
    const double ia = 1.0 / p.inv_inertia[a], ic = 1.0 / p.inv_inertia[c];
    const double aa = arm_i[b].norm(), ac = arm_j[b].norm();
    const double damp = values[b].damping;
    row[a] += damped_omega2(bond_gershgorin_row(constants[b], p.mass[a], ia, aa, p.mass[c], ic, ac), damp);
    row[c] += damped_omega2(bond_gershgorin_row(constants[b], p.mass[c], ic, ac, p.mass[a], ia, aa), damp);
  }
  double best = 0;
  size_t at = 0;
  for (size_t k = 0; k < row.size(); ++k)
    if (row[k] > best) {
      best = row[k];
      at = k;
    }
  if (best > 0)
    what = fmt::format("bonds of particle {} (R = {:.4g} m, {} bonds)", p.id[at], p.radius[at], start_.size() > at + 1 ? start_[at + 1] - start_[at] : 0);
  return best;
}

double BondModel::lambda_mean() const {
  if (empty()) return NAN;
  double s = 0;
  for (const auto& v : values) s += v.lambda;
  return s / static_cast<double>(size());
}

long BondModel::broken_count(BreakMode m) const {
  long c = 0;
  for (const auto& b : breaks_) c += b.mode == m;
  return c;
}

}  // namespace porescale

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
  s_.i.push_back(a);
  s_.j.push_back(b);
  s_.id_i.push_back(p.id[a]);
  s_.id_j.push_back(p.id[b]);
  s_.arm_i.push_back(r.arm_i);
  s_.arm_j.push_back(r.arm_j);
  s_.q_ref.push_back(r.q_ref);
  s_.length.push_back(r.length);
  s_.values.push_back(v);
  constants_.emplace_back();
  update_constants(p, size() - 1);
  ++made_;
}

void BondModel::restore(Arrays a, const ParticleStore& p, const std::string& where) {
  const size_t n = a.i.size();
  for (size_t len : {a.j.size(), a.id_i.size(), a.id_j.size(), a.arm_i.size(), a.arm_j.size(), a.q_ref.size(), a.length.size(), a.values.size()})
    if (len != n) throw Error(fmt::format("{}: the bond arrays differ in length ({} and {})", where, n, len));
  for (size_t k = 0; k < n; ++k) {
    if (a.i[k] >= p.size() || a.j[k] >= p.size())
      throw Error(fmt::format("{}: bond {} joins particle indices {} and {}, only {} particles", where, k, a.i[k], a.j[k], p.size()));
    if (p.id[a.i[k]] != a.id_i[k] || p.id[a.j[k]] != a.id_j[k])
      throw Error(fmt::format("{}: bond {} names particle ids {} and {}, but indices {} and {} hold ids {} and {}", where, k, a.id_i[k],
                              a.id_j[k], a.i[k], a.j[k], p.id[a.i[k]], p.id[a.j[k]]));
  }
  s_ = std::move(a);
  constants_.assign(n, BondConstants{});
  update_constants(p);
  force_j_.clear();
  torque_i_.clear();
  torque_j_.clear();
  sigma_.clear();
  tau_.clear();
  broken_.clear();
  build_layout(p.size());
}

void BondModel::update_constants(const ParticleStore& p, size_t b) {
  const uint32_t a = s_.i[b], c = s_.j[b];
  const BondValues& v = s_.values[b];
  const double mr = p.mass[a] * p.mass[c] / (p.mass[a] + p.mass[c]);
  const double ia = 1.0 / p.inv_inertia[a], ic = 1.0 / p.inv_inertia[c];
  constants_[b] = bond_constants(v.youngs, v.shear_modulus, v.lambda * 0.5 * (p.radius[a] + p.radius[c]), s_.length[b], v.damping, mr,
                                ia * ic / (ia + ic), v.bending_contribution, v.twist_contribution);
  constants_[b].tensile_strength = v.tensile_strength;
  constants_[b].shear_strength = v.shear_strength;
  const BondConstants& k = constants_[b];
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
  for (size_t b = 0; b < size(); ++b) existing.insert(std::minmax(s_.id_i[b], s_.id_j[b]));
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
// Returns false (and marks exact_due[b]) when Exact is off and the relative rotation is beyond
// the kernel's series, so that the bond is redone with Exact on.
template <bool Exact, bool Damped>
[[gnu::always_inline]] inline bool bond_slot(size_t b, const uint32_t* __restrict bi, const uint32_t* __restrict bj,
                                             const BondConstants* __restrict con, const double* __restrict X, const double* __restrict V,
                                             const double* __restrict W, const double* __restrict Q, const double* __restrict AI,
                                             const double* __restrict AJ, const double* __restrict QR, double* __restrict FJ,
                                             double* __restrict TI, double* __restrict TJ, double* __restrict sg, double* __restrict ta,
                                             uint8_t* __restrict br, uint8_t* __restrict due) {
  const int32_t a3 = 3 * static_cast<int32_t>(bi[b]), c3 = 3 * static_cast<int32_t>(bj[b]);
  const int32_t a4 = 4 * static_cast<int32_t>(bi[b]), c4 = 4 * static_cast<int32_t>(bj[b]);
  const int32_t b3 = 3 * static_cast<int32_t>(b), b4 = 4 * static_cast<int32_t>(b);
  BondResponse o;
  const bool ok = bond_kernel<Exact, Damped>(con[b], X, V, W, Q, a3, c3, a4, c4, AI, AJ, b3, QR, b4, o) || Exact;
  sg[b] = o.sigma;
  ta[b] = o.tau;
  const bool breaks = (o.sigma > con[b].tensile_strength) | (o.tau > con[b].shear_strength);
  br[b] = ok && breaks;
  due[b] = !ok;
  const double keep = breaks ? 0.0 : 1.0;
  for (int k = 0; k < 3; ++k) {
    FJ[3 * b + k] = keep * o.fj[k];
    TI[3 * b + k] = keep * o.ti[k];
    TJ[3 * b + k] = keep * o.tj[k];
  }
  return ok;
}

void BondModel::begin_pass(int nthreads) {
  const size_t m = size();
  force_j_.resize(m);
  torque_i_.resize(m);
  torque_j_.resize(m);
  sigma_.resize(m);
  tau_.resize(m);
  broken_.resize(m);
  exact_due_.resize(m);
  load_.fit(nthreads);
}

namespace {
// The pass's arrays as plain doubles (Vec3: three packed doubles, Quat: x, y, z, w); a cast, not
// ->data(), since an empty vector's data() is null.
template <class T>
const double* flat(const std::vector<T>& v) {
  return reinterpret_cast<const double*>(v.data());
}
template <class T>
double* flat(std::vector<T>& v) {
  return reinterpret_cast<double*>(v.data());
}
}  // namespace

bool BondModel::pass_range(const ParticleStore& p, size_t b0, size_t b1) {
  const uint32_t* bi = s_.i.data();
  const uint32_t* bj = s_.j.data();
  const BondConstants* con = constants_.data();
  double* sg = sigma_.data();
  double* ta = tau_.data();
  uint8_t* br = broken_.data();
  uint8_t* due = exact_due_.data();
  // SIMD lanes over bonds (plain doubles, restrict pointers: the particle states are gathered);
  // the few bonds turned beyond the kernel's series are redone exactly, one by one (finish_pass).
  const double *X = flat(p.position), *V = flat(p.velocity), *W = flat(p.angular_velocity), *Q = flat(p.orientation);
  const double *AI = flat(s_.arm_i), *AJ = flat(s_.arm_j), *QR = flat(s_.q_ref);
  double *FJ = flat(force_j_), *TI = flat(torque_i_), *TJ = flat(torque_j_);
  double redo = 0.0;
  // without bond damping anywhere (the seed's scenes) the kernel skips the velocity loads
  if (damped_) {
#pragma omp simd reduction(max : redo)
    for (size_t b = b0; b < b1; ++b)
      redo = std::max(redo, bond_slot<false, true>(b, bi, bj, con, X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sg, ta, br, due) ? 0.0 : 1.0);
  } else {
#pragma omp simd reduction(max : redo)
    for (size_t b = b0; b < b1; ++b)
      redo = std::max(redo, bond_slot<false, false>(b, bi, bj, con, X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sg, ta, br, due) ? 0.0 : 1.0);
  }
  return redo > 0.0;
}

bool BondModel::pass_share(const ParticleStore& p, size_t t) {
  const BusyTimer timer(load_, t);
  const size_t m = size();
  return pass_range(p, load_.first(t, m), load_.first(t + 1, m));
}

void BondModel::finish_pass(const ParticleStore& p, bool redo) {
  load_.adjust();
  if (!redo) return;
  const double *X = flat(p.position), *V = flat(p.velocity), *W = flat(p.angular_velocity), *Q = flat(p.orientation);
  const double *AI = flat(s_.arm_i), *AJ = flat(s_.arm_j), *QR = flat(s_.q_ref);
  double *FJ = flat(force_j_), *TI = flat(torque_i_), *TJ = flat(torque_j_);
  for (size_t b = 0; b < size(); ++b)
    if (exact_due_[b])
      bond_slot<true, true>(b, s_.i.data(), s_.j.data(), constants_.data(), X, V, W, Q, AI, AJ, QR, FJ, TI, TJ, sigma_.data(), tau_.data(),
                            broken_.data(), exact_due_.data());
}

void BondModel::pass(const ParticleStore& p, int nthreads) {
  // contiguous ranges of bonds per thread, split by the measured time (per-bond results: the split
  // does not change them)
  begin_pass(nthreads);
  bool redo = false;
#pragma omp parallel reduction(|| : redo) num_threads(nthreads)
  redo = pass_share(p, static_cast<size_t>(omp_get_thread_num())) || redo;
  finish_pass(p, redo);
}

size_t BondModel::commit_breaks(const ParticleStore& p, double time) {
  size_t count = 0;
  for (size_t b = 0; b < broken_.size(); ++b) {
    if (!broken_[b]) continue;
    BondBreak r;
    r.time = time;
    r.midpoint = 0.5 * (p.position[s_.i[b]] + p.orientation[s_.i[b]] * s_.arm_i[b] + p.position[s_.j[b]] + p.orientation[s_.j[b]] * s_.arm_j[b]);
    r.id_i = s_.id_i[b];
    r.id_j = s_.id_j[b];
    r.mode = break_mode(sigma_[b], tau_[b], s_.values[b].tensile_strength, s_.values[b].shear_strength);
    r.sigma = sigma_[b];
    r.tau = tau_[b];
    breaks_.push_back(r);
    ++count;
  }
  if (count) {
    std::vector<uint8_t> drop = broken_;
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
  pick(s_.i);
  pick(s_.j);
  pick(s_.id_i);
  pick(s_.id_j);
  pick(s_.arm_i);
  pick(s_.arm_j);
  pick(s_.q_ref);
  pick(s_.length);
  pick(s_.values);
  pick(constants_);
  const size_t k = from.size();
  force_j_.resize(k);
  torque_i_.resize(k);
  torque_j_.resize(k);
  sigma_.resize(k);
  tau_.resize(k);
  broken_.assign(k, 0);
}

void BondModel::reorder(const std::vector<uint32_t>& order) {
  std::vector<uint32_t> new_of(order.size());
  for (uint32_t k = 0; k < order.size(); ++k) new_of[order[k]] = k;
  for (size_t b = 0; b < size(); ++b) {
    s_.i[b] = new_of[s_.i[b]];
    s_.j[b] = new_of[s_.j[b]];
  }
  // bonds follow their particles' new order (by lower, then higher index), so that the pass
  // reads the particle arrays nearly in sequence and each thread's range of bonds touches mostly
  // its own particles; the order is a function of the state alone (reproducible, restartable)
  std::vector<uint32_t> by(size());
  for (uint32_t b = 0; b < by.size(); ++b) by[b] = b;
  const auto key = [&](uint32_t b) { return std::minmax(s_.i[b], s_.j[b]); };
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
    if (removed[s_.i[b]] || removed[s_.j[b]]) {
      drop[b] = 1;
      ++dropped;
    } else {
      s_.i[b] = new_of[s_.i[b]];
      s_.j[b] = new_of[s_.j[b]];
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
    auto a = index.find(s_.id_i[b]), c = index.find(s_.id_j[b]);
    if (a == index.end() || c == index.end())
      throw Error(fmt::format("bond {} joins particle ids {} and {}, but particle {} does not exist", b, s_.id_i[b], s_.id_j[b],
                              a == index.end() ? s_.id_i[b] : s_.id_j[b]));
    s_.i[b] = a->second;
    s_.j[b] = c->second;
  }
  build_layout(p.size());
}

void BondModel::build_layout(size_t n) {
  start_.assign(n + 1, 0);
  for (size_t b = 0; b < size(); ++b) {
    ++start_[s_.i[b] + 1];
    ++start_[s_.j[b] + 1];
  }
  for (size_t k = 0; k < n; ++k) start_[k + 1] += start_[k];
  entry_.resize(start_[n]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t b = 0; b < size(); ++b) {
    entry_[fill[s_.i[b]]++] = static_cast<uint32_t>(b << 1);
    entry_[fill[s_.j[b]]++] = static_cast<uint32_t>((b << 1) | 1u);
  }
}

double BondModel::energy(const ParticleStore& p) const {
  double e = 0;
  for (size_t b = 0; b < size(); ++b) {
    const uint32_t a = s_.i[b], c = s_.j[b];
    const BondReference ref{s_.arm_i[b], s_.arm_j[b], s_.q_ref[b], s_.length[b]};
    const BondKinematics s{p.position[a], p.position[c], p.velocity[a], p.velocity[c], p.angular_velocity[a], p.angular_velocity[c],
                           p.orientation[a], p.orientation[c]};
    BondResponse out;
    bond_response(constants_[b], ref, s, out);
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
    const uint32_t a = s_.i[b], c = s_.j[b];
    const double ia = 1.0 / p.inv_inertia[a], ic = 1.0 / p.inv_inertia[c];
    const double aa = s_.arm_i[b].norm(), ac = s_.arm_j[b].norm();
    const double damp = s_.values[b].damping;
    row[a] += damped_omega2(bond_gershgorin_row(constants_[b], p.mass[a], ia, aa, p.mass[c], ic, ac), damp);
    row[c] += damped_omega2(bond_gershgorin_row(constants_[b], p.mass[c], ic, ac, p.mass[a], ia, aa), damp);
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
  for (const auto& v : s_.values) s += v.lambda;
  return s / static_cast<double>(size());
}

long BondModel::broken_count(BreakMode m) const {
  long c = 0;
  for (const auto& b : breaks_) c += b.mode == m;
  return c;
}

}  // namespace porescale

// ContactLawImpl<Kernel>: the registered wrapper around a stateless kernel (linear.h,
// hertz_mindlin.h).  The pair pass is written once here for every kernel and inlines it.
#pragma once
#include <fmt/format.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <type_traits>
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>
#define PORESCALE_AVX512_COMPACT 1
#endif

#include "contact/contact_law.h"
#include "contact/granular_law.h"
#include "core/neighbor.h"

namespace porescale {

// The Rayleigh-wave time of the smallest spheres (below), the Hertz compositions' bound.
inline TimeScale rayleigh_time_scale(const ParticleStore& p, const MaterialTable& mats);

template <class Kernel>
class ContactLawImpl final : public ContactLaw {
 public:
  using Params = typename Kernel::Params;

  const char* name() const override { return Kernel::name; }
  std::vector<MaterialKey> material_keys() const override { return Kernel::material_keys(); }
  bool rolling_history() const override { return Kernel::rolling_history; }

  void set_materials(const MaterialTable& table) override {
    n_ = table.size();
    params_.resize(static_cast<size_t>(n_) * n_);
    // a sub-model coefficient that a material does not give takes its MaterialKey default
    std::vector<Material> m = table.all();
    for (Material& x : m)
      for (const MaterialKey& k : material_keys()) x.model.try_emplace(k.key, k.fallback);
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b) {
        params_[a * n_ + b] = Kernel::mix(m[a], m[b]);
        params_[a * n_ + b].min_normal = limit_damping_ ? 0.0 : -INFINITY;
      }
  }

  const Params& params(int a, int b) const { return params_[a * n_ + b]; }

  void contact(int a, int b, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) const override {
    Kernel::force(params(a, b), c, history, dt, out);
  }

  double energy(int a, int b, double overlap, double r_eff, double r_sum, const Vec3& history, const Vec3& rolling) const override {
    return overlap > 0.0 ? Kernel::energy(params(a, b), overlap, r_eff, r_sum, history, rolling) : 0.0;
  }

  void prepare_pairs(const ParticleStore& p, PairList& pl, int nthreads) const override {
    pl.active.resize(pl.size() + 8 * (static_cast<size_t>(nthreads) + 1));  // + slack of the SIMD compaction
    pl.active_out.resize(9 * kBlock * static_cast<size_t>(nthreads));
    // (the neighbour build carries the springs over; a list made without them starts them at zero)
    if (Kernel::rolling_history && pl.rolling.size() != pl.size()) pl.rolling.resize(pl.size(), Vec3::Zero());
    if (nthreads > 1) {
      // (re-partitioned only here, before the pass: the gather reads the split this pass used)
      if (!pl.partitioned(p.size(), nthreads)) pl.partition(p.position.data(), p.radius.data(), p.size(), nthreads);
      else pl.rebalance(p.position.data(), p.radius.data(), p.size());
    }
  }

  double pair_share(const ParticleStore& p, PairList& pl, double dt, Vec3* sf, Vec3* st, size_t t) const override {
    return pair_loop<false>(p, pl, dt, sf, st, t);
  }

  // A cheap compaction of the touching pairs, then their forces in SIMD lanes (touching_forces),
  // block by block, each block scattered in pair order (forces_and_scatter).  Each pair's
  // arithmetic is the same on every path and thread.  Scatter (one thread): all pairs, straight
  // into the particles.  Otherwise thread t's share (prepare_pairs first): the pairs of the
  // particles it owns (pl.owner_start, balanced by time): compaction, forces, then the scatter
  // into its own particles in pair order; pairs touching a boundary particle (one that a lower
  // thread's pairs reach) also keep their results in the per-pair arrays, from which the gather
  // sums those particles in the same order.
  template <bool Scatter>
  double pair_loop(const ParticleStore& p, PairList& pl, double dt, Vec3* sf, Vec3* st, size_t t = 0) const {
    const Vec3* x = p.position.data();
    const double* r = p.radius.data();
    const uint32_t* pi = pl.i.data();
    const uint32_t* pj = pl.j.data();
    Vec3* hist = pl.history.data();
    // the rolling springs, kept only for a law with a rolling history (null otherwise; sized by prepare_pairs)
    Vec3* roll = Kernel::rolling_history ? pl.rolling.data() : nullptr;
    uint8_t* touch = pl.touching.data();
    uint32_t* active = pl.active.data();
    // (Vec3 is three packed doubles; a cast, not ->data(), since an empty list's data() is null)
    const PassArrays arrays{pi, pj, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(p.velocity.data()),
                            reinterpret_cast<const double*>(p.angular_velocity.data()), r, p.mass.data(), p.material.data(),
                            reinterpret_cast<double*>(hist), reinterpret_cast<double*>(roll), sf, st, pl.force.data(),
                            pl.torque_i.data(), pl.torque_j.data()};
    if constexpr (Scatter) {
      const size_t count = compact_range(0, pl.size(), pi, pj, x, r, active, touch, hist, roll, arrays.f, arrays.ti, arrays.tj);
      return forces_and_scatter<false>(arrays, active, count, pl.active_out.data(), dt, 0, nullptr);
    } else {
      const uint32_t* own = pl.owner_start.data();
      const size_t k0 = pl.start[own[t]], k1 = pl.start[own[t + 1]];
      uint32_t* mine = active + k0 + 8 * t;  // each share has its own slack
      const size_t count = compact_range(k0, k1, pi, pj, x, r, mine, touch, hist, roll, arrays.f, arrays.ti, arrays.tj);
      return forces_and_scatter<true>(arrays, mine, count, pl.active_out.data() + 9 * kBlock * t, dt, own[t + 1], pl.boundary.data());
    }
  }

  double pair_pass(const ParticleStore& p, PairList& pl, double dt, Vec3* force, Vec3* torque, int nthreads) const override {
    prepare_pairs(p, pl, nthreads);
    if (nthreads == 1) return pair_loop<true>(p, pl, dt, force, torque);
    double worst = 0.0;
#pragma omp parallel reduction(max : worst) num_threads(nthreads)
    {
      const size_t t = static_cast<size_t>(omp_get_thread_num());
      const BusyTimer timer(pl.load, t);
      worst = pair_loop<false>(p, pl, dt, force, torque, t);
    }
    return worst;
  }

  // Touching pairs are computed in blocks whose 9 output planes (force on i, torques on i and j)
  // stay in L1 and are scattered right away.
  static constexpr size_t kBlock = 256;
  struct PassArrays {
    const uint32_t* pi;
    const uint32_t* pj;
    const double *X, *V, *W, *r, *mass;
    const int32_t* mat;
    double* H;
    double* HR;             // rolling springs (null unless the law keeps them)
    Vec3 *sf, *st;          // particle force and torque
    Vec3 *f, *ti, *tj;      // per-pair results (threaded: pairs of boundary particles)
  };

  // Forces of the touching pairs active[0, count), added to the particles in pair order: to i, and
  // to j when j < pend (Threaded; j beyond belongs to a higher thread and is gathered); pairs with a
  // boundary particle also go to the per-pair arrays.  Returns the largest overlap / smaller radius.
  template <bool Threaded>
  double forces_and_scatter(const PassArrays& A, const uint32_t* active, size_t count, double* buf, double dt, uint32_t pend,
                            const uint8_t* boundary) const {
    double worst = 0.0;
    for (size_t a0 = 0; a0 < count; a0 += kBlock) {
      const size_t nb = std::min(kBlock, count - a0);
      worst = std::max(worst, touching_forces(active + a0, nb, A.pi, A.pj, A.X, A.V, A.W, A.r, A.mass, A.mat, A.H, A.HR, buf, kBlock, dt));
      for (size_t a = 0; a < nb; ++a) {
        const uint32_t k = active[a0 + a];
        const double* o = buf + a;
        const uint32_t i = A.pi[k], j = A.pj[k];
        const Vec3 fo(o[0], o[kBlock], o[2 * kBlock]), tqi(o[3 * kBlock], o[4 * kBlock], o[5 * kBlock]),
            tqj(o[6 * kBlock], o[7 * kBlock], o[8 * kBlock]);
        A.sf[i] += fo;
        A.st[i] += tqi;
        if (!Threaded || j < pend) {
          A.sf[j] -= fo;
          A.st[j] += tqj;
        }
        if (Threaded && (boundary[i] | boundary[j])) {
          A.f[k] = fo;
          A.ti[k] = tqi;
          A.tj[k] = tqj;
        }
      }
    }
    return worst;
  }

  // Lists the touching pairs of [k0, k1) in `active` (pair order) and returns their count; marks
  // touch[k], and a pair that just stopped touching has its outputs and history cleared.  With
  // AVX-512 eight pairs at a time (gathers, a register compress); `active` needs 8 slots of slack.
  // The same test, |x_i - x_j|^2 < (R_i + R_j)^2 summed in the same order, on either path.
  static size_t compact_range(size_t k0, size_t k1, const uint32_t* pi, const uint32_t* pj, const Vec3* x, const double* r,
                              uint32_t* active, uint8_t* touch, Vec3* hist, Vec3* roll, Vec3* f, Vec3* ti, Vec3* tj) {
    size_t count = 0, k = k0;
#if PORESCALE_AVX512_COMPACT
    const double* X = x->data();
    // (the masked form: GCC 12 warns that the plain gather's pass-through register is uninitialised)
    const auto gather = [](__m256i idx, const double* base) {
      return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, idx, base, 8);
    };
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m128i one = _mm_set1_epi8(1);
    for (; k + 8 <= k1; k += 8) {
      const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pi + k));
      const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pj + k));
      const __m256i i3 = _mm256_add_epi32(_mm256_add_epi32(vi, vi), vi);
      const __m256i j3 = _mm256_add_epi32(_mm256_add_epi32(vj, vj), vj);
      const __m512d dx = _mm512_sub_pd(gather(i3, X), gather(j3, X));
      const __m512d dy = _mm512_sub_pd(gather(i3, X + 1), gather(j3, X + 1));
      const __m512d dz = _mm512_sub_pd(gather(i3, X + 2), gather(j3, X + 2));
      const __m512d rs = _mm512_add_pd(gather(vi, r), gather(vj, r));
      const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
      const __mmask8 now = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
      const __m256i kk = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(active + count), _mm256_maskz_compress_epi32(now, kk));
      count += static_cast<size_t>(__builtin_popcount(now));
      const __m128i was = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(touch + k));
      const __m128i is = _mm_maskz_mov_epi8(now, one);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(touch + k), is);
      unsigned stopped = _mm_cmpgt_epi8_mask(was, is) & 0xffu;
      while (stopped) {
        const size_t q = k + static_cast<size_t>(__builtin_ctz(stopped));
        stopped &= stopped - 1;
        clear(q, hist, roll, f, ti, tj);
      }
    }
#endif
    for (; k < k1; ++k) {
      const uint32_t i = pi[k], j = pj[k];
      const double dx = x[i].x() - x[j].x(), dy = x[i].y() - x[j].y(), dz = x[i].z() - x[j].z();
      const double rs = r[i] + r[j];
      const bool touching = (dx * dx + dy * dy) + dz * dz < rs * rs;
      active[count] = static_cast<uint32_t>(k);
      if (!touching && touch[k]) clear(k, hist, roll, f, ti, tj);
      touch[k] = touching;
      count += touching;
    }
    return count;
  }

  static void clear(size_t k, Vec3* hist, Vec3* roll, Vec3* f, Vec3* ti, Vec3* tj) {
    hist[k].setZero();
    if (roll) roll[k].setZero();
    f[k].setZero();
    ti[k].setZero();
    tj[k].setZero();
  }

  // Forces of `n` touching pairs (indices in `active`), written as 9 planes `stride` apart (force
  // on i, torque on i, torque on j; plane-wise so that the lanes store contiguously); updates their
  // spring history.  Plain doubles and restrict
  // pointers so that the compiler runs it in SIMD lanes (AVX-512 gathers at -march=native); each
  // lane does exactly the scalar arithmetic, so results do not depend on the vector width.  With
  // several materials the parameter lookup per pair keeps the loop scalar.
  double touching_forces(const uint32_t* __restrict active, size_t n, const uint32_t* __restrict pi, const uint32_t* __restrict pj,
                         const double* __restrict X, const double* __restrict V, const double* __restrict W,
                         const double* __restrict r, const double* __restrict mass, const int32_t* __restrict mat,
                         double* __restrict H, double* __restrict HR, double* __restrict out, size_t stride, double dt) const {
    double worst = 0.0;
    if (n_ == 1) {
      const Params prm = params_[0];
#pragma omp simd reduction(max : worst)
      for (size_t a = 0; a < n; ++a)
        worst = std::max(worst, one_pair(prm, active[a], pi, pj, X, V, W, r, mass, H, HR, out + a, stride, dt));
    } else {
      for (size_t a = 0; a < n; ++a) {
        const uint32_t k = active[a];
        const Params& prm = params(mat[pi[k]], mat[pj[k]]);
        worst = std::max(worst, one_pair(prm, k, pi, pj, X, V, W, r, mass, H, HR, out + a, stride, dt));
      }
    }
    return worst;
  }

  // One touching pair k; returns its overlap / smaller radius.
  [[gnu::always_inline]] static inline double one_pair(const Params& prm, uint32_t k, const uint32_t* __restrict pi,
                                                       const uint32_t* __restrict pj, const double* __restrict X,
                                                       const double* __restrict V, const double* __restrict W,
                                                       const double* __restrict r, const double* __restrict mass,
                                                       double* __restrict H, [[maybe_unused]] double* __restrict HR,
                                                       double* __restrict o, size_t s, double dt) {
    // 32-bit signed indices, so that the lanes gather with 32-bit offsets (limit: 7e8 particles/pairs)
    const int32_t i = static_cast<int32_t>(pi[k]), j = static_cast<int32_t>(pj[k]);
    const int32_t i3 = 3 * i, j3 = 3 * j, k3 = 3 * static_cast<int32_t>(k);
    const double dx = X[i3] - X[j3], dy = X[i3 + 1] - X[j3 + 1], dz = X[i3 + 2] - X[j3 + 2];
    const double ri = r[i], rj = r[j], rs = ri + rj;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double overlap = rs - dist;
    const double mi = mass[i], mj = mass[j];
    const double ai = ri - 0.5 * overlap, aj = rj - 0.5 * overlap;  // lever arms
    // v_rel = v_i - v_j - (a_i w_i + a_j w_j) x n
    const double cx = ai * W[i3] + aj * W[j3], cy = ai * W[i3 + 1] + aj * W[j3 + 1],
                 cz = ai * W[i3 + 2] + aj * W[j3 + 2];
    const double vx = V[i3] - V[j3] - (cy * nz - cz * ny);
    const double vy = V[i3 + 1] - V[j3 + 1] - (cz * nx - cx * nz);
    const double vz = V[i3 + 2] - V[j3 + 2] - (cx * ny - cy * nx);
    double hx = H[k3], hy = H[k3 + 1], hz = H[k3 + 2];
    double hr[3] = {0.0, 0.0, 0.0};
    if constexpr (Kernel::rolling_history) hr[0] = HR[k3], hr[1] = HR[k3 + 1], hr[2] = HR[k3 + 2];
    double f[3], ti[3], tj[3], fn;
    contact_tail<Kernel>(prm, overlap, ri * rj / rs, rs, mi * mj / (mi + mj), dt, nx, ny, nz, vx, vy, vz, W[i3] - W[j3], W[i3 + 1] - W[j3 + 1],
                         W[i3 + 2] - W[j3 + 2], ai, aj, hx, hy, hz, hr, f, ti, tj, fn);
    H[k3] = hx;
    H[k3 + 1] = hy;
    H[k3 + 2] = hz;
    if constexpr (Kernel::rolling_history) HR[k3] = hr[0], HR[k3 + 1] = hr[1], HR[k3 + 2] = hr[2];
    for (int c = 0; c < 3; ++c) {
      o[c * s] = f[c];
      o[(3 + c) * s] = ti[c];
      o[(6 + c) * s] = tj[c];
    }
    return overlap / std::min(ri, rj);
  }

  // Wall contacts of candidates [c0, c1): the touching ones listed (a candidate that stopped
  // touching has its results and history cleared), then their forces in SIMD lanes with one
  // material (as touching_forces).
  double wall_pass(const ParticleStore& p, int wall_material, const WallBatch& b, size_t c0, size_t c1, Vec3* history,
                   Vec3* rolling, double dt) const override {
    const double* X = p.position.data()->data();
    const double* V = p.velocity.data()->data();
    const double* W = p.angular_velocity.data()->data();
    const double* r = p.radius.data();
    const double* mass = p.mass.data();
    double* H = history->data();
    double* HR = Kernel::rolling_history ? rolling->data() : nullptr;
    const WallBatch B = b;  // a local copy: the flag stores (uint8_t) cannot alias its pointers
    uint32_t* active = B.active + c0;
    size_t count = 0;
    for (size_t c = c0; c < c1; ++c) {
      const uint32_t q = B.particle[c];
      const bool touching = B.reach[c] && B.dist[c] < r[q];
      if (!touching && B.touch[c]) {
        B.fx[c] = B.fy[c] = B.fz[c] = B.tx[c] = B.ty[c] = B.tz[c] = B.normal[c] = B.stiffness[c] = 0.0;
        history[q].setZero();
        if (Kernel::rolling_history) rolling[q].setZero();
      }
      B.touch[c] = touching;
      active[count] = static_cast<uint32_t>(c);
      count += touching;
    }
    double worst = 0.0;
    if (n_ == 1) {
      const Params prm = params_[0];
#pragma omp simd reduction(max : worst)
      for (size_t a = 0; a < count; ++a) worst = std::max(worst, one_wall(prm, active[a], B, X, V, W, r, mass, H, HR, dt));
    } else {
      const int32_t* mat = p.material.data();
      for (size_t a = 0; a < count; ++a)
        worst = std::max(worst, one_wall(params(mat[B.particle[active[a]]], wall_material), active[a], B, X, V, W, r, mass, H, HR, dt));
    }
    return worst;
  }

  // One touching wall candidate c; returns its overlap / radius.  The arithmetic of contact() on
  // the ContactInput the engine used to build per contact, operation for operation.
  [[gnu::always_inline]] static inline double one_wall(const Params& prm, uint32_t c, const WallBatch& b, const double* __restrict X,
                                                        const double* __restrict V, const double* __restrict W,
                                                        const double* __restrict r, const double* __restrict mass,
                                                        double* __restrict H, [[maybe_unused]] double* __restrict HR, double dt) {
    const int32_t q = static_cast<int32_t>(b.particle[c]), q3 = 3 * q;
    const double rq = r[q];
    const double overlap = rq - b.dist[c];
    const double nx = b.nx[c], ny = b.ny[c], nz = b.nz[c];
    const double a = rq - 0.5 * overlap;  // lever arm
    // v_rel = v - a (w x n) - v_surface
    const double wx = W[q3], wy = W[q3 + 1], wz = W[q3 + 2];
    const double cx = wy * nz - wz * ny, cy = wz * nx - wx * nz, cz = wx * ny - wy * nx;
    const double vx = (V[q3] - a * cx) - b.vsx[c], vy = (V[q3 + 1] - a * cy) - b.vsy[c], vz = (V[q3 + 2] - a * cz) - b.vsz[c];
    double hx = H[q3], hy = H[q3 + 1], hz = H[q3 + 2];
    double hr[3] = {0.0, 0.0, 0.0};
    if constexpr (Kernel::rolling_history) hr[0] = HR[q3], hr[1] = HR[q3 + 1], hr[2] = HR[q3 + 2];
    double f[3], ti[3], tj[3], fn;
    const ContactCoefficients cc =
        contact_tail<Kernel>(prm, overlap, rq, 2.0 * rq, mass[q], dt, nx, ny, nz, vx, vy, vz, wx, wy, wz, a, 0.0, hx, hy, hz, hr, f, ti, tj, fn);
    H[q3] = hx;
    H[q3 + 1] = hy;
    H[q3 + 2] = hz;
    if constexpr (Kernel::rolling_history) HR[q3] = hr[0], HR[q3 + 1] = hr[1], HR[q3 + 2] = hr[2];
    b.fx[c] = f[0];
    b.fy[c] = f[1];
    b.fz[c] = f[2];
    b.tx[c] = ti[0];
    b.ty[c] = ti[1];
    b.tz[c] = ti[2];
    b.normal[c] = fn;
    // a wall displacement ds in one step changes this contact's force by (k_N + d_N/dt) ds
    b.stiffness[c] = cc.s_n + (dt > 0.0 ? cc.d_n / dt : 0.0);
    return overlap / rq;
  }

  // The law's own time scale where it has one (has_own_time_scale: defined in its .cpp, e.g. the
  // linear law's); a composition on normal::Hertz takes the shorter of the Rayleigh time of its
  // smallest spheres (rayleigh_time_scale) and generic_time_scale; any other generic_time_scale.
  TimeScale time_scale(const ParticleStore& p, const MaterialTable& materials, const std::vector<int>& wall_materials,
                       double max_overlap_fraction) const override {
    if constexpr (has_own_time_scale<Kernel>) {
      return own_time_scale(p, materials, wall_materials, max_overlap_fraction);
    } else if constexpr (std::is_same_v<typename Kernel::normal_model, normal::Hertz>) {
      // on a tie the Rayleigh time names the limit
      const TimeScale rayleigh = rayleigh_time_scale(p, materials);
      const TimeScale stiff = generic_time_scale(p, materials, wall_materials, max_overlap_fraction, "Hertz");
      return stiff.time < rayleigh.time ? stiff : rayleigh;
    } else {
      return generic_time_scale(p, materials, wall_materials, max_overlap_fraction);
    }
  }
  TimeScale own_time_scale(const ParticleStore& p, const MaterialTable& materials, const std::vector<int>& wall_materials,
                           double max_overlap_fraction) const;
  // Any composition: the half period pi / omega of the stiffest mode (normal, k_N/m*, and
  // tangential-rotational, k_T (1/m* + R_i^2/I_i + R_j^2/I_j)) at the largest overlap the run
  // accepts, over the smallest and largest sphere of every material pair and the walls, shortened
  // by the dashpot (explicit Verlet on a damped oscillator is stable for omega dt < 2 (sqrt(1 +
  // zeta^2) - zeta), zeta = Damping::ratio).
  // `label` names the law in TimeScale::limit (default: its registered name).
  TimeScale generic_time_scale(const ParticleStore& p, const MaterialTable& mats, const std::vector<int>& wall_materials,
                               double max_overlap_fraction, const char* label = Kernel::name) const;

 private:
  int n_ = 0;
  std::vector<Params> params_;
};

// Smallest and largest radius and smallest mass for each material present.
struct MaterialExtremes {
  std::vector<double> r_min, r_max, m_min;
  std::vector<uint8_t> present;
  MaterialExtremes(const ParticleStore& p, int nmat) : r_min(nmat, INFINITY), r_max(nmat, 0.0), m_min(nmat, INFINITY), present(nmat, 0) {
    for (size_t k = 0; k < p.size(); ++k) {
      const int a = p.material[k];
      r_min[a] = std::min(r_min[a], p.radius[k]);
      r_max[a] = std::max(r_max[a], p.radius[k]);
      m_min[a] = std::min(m_min[a], p.mass[k]);
      present[a] = 1;
    }
  }
};

// Two spheres of radii ra (material a) and rb (material b), or a sphere and a wall (infinite mass
// and radius), as the time scales consider them: masses, m*, R*, R_i + R_j and the rotational
// factor 1/m* + R_i^2/I_i + R_j^2/I_j of the tangential-rotational mode.
struct ContactBodies {
  double m_a, m_b, m_eff, r_eff, r_sum, rot;
  ContactBodies(const MaterialTable& mats, int a, int b, double ra, double rb, bool wall)
      : m_a(mats[a].density * 4.0 / 3.0 * M_PI * ra * ra * ra),
        m_b(wall ? INFINITY : mats[b].density * 4.0 / 3.0 * M_PI * rb * rb * rb),
        m_eff(wall ? m_a : m_a * m_b / (m_a + m_b)),
        r_eff(wall ? ra : ra * rb / (ra + rb)),
        r_sum(wall ? 2.0 * ra : ra + rb),
        rot(1.0 / m_eff + 2.5 / m_a + (wall ? 0.0 : 2.5 / m_b)) {}
};

template <class Kernel>
TimeScale ContactLawImpl<Kernel>::generic_time_scale(const ParticleStore& p, const MaterialTable& mats, const std::vector<int>& wall_materials,
                                                     double max_overlap_fraction, const char* label) const {
  const MaterialExtremes ex(p, mats.size());
  TimeScale ts;
  ts.time = INFINITY;
  ts.limit = "no contacts possible";
  for (int a = 0; a < mats.size(); ++a) {
    if (!ex.present[a]) continue;
    const auto consider = [&](int b, double rb, bool wall) {
      const double ra = ex.r_min[a];
      const ContactBodies k(mats, a, b, ra, rb, wall);
      const Params& q = params(a, b);
      const ContactCoefficients c = Kernel::coefficients(q, max_overlap_fraction * ra, k.r_eff, k.r_sum, k.m_eff);
      double w2 = std::max(c.s_n / k.m_eff, c.k_t * k.rot);
      if constexpr (Kernel::rolling_history) {
        // the rolling spring's mode k_r (1/I_a + 1/I_b), I = 2/5 m R^2
        const double k_r = Kernel::rolling_model::rotational_stiffness(q.rolling, c.k_t, k.r_eff);
        w2 = std::max(w2, k_r * (2.5 / (k.m_a * ra * ra) + (wall ? 0.0 : 2.5 / (k.m_b * rb * rb))));
      }
      const double zeta = Kernel::damping_model::ratio(q.damping);
      const double t = M_PI / std::sqrt(w2) * (std::sqrt(1.0 + zeta * zeta) - zeta);
      if (t < ts.time) {
        ts.time = t;
        ts.limit = fmt::format("{} stiffness at overlap {:.3g} R, material '{}' (R = {:.4g} m)", label, max_overlap_fraction, mats[a].name, ra);
      }
    };
    for (int b = 0; b < mats.size(); ++b)
      if (ex.present[b]) {
        consider(b, ex.r_min[b], false);
        consider(b, ex.r_max[b], false);
      }
    for (int wm : wall_materials) consider(wm, 0.0, true);
  }
  return ts;
}

// The Rayleigh-wave time of the smallest sphere of each material present, T_R = pi R sqrt(rho / G) /
// (0.1631 nu + 0.8766), G = E / (2 (1 + nu)) (as LIGGGHTS' check/timestep/gran).
inline TimeScale rayleigh_time_scale(const ParticleStore& p, const MaterialTable& mats) {
  const MaterialExtremes ex(p, mats.size());
  TimeScale ts;
  ts.time = INFINITY;
  ts.limit = "no contacts possible";
  for (int a = 0; a < mats.size(); ++a) {
    if (!ex.present[a]) continue;
    const Material& ma = mats[a];
    const double shear = ma.youngs / (2.0 * (1.0 + ma.poisson));
    const double t_r = M_PI * ex.r_min[a] * std::sqrt(ma.density / shear) / (0.1631 * ma.poisson + 0.8766);
    if (t_r < ts.time) {
      ts.time = t_r;
      ts.limit = fmt::format("Rayleigh time of the smallest sphere (R = {:.4g} m) of material '{}'", ex.r_min[a], ma.name);
    }
  }
  return ts;
}

// Registers the composition `Law` (a GranularLaw with a `name`) in the contact-law registry;
// a sub-model's header or .cpp does this for the compositions it offers:
//   static const bool registered = register_granular_law<MyLaw>();
template <class Law>
bool register_granular_law() {
  ContactLawRegistry::instance().add(Law::name, [] { return std::make_unique<ContactLawImpl<Law>>(); });
  return true;
}

}  // namespace porescale

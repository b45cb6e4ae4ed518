// ContactLawImpl<Kernel>: the registered wrapper around a stateless kernel (linear.h,
// hertz_mindlin.h).  The pair pass is written once here for every kernel and inlines it.
#pragma once
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "contact/contact_law.h"
#include "core/neighbor.h"

namespace porescale {

template <class Kernel>
class ContactLawImpl final : public ContactLaw {
 public:
  using Params = typename Kernel::Params;

  const char* name() const override { return Kernel::name; }

  void set_materials(const MaterialTable& m) override {
    n_ = m.size();
    params_.resize(static_cast<size_t>(n_) * n_);
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b) params_[a * n_ + b] = Kernel::mix(m[a], m[b]);
  }

  const Params& params(int a, int b) const { return params_[a * n_ + b]; }

  void contact(int a, int b, const ContactInput& c, Vec3& history, double dt, ContactOutput& out) const override {
    Kernel::force(params(a, b), c, history, dt, out);
  }

  double energy(int a, int b, double overlap, double r_eff, double r_sum, const Vec3& history) const override {
    return overlap > 0.0 ? Kernel::energy(params(a, b), overlap, r_eff, r_sum, history) : 0.0;
  }

  double pair_pass(const ParticleStore& p, PairList& pl, double dt, Vec3* force, Vec3* torque) const override {
    return force ? pair_loop<true>(p, pl, dt, force, torque) : pair_loop<false>(p, pl, dt, nullptr, nullptr);
  }

  template <bool Scatter>
  double pair_loop(const ParticleStore& p, PairList& pl, double dt, Vec3* sf, Vec3* st) const {
    const size_t m = pl.size();
    const Vec3* x = p.position.data();
    const Vec3* v = p.velocity.data();
    const Vec3* w = p.angular_velocity.data();
    const double* r = p.radius.data();
    const double* mass = p.mass.data();
    const int32_t* mat = p.material.data();
    const uint32_t* pi = pl.i.data();
    const uint32_t* pj = pl.j.data();
    Vec3* hist = pl.history.data();
    Vec3* f = pl.force.data();
    Vec3* ti = pl.torque_i.data();
    Vec3* tj = pl.torque_j.data();
    uint8_t* touch = pl.touching.data();
    const bool one_material = n_ == 1;
    double worst = 0.0;
#pragma omp parallel for schedule(static) reduction(max : worst) if (!Scatter)
    for (size_t k = 0; k < m; ++k) {
      const uint32_t i = pi[k], j = pj[k];
      const Vec3 d = x[i] - x[j];
      const double rs = r[i] + r[j];
      const double dist2 = d.squaredNorm();
      if (dist2 >= rs * rs) {
        if (!touch[k]) continue;  // outputs and history are already zero
        touch[k] = 0;
        hist[k].setZero();
        f[k].setZero();  // also on the scatter path, in case a later step runs threaded
        ti[k].setZero();
        tj[k].setZero();
        continue;
      }
      const double dist = std::sqrt(dist2);
      ContactInput c;
      c.normal = d * (1.0 / dist);
      c.overlap = rs - dist;
      c.r_sum = rs;
      // R* = R_i R_j / (R_i + R_j) and m* = m_i m_j / (m_i + m_j) with one division
      const double msum = mass[i] + mass[j];
      const double inv = 1.0 / (rs * msum);
      c.r_eff = r[i] * r[j] * msum * inv;
      c.m_eff = mass[i] * mass[j] * rs * inv;
      const double ai = r[i] - 0.5 * c.overlap, aj = r[j] - 0.5 * c.overlap;  // lever arms
      c.v_rel = v[i] - v[j] - (ai * w[i] + aj * w[j]).cross(c.normal);
      ContactOutput out;
      Kernel::force(one_material ? params_[0] : params(mat[i], mat[j]), c, hist[k], dt, out);
      const Vec3 nxt = c.normal.cross(out.tangential);
      if constexpr (Scatter) {
        sf[i] += out.force;
        sf[j] -= out.force;
        st[i] += -ai * nxt;
        st[j] += -aj * nxt;
      } else {
        f[k] = out.force;
        ti[k] = -ai * nxt;
        tj[k] = -aj * nxt;
      }
      touch[k] = 1;
      worst = std::max(worst, c.overlap / std::min(r[i], r[j]));
    }
    return worst;
  }

  TimeScale time_scale(const ParticleStore& p, const MaterialTable& materials, const std::vector<int>& wall_materials,
                       double max_overlap_fraction) const override;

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

}  // namespace porescale

#include "contact/hertz_mindlin.h"

#include "contact/contact_law_impl.h"

namespace porescale {

// Time scale of the Hertz law: the Rayleigh-wave time of the smallest sphere of each material,
// T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766) (as LIGGGHTS' check/timestep/gran), or the half
// period pi sqrt(m* / S) of the normal and tangential-rotational modes at the largest overlap the
// run accepts (max_overlap_fraction * R), shortened by the dashpot as for the linear law
// (damping ratio sqrt(5/6) |beta|), whichever is shorter.
template <>
TimeScale ContactLawImpl<HertzMindlin>::time_scale(const ParticleStore& p, const MaterialTable& mats,
                                                   const std::vector<int>& wall_materials, double max_overlap_fraction) const {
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
    auto consider = [&](int b, double rb, bool wall) {
      const double ra = ex.r_min[a];
      const double m_a = ma.density * 4.0 / 3.0 * M_PI * ra * ra * ra;
      const double m_b = wall ? INFINITY : mats[b].density * 4.0 / 3.0 * M_PI * rb * rb * rb;
      const double m_eff = wall ? m_a : m_a * m_b / (m_a + m_b);
      const double r_eff = wall ? ra : ra * rb / (ra + rb);
      const double delta = max_overlap_fraction * ra;
      const Params& q = params(a, b);
      const double s_n = 2.0 * q.youngs_eff * std::sqrt(r_eff * delta);
      const double s_t = 8.0 * q.shear_eff * std::sqrt(r_eff * delta);
      const double rot = 1.0 / m_eff + 2.5 / m_a + (wall ? 0.0 : 2.5 / m_b);
      const double w2 = std::max(s_n / m_eff, s_t * rot);
      const double zeta = std::sqrt(5.0 / 6.0) * std::abs(q.beta);
      const double t = M_PI / std::sqrt(w2) * (std::sqrt(1.0 + zeta * zeta) - zeta);
      if (t < ts.time) {
        ts.time = t;
        ts.limit = fmt::format("Hertz stiffness at overlap {:.3g} R, material '{}' (R = {:.4g} m)", max_overlap_fraction, ma.name, ra);
      }
    };
    for (int b = 0; b < mats.size(); ++b)
      if (ex.present[b]) { consider(b, ex.r_min[b], false); consider(b, ex.r_max[b], false); }
    for (int wm : wall_materials) consider(wm, 0.0, true);
  }
  return ts;
}

static const bool registered = [] {
  ContactLawRegistry::instance().add(HertzMindlin::name, [] { return std::make_unique<ContactLawImpl<HertzMindlin>>(); });
  return true;
}();

}  // namespace porescale

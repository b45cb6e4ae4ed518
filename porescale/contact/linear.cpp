#include "contact/linear.h"

#include "contact/contact_law_impl.h"

namespace porescale {

// Critical time of the linear law: the contact half period pi / omega of the stiffest mode, over
// the pairs (smallest, smallest) and (smallest, largest) of every material pair and the walls,
// shortened by the dashpot: explicit Verlet on a damped oscillator is stable for
// omega dt < 2 (sqrt(1 + zeta^2) - zeta), so T = (pi / omega)(sqrt(1 + zeta^2) - zeta) keeps every
// safety factor <= 0.5 inside the stability limit.
template <>
TimeScale ContactLawImpl<LinearSpringDashpot>::time_scale(const ParticleStore& p, const MaterialTable& mats,
                                                          const std::vector<int>& wall_materials, double) const {
  const MaterialExtremes ex(p, mats.size());
  double w2max = 0.0;
  std::string limit = "no contacts possible";
  auto consider = [&](int a, int b, double ra, double rb, bool wall) {
    const double rho_a = mats[a].density, rho_b = mats[b].density;
    const double ma = rho_a * 4.0 / 3.0 * M_PI * ra * ra * ra;
    const double mb = wall ? INFINITY : rho_b * 4.0 / 3.0 * M_PI * rb * rb * rb;
    const double m_eff = wall ? ma : ma * mb / (ma + mb);
    const double rot = 1.0 / m_eff + 2.5 / ma + (wall ? 0.0 : 2.5 / mb);  // 1/m* + R^2/I per body
    const double zeta = params(a, b).damping_ratio;
    const double damp = std::sqrt(1.0 + zeta * zeta) - zeta;
    const double w2 = LinearSpringDashpot::omega2(params(a, b), wall ? 2.0 * ra : ra + rb, m_eff, rot) / (damp * damp);
    if (w2 > w2max) {
      w2max = w2;
      limit = fmt::format("linear contact {} '{}' (R = {:.4g} m) - {} (R = {:.4g} m)", wall ? "wall" : "pair",
                          mats[a].name, ra, wall ? "wall '" + mats[b].name + "'" : "'" + mats[b].name + "'", rb);
    }
  };
  for (int a = 0; a < mats.size(); ++a) {
    if (!ex.present[a]) continue;
    for (int b = 0; b < mats.size(); ++b) {
      if (!ex.present[b]) continue;
      consider(a, b, ex.r_min[a], ex.r_min[b], false);
      consider(a, b, ex.r_min[a], ex.r_max[b], false);
    }
    for (int wm : wall_materials) consider(a, wm, ex.r_min[a], 0.0, true);
  }
  TimeScale ts;
  ts.time = w2max > 0.0 ? M_PI / std::sqrt(w2max) : INFINITY;
  ts.limit = limit;
  return ts;
}

static const bool registered = [] {
  ContactLawRegistry::instance().add(LinearSpringDashpot::name,
                                     [] { return std::make_unique<ContactLawImpl<LinearSpringDashpot>>(); });
  return true;
}();

}  // namespace porescale

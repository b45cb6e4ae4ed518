#include "contact/linear.h"

#include "contact/contact_law_impl.h"

namespace porescale {

// Critical time of the linear law: the contact half period pi / omega of the stiffest mode, over
// the pairs (smallest, smallest) and (smallest, largest) of every material pair and the walls,
// shortened by the dashpot: explicit Verlet on a damped oscillator is stable for
// omega dt < 2 (sqrt(1 + zeta^2) - zeta), so T = (pi / omega)(sqrt(1 + zeta^2) - zeta) keeps every
// safety factor <= 0.5 inside the stability limit.
template <>
TimeScale ContactLawImpl<LinearSpringDashpot>::own_time_scale(const ParticleStore& p, const MaterialTable& mats,
                                                          const std::vector<int>& wall_materials, double) const {
  const MaterialExtremes ex(p, mats.size());
  double w2max = 0.0;
  std::string limit = "no contacts possible";
  auto consider = [&](int a, int b, double ra, double rb, bool wall) {
    const ContactBodies k(mats, a, b, ra, rb, wall);
    const double zeta = params(a, b).damping.damping_ratio;
    const double damp = std::sqrt(1.0 + zeta * zeta) - zeta;
    const double w2 = LinearSpringDashpot::omega2(params(a, b), k.r_sum, k.m_eff, k.rot) / (damp * damp);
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

static const bool linear_registered = register_granular_law<LinearSpringDashpot>();

}  // namespace porescale

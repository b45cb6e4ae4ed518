#include "contact/hertz_mindlin.h"

#include "contact/contact_law_impl.h"

namespace porescale {

// Time scale of the Hertz law: the Rayleigh-wave time of the smallest sphere of each material,
// T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766) (as LIGGGHTS' check/timestep/gran), or the half
// period pi sqrt(m* / S) of the normal and tangential-rotational modes at the largest overlap the
// run accepts (max_overlap_fraction * R), shortened by the dashpot (ContactLawImpl::
// generic_time_scale, damping ratio sqrt(5/6) |beta|), whichever is shorter.
template <>
TimeScale ContactLawImpl<HertzMindlin>::own_time_scale(const ParticleStore& p, const MaterialTable& mats,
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
  }
  // the stiffness of the composition (normal::Hertz, tangential::MindlinHistory, damping ratio
  // sqrt(5/6) |beta|): the generic half period; on a tie the Rayleigh time names the limit
  const TimeScale stiff = generic_time_scale(p, mats, wall_materials, max_overlap_fraction, "Hertz");
  return stiff.time < ts.time ? stiff : ts;
}

static const bool hertz_mindlin_registered = register_granular_law<HertzMindlin>();

}  // namespace porescale

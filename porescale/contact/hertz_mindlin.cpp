#include "contact/hertz_mindlin.h"

#include "contact/contact_law_impl.h"

namespace porescale {

// The time scale of every composition on normal::Hertz (ContactLawImpl::time_scale): the
// Rayleigh-wave time of the smallest sphere of each material (rayleigh_time_scale, as LIGGGHTS'
// check/timestep/gran) or the half period pi sqrt(m* / S) of the normal and tangential-rotational
// modes at the largest overlap the run accepts (max_overlap_fraction * R), shortened by the dashpot
// (generic_time_scale, damping ratio sqrt(5/6) |beta|), whichever is shorter.
static const bool hertz_mindlin_registered = register_granular_law<HertzMindlin>();

}  // namespace porescale

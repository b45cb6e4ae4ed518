// The laws of contact/rolling_epsd.h, registered.
#include "contact/rolling_epsd.h"

#include "contact/contact_law_impl.h"

namespace porescale {

static const bool linear_epsd_registered = register_granular_law<LinearEpsd>();
static const bool hertz_mindlin_epsd_registered = register_granular_law<HertzMindlinEpsd>();

}  // namespace porescale

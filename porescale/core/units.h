// Quantities with units live in the shared leaf library (common/porelab/units.h) so that scenes,
// sweeps and field files parse them one way; porescale names them in its own namespace.
#pragma once
#include "porelab/units.h"

namespace porescale {
using porelab::Dimension;
using porelab::Quantity;
using porelab::parse_quantity;
using porelab::si_unit;
namespace dim = porelab::dim;
}  // namespace porescale

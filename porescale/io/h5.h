// The HDF5 wrapper lives in the shared leaf library (common/porelab/h5.h) so that run files,
// tables and forecasts are written one way; porescale names it porescale::h5.
#pragma once
#include "core/types.h"
#include "porelab/h5.h"

namespace porescale {
namespace h5 = porelab::h5;
}  // namespace porescale

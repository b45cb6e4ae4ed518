// Validated TOML input lives in the shared leaf library (common/porelab/toml_reader.h) so that
// scenes, sweeps and field files report errors one way; porescale names it in its own namespace.
#pragma once
#include "core/units.h"
#include "porelab/toml_reader.h"

namespace porescale {
using porelab::TomlTable;
}  // namespace porescale

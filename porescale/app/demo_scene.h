// The embedded default scene of `porescale demo` (and `./porelab demo`).
#pragma once
#include <string>

namespace porescale::app {
const std::string& demo_scene();
}

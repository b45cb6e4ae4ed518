// Random numbers that are the same on every platform: every random choice of a run draws from a
// std::mt19937_64 seeded from the input through these, never through std::*_distribution (whose
// algorithms are implementation-defined).
#pragma once
#include <random>

namespace porescale {

// Uniform number in [0, 1) with 53 random bits.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace porescale

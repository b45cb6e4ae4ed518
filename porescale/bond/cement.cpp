#include "bond/cement.h"

#include <algorithm>
#include <random>

#include "core/random.h"

namespace porescale {

std::vector<uint8_t> choose_removed(const std::vector<int64_t>& ids, const std::vector<uint8_t>& candidate, double fraction,
                                    uint64_t seed) {
  std::vector<size_t> pool;
  for (size_t k = 0; k < candidate.size(); ++k)
    if (candidate[k]) pool.push_back(k);
  std::sort(pool.begin(), pool.end(), [&](size_t a, size_t b) { return ids[a] < ids[b]; });
  const size_t count = static_cast<size_t>(std::llround(fraction * static_cast<double>(pool.size())));
  std::mt19937_64 rng(seed);
  for (size_t k = 0; k < count; ++k) {
    // uniform01 (pack/packing.h), not std::uniform_int_distribution: the same set on every platform
    const size_t pick = k + std::min(pool.size() - k - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(pool.size() - k)));
    std::swap(pool[k], pool[pick]);
  }
  std::vector<uint8_t> removed(candidate.size(), 0);
  for (size_t k = 0; k < count; ++k) removed[pool[k]] = 1;
  return removed;
}

}  // namespace porescale

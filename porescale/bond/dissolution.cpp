#include "bond/dissolution.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_set>

#include "core/random.h"

namespace porescale {

void dissolve_cement_linearly(BondModel& bonds, const ParticleStore& p, double lambda_to, double from, double to) {
  const double scale = (1.0 - to) / (1.0 - from);
  for (size_t b = 0; b < bonds.size(); ++b) {
    const double l = bonds.values()[b].lambda;
    bonds.set_lambda(p, b, to >= 1.0 ? lambda_to : lambda_to + (l - lambda_to) * scale);
  }
}

std::vector<uint8_t> choose_removed(const std::vector<int64_t>& ids, const std::vector<uint8_t>& candidate, double fraction,
                                    uint64_t seed) {
  std::vector<size_t> pool;
  for (size_t k = 0; k < candidate.size(); ++k)
    if (candidate[k]) pool.push_back(k);
  std::sort(pool.begin(), pool.end(), [&](size_t a, size_t b) { return ids[a] < ids[b]; });
  const size_t count = static_cast<size_t>(std::llround(fraction * static_cast<double>(pool.size())));
  std::mt19937_64 rng(seed);
  for (size_t k = 0; k < count; ++k) {
    const size_t pick = k + std::min(pool.size() - k - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(pool.size() - k)));
    std::swap(pool[k], pool[pick]);
  }
  std::vector<uint8_t> removed(candidate.size(), 0);
  for (size_t k = 0; k < count; ++k) removed[pool[k]] = 1;
  return removed;
}

std::vector<int64_t> removal_order(std::vector<int64_t> ids, uint64_t seed) {
  std::sort(ids.begin(), ids.end());
  std::mt19937_64 rng(seed);
  for (size_t k = ids.size(); k > 1; --k)
    std::swap(ids[k - 1], ids[std::min(k - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(k)))]);
  return ids;
}

std::vector<uint8_t> removal_flags(const std::vector<int64_t>& ids, const std::vector<int64_t>& order, size_t first, size_t last) {
  const std::unordered_set<int64_t> chosen(order.begin() + static_cast<std::ptrdiff_t>(first), order.begin() + static_cast<std::ptrdiff_t>(last));
  std::vector<uint8_t> flag(ids.size(), 0);
  for (size_t k = 0; k < ids.size(); ++k) flag[k] = chosen.count(ids[k]) ? 1 : 0;
  return flag;
}

}  // namespace porescale

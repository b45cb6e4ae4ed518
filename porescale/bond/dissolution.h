// Dissolution of the bonded-particle model (seed sections 4.2 and 5.4), one owner for the scene's
// [bonds] hooks and the stressed_dissolution lab test:
//
// Cement dissolution: the bond radius coefficient lambda (R_b = lambda (R_i + R_j)/2, seed
//   Eq. 2.56) of chosen bonds is lowered; BondModel::set_lambda re-derives each bond's stiffness
//   and strength constants (bond/bond_law.h).  dissolve_cement_linearly moves every bond from its
//   lambda at the start towards lambda_to, a fraction f of the way (the linear schedule of the
//   stressed dissolution test: lambda_b(f) = lambda_to + (lambda_b(0) - lambda_to)(1 - f)).
// Grain dissolution: particles removed at random, seeded, the same set on every platform
//   (uniform01 draws, core/random.h; candidates in stable-id order, so storage order does not
//   matter):
//   choose_removed   round(fraction x candidates) of the flagged candidates at once (partial
//                    Fisher-Yates over the candidates sorted by id): the scene's remove_fraction
//                    and soft-bond choice;
//   removal_order    a full seeded permutation of the ids (Fisher-Yates from the end), removed
//                    in order in cumulative steps (removal_flags): the lab test's V_diss points.
// Limits: V_diss is a number fraction of the particles, not a volume fraction (the removed solid
// volume is reported beside it); bonds of removed particles go with them.
#pragma once
#include <cstdint>
#include <vector>

#include "bond/bond_model.h"

namespace porescale {

// Every bond a fraction of the way from its lambda at f = `from` to lambda_to, now at f = `to`
// (0 <= from < to <= 1; at to = 1 exactly lambda_to).
void dissolve_cement_linearly(BondModel& bonds, const ParticleStore& p, double lambda_to, double from, double to);

std::vector<uint8_t> choose_removed(const std::vector<int64_t>& ids, const std::vector<uint8_t>& candidate, double fraction,
                                    uint64_t seed);
std::vector<int64_t> removal_order(std::vector<int64_t> ids, uint64_t seed);
// Removal flags, by index into `ids` (the particles present), of the ids order[first, last);
// Simulation::remove_particles takes them (with their bonds).
std::vector<uint8_t> removal_flags(const std::vector<int64_t>& ids, const std::vector<int64_t>& order, size_t first, size_t last);

}  // namespace porescale

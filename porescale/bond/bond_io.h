// Bonds in HDF5 files (porelab/h5.h).
//   write_bond_state / read_bond_state: the complete bond store for restart checkpoints
//     (checkpoint/bonds/): i, j (particle indices), id_i, id_j, arm_i, arm_j (m, body frames),
//     q_ref_wxyz, length (m), youngs, shear_modulus, tensile_strength, shear_strength (Pa),
//     lambda, damping, bending_contribution, twist_contribution (-), set; the break records; bonds made; the cementation report.  Derived
//     constants are recomputed from these (same arithmetic: bit-identical continuation).
//   write_bond_breaks: the break records, one row per broken bond, in group `name`:
//     time (s), midpoint (N x 3, m), id_i, id_j (int64), mode (int32: 1 tensile, 2 shear,
//     3 both; attribute `modes`), sigma, tau (Pa, at break); every dataset has a `unit`.
//   write_bond_frame: the intact bonds of a frame: id_i, id_j, connectivity (B x 2, int64: the two
//     particles' indices in the frame's order), sigma (Pa), tau (Pa), lambda (-), and per
//     particle (frame order) `fragment`, its fragment over the intact bonds (pack/agglomerate.h), and
//     `fragment_diameter` (m, volume-equivalent diameter of that fragment); the fragment size
//     distribution (seed Fig. 6.6, pack/agglomerate.h fragment_distribution):
//     `fragment_size_classes` (m) and `fragment_volume_percent_passing` (%, cumulative by volume),
//     attributes `fragments` (count) and `fragment_harmonic_mean_diameter_m` (D_a, Eq. 6.4).
#pragma once
#include "bond/bond_model.h"
#include "porelab/h5.h"

namespace porescale {

void write_bond_state(porelab::h5::Group& g, const BondModel& bonds);
// Reads into `bonds` (replacing it) for the particles `p` (already restored); throws Error naming
// the dataset when sizes disagree or an index is out of range.
void read_bond_state(const porelab::h5::Group& g, const ParticleStore& p, BondModel& bonds);
void write_bond_breaks(porelab::h5::Group& parent, const std::string& name, const std::vector<BondBreak>& breaks);
void write_bond_frame(porelab::h5::Group& frame, const BondModel& bonds, const ParticleStore& p);

}  // namespace porescale

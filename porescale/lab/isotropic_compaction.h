// Isotropic compaction, `[test] kind = "isotropic_compaction"`: a packing pressed under servo walls
// at the same stress on every side, stage by stage (the PFC/LIGGGHTS route to a dense sample for a
// bonded-particle model: compact a frictionless packing, then bond it; the run's last frame is the
// sample, read back by a scene's `[particles] source = "frame"`).
//
//   [test]
//   kind = "isotropic_compaction"
//   shape = "cylinder"              # or "cuboid" (box = {lo, hi}, six walls); cell keys as the
//   radius, height, centre          #   triaxial test's, default from the particles' extent
//   membrane_segments = [8, 4]      # around x along the axis
//   stresses = ["1 MPa", "10 MPa"]  # increasing; platens and lateral walls servo to each in turn
//   target_porosity = 0.39          # optional: once the porosity reaches it the walls stop and
//                                   #   the sample settles between them (its kinetic energy below
//                                   #   equilibrium_kinetic_ratio of the elastic energy stored at
//                                   #   the stop); the test ends there
//   unload_to = "0.1 MPa"           # optional, not with target_porosity: a last stage back down
//   max_velocity = "0.5 m/s"        # servo speed limit
//   wall_material, platen_material, lateral_material, equilibrium_* keys (lab_test.h)
//
// A frictionless packing under a constant stress keeps rearranging towards its random close
// packing (creep; the kinetic ratio stays at 1e-2 for 1e5 steps), so target_porosity is the way to
// a given porosity.  Each stage is held to lab::Equilibrium on the platens' mean stress, the lateral walls' mean
// stress and every wall within 5x the tolerance.  At its end it records (compression positive):
//   n = 1 - sum_i (4/3) pi r_i^3 / V,   V = A H (the cell's volume between its walls; spheres whole)
//   Z = 2 N_c / N                       (mean coordination number: N_c touching pairs, N spheres)
//   the largest overlap (of the smaller radius), sigma_a and sigma_lat.
// Limits: the material's friction is the scene's (give friction = 0 for the frictionless route);
// a frictionless packing is elastic, so a porosity below its jamming value exists only under
// stress (overlaps), and unloading recovers it; the lateral walls' layer of spheres is counted in
// V as in the triaxial sample.
#pragma once

namespace porescale::lab {
inline constexpr const char* kIsotropicCompaction = "isotropic_compaction";
}  // namespace porescale::lab

#pragma once
#include <cstdint>

namespace porescale {

// One wall's contact candidates, plane-wise (entry c is the wall's candidate c, particle
// particle[c]): the geometry that Wall::contact_geometry fills and the results that
// ContactLaw::wall_pass writes, so that the wall contacts of a range of candidates run in SIMD lanes.
struct WallBatch {
  const uint32_t* particle;
  // geometry: reach[c] = 0 when the particle is out of the wall's reach (behind it, beyond an
  // edge); else dist = distance from the surface to the centre, m, n = unit normal from the wall
  // towards the particle, vs = velocity of the wall surface at the contact point, m/s
  uint8_t* reach;
  double *dist, *nx, *ny, *nz, *vsx, *vsy, *vsz;
  // results (zero when not touching): force and torque on the particle, N and N m; signed normal
  // force, N; normal stiffness k_N + d_N/dt that a wall displacement meets, N/m; touching flag
  double *fx, *fy, *fz, *tx, *ty, *tz, *normal, *stiffness;
  uint8_t* touch;   // (1 after a build: the first pass clears the results of those apart)
  uint32_t* active;  // scratch of the pass: the touching candidates of [c0, c1) from active[c0]
};

}  // namespace porescale

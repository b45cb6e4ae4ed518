// Types shared by every porelab library (porescale, upscale, calibrate, reservoir): SI units
// throughout (m, kg, s, N, Pa).  Every user-facing failure (bad input, I/O, a solver that gives up)
// is a porelab::Error whose message says what, where and which constraint was broken.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>

namespace porelab {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace porelab

// Basic types of the pore-scale engine. SI units throughout: m, kg, s, N, Pa.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace porescale {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// Every user-facing failure (bad input, instability, I/O) is a porescale::Error whose message
// says what, where and which constraint was broken.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that went numerically wrong: the message names the particle and the time.
class InstabilityError : public Error {
 public:
  using Error::Error;
};

}  // namespace porescale

// Basic types of the pore-scale engine. SI units throughout: m, kg, s, N, Pa.
#pragma once
#include "porelab/types.h"
#include <cstdint>
#include <stdexcept>
#include <string>

namespace porescale {

using Vec3 = porelab::Vec3;
using Quat = porelab::Quat;

// Every user-facing failure (bad input, instability, I/O) is a porescale::Error (the porelab-wide
// error of common/porelab/types.h) whose message says what, where and which constraint was broken.
using Error = porelab::Error;

// A run that went numerically wrong: the message names the particle and the time.
class InstabilityError : public Error {
 public:
  using Error::Error;
};

}  // namespace porescale

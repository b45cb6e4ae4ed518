// Quantities with units (porelab/units.h, docs/outputs.md): the forms a scene uses parse to the
// SI value with the right dimension, to a relative tolerance of 1e-12 (the conversion factors are
// exact decimal constants; only the double products round).  A wrong dimension, an unknown
// symbol or a malformed expression throws std::invalid_argument whose message quotes the input
// and says what was expected.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "porelab/units.h"

using namespace porelab;

namespace {

constexpr double kRelTol = 1e-12;

// Parses `text`, expects dimension `d` and value `si` within kRelTol.
void expect_quantity(const std::string& text, const porelab::Dimension& d, double si) {
  SCOPED_TRACE(text);
  const porelab::Quantity q = porelab::parse_quantity(text);
  EXPECT_EQ(q.dimension, d) << "dimension " << q.dimension.str() << ", expected " << d.str();
  EXPECT_LE(std::abs(q.value - si), kRelTol * std::abs(si)) << "value " << q.value << ", expected " << si;
  // the checked overload agrees
  EXPECT_LE(std::abs(porelab::parse_quantity(text, d) - si), kRelTol * std::abs(si));
}

// The message of the std::invalid_argument thrown by parsing `text` against `d`.
std::string error_of(const std::string& text, const porelab::Dimension& d) {
  try {
    porelab::parse_quantity(text, d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "'" << text << "' parsed without error";
  return "";
}

}  // namespace

TEST(Units, ScenesForms) {
  expect_quantity("4 GPa", porelab::dim::pressure, 4e9);
  expect_quantity("50 um", porelab::dim::length, 50e-6);
  expect_quantity("2650 kg/m^3", porelab::dim::density, 2650.0);
  expect_quantity("0.69 MPa", porelab::dim::pressure, 0.69e6);
  expect_quantity("1 cP", porelab::dim::viscosity, 1e-3);  // centipoise = 1e-3 Pa s
  expect_quantity("9.81 m/s^2", porelab::dim::acceleration, 9.81);
  expect_quantity("1e-3 Pa s", porelab::dim::viscosity, 1e-3);
  expect_quantity("100 mD", porelab::dim::area, 100 * 9.869233e-16);  // millidarcy = 9.869233e-16 m^2
  expect_quantity("5 %", porelab::dim::none, 0.05);
  expect_quantity("50%", porelab::dim::none, 0.5);
}

TEST(Units, EquivalentSpellings) {
  // the micro sign (U+00B5) and the Greek mu (U+03BC) both mean micro
  expect_quantity("50 \xC2\xB5m", porelab::dim::length, 50e-6);
  expect_quantity("50 \xCE\xBCm", porelab::dim::length, 50e-6);
  expect_quantity("2650 kg m^-3", porelab::dim::density, 2650.0);
  expect_quantity("2650 kg*m^-3", porelab::dim::density, 2650.0);
  expect_quantity("1 mPa s", porelab::dim::viscosity, 1e-3);
  expect_quantity("1 Pa.s", porelab::dim::viscosity, 1.0);
  expect_quantity("3 mm2", porelab::dim::area, 3e-6);  // trailing digit = power
  expect_quantity("36 km/h", porelab::dim::velocity, 10.0);
  expect_quantity("2 bar", porelab::dim::pressure, 2e5);
  expect_quantity("1 psi", porelab::dim::pressure, 6894.757293168361);
  expect_quantity("1 D", porelab::dim::area, 9.869233e-13);
  expect_quantity("10 kN/m", porelab::dim::stiffness, 1e4);
  expect_quantity("2 min", porelab::dim::time, 120.0);
  expect_quantity("1 Hz", porelab::dim::rate, 1.0);
  expect_quantity("10 rad/s", porelab::dim::rate, 10.0);  // radians are dimensionless
  expect_quantity("5 mrad", porelab::dim::none, 5e-3);
  expect_quantity("1/s", porelab::dim::rate, 1.0);
  expect_quantity("-9.81 m/s^2", porelab::dim::acceleration, -9.81);
  expect_quantity("0.3", porelab::dim::none, 0.3);   // a plain number in a string is dimensionless
  expect_quantity("250 ppm", porelab::dim::none, 250e-6);
}

TEST(Units, DimensionNames) {
  EXPECT_EQ(porelab::dim::pressure.str(), "m^-1 kg s^-2");
  EXPECT_EQ(porelab::dim::none.str(), "dimensionless");
  EXPECT_EQ(porelab::si_unit(porelab::dim::pressure), "Pa");
  EXPECT_EQ(porelab::si_unit(porelab::dim::density), "kg/m^3");
  EXPECT_EQ(porelab::si_unit(porelab::dim::viscosity), "Pa s");
}

TEST(Units, DimensionMismatchNamesInputAndExpectedUnit) {
  const std::string m = error_of("4 m", porelab::dim::pressure);
  EXPECT_NE(m.find("'4 m'"), std::string::npos) << m;
  EXPECT_NE(m.find("has dimension m"), std::string::npos) << m;
  EXPECT_NE(m.find("expected m^-1 kg s^-2 (Pa)"), std::string::npos) << m;

  const std::string v = error_of("1 cP", porelab::dim::pressure);  // a viscosity is not a pressure
  EXPECT_NE(v.find("'1 cP'"), std::string::npos) << v;
  EXPECT_NE(v.find("(Pa)"), std::string::npos) << v;

  const std::string p = error_of("5 %", porelab::dim::length);  // dimensionless where a length is expected
  EXPECT_NE(p.find("dimensionless"), std::string::npos) << p;
  EXPECT_NE(p.find("(m)"), std::string::npos) << p;

  const std::string d = error_of("4 GPa", porelab::dim::none);
  EXPECT_NE(d.find("expected dimensionless"), std::string::npos) << d;
}

TEST(Units, UnknownUnitAndMalformedInput) {
  const std::string u = error_of("4 furlong", porelab::dim::length);
  EXPECT_NE(u.find("'4 furlong'"), std::string::npos) << u;
  EXPECT_NE(u.find("unknown unit 'furlong'"), std::string::npos) << u;

  const std::string case_matters = error_of("4 gpa", porelab::dim::pressure);  // symbols are case-sensitive
  EXPECT_NE(case_matters.find("unknown unit"), std::string::npos) << case_matters;

  EXPECT_NE(error_of("GPa", porelab::dim::pressure).find("does not start with a number"), std::string::npos);
  EXPECT_NE(error_of("1 m/s/s", porelab::dim::acceleration).find("only one '/'"), std::string::npos);
  EXPECT_NE(error_of("1 m^", porelab::dim::area).find("bad power after 'm'"), std::string::npos);
  EXPECT_NE(error_of("1 m, 2 m", porelab::dim::length).find("unexpected ','"), std::string::npos);
  // time units take no SI prefix ("kmin" is not a unit)
  EXPECT_NE(error_of("1 kmin", porelab::dim::time).find("unknown unit 'kmin'"), std::string::npos);
  // powers out of int range, or exponents summing past it, are input errors (found by tests/fuzz)
  EXPECT_NE(error_of("1 m^99999999999", porelab::dim::length).find("out of range"), std::string::npos);
  EXPECT_NE(error_of("1 m^2147483647 m", porelab::dim::length).find("out of range"), std::string::npos);
  EXPECT_NE(error_of("1 m^-100", porelab::dim::length).find("out of range"), std::string::npos);
  EXPECT_NE(error_of("1 m^99 m^99 m^99 m^99 m^99 m^99 m^99 m^99 m^99 m^99 m^99", porelab::dim::length).find("out of range"), std::string::npos);
}

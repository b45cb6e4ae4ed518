// Quantities with units at the edges: "4 GPa", "50 um", "2650 kg/m^3", "0.69 MPa", "1 cP",
// "9.81 m/s^2", "1e-3 Pa s".  Parsed into SI and checked against the dimension a key expects.
// A unit expression is a product of symbols with optional integer powers (^n or a trailing
// digit; a leading "1/" reads as "/"), separated by spaces, '*' or '.', and at most one '/' (everything after it divides).
// Symbols: m g s Pa N J W Hz P (poise) L bar psi K (kelvin, absolute only) min h d yr month, rad
// (dimensionless: "10 rad/s" is 10 1/s), with SI
// prefixes (p n u/µ m c k M G T), plus the special forms mm2 etc. via powers.  Dimensionless keys
// take plain numbers, "%" and "ppm".
#pragma once
#include <array>
#include <string>
#include <string_view>

namespace porelab {

// Dimension as exponents of (m, kg, s, K).
struct Dimension {
  std::array<int, 4> e{0, 0, 0, 0};
  bool operator==(const Dimension&) const = default;
  std::string str() const;  // e.g. "kg m^-1 s^-2"
};

namespace dim {
inline constexpr Dimension none{{0, 0, 0, 0}};
inline constexpr Dimension length{{1, 0, 0, 0}};
inline constexpr Dimension mass{{0, 1, 0, 0}};
inline constexpr Dimension time{{0, 0, 1, 0}};
inline constexpr Dimension pressure{{-1, 1, -2, 0}};
inline constexpr Dimension density{{-3, 1, 0, 0}};
inline constexpr Dimension velocity{{1, 0, -1, 0}};
inline constexpr Dimension acceleration{{1, 0, -2, 0}};
inline constexpr Dimension force{{1, 1, -2, 0}};
inline constexpr Dimension viscosity{{-1, 1, -1, 0}};
inline constexpr Dimension area{{2, 0, 0, 0}};
inline constexpr Dimension rate{{0, 0, -1, 0}};
inline constexpr Dimension stiffness{{0, 1, -2, 0}};
inline constexpr Dimension compressibility{{1, -1, 2, 0}};  // 1/Pa
inline constexpr Dimension volume{{3, 0, 0, 0}};
inline constexpr Dimension volume_rate{{3, 0, -1, 0}};
inline constexpr Dimension mass_rate{{0, 1, -1, 0}};
}  // namespace dim

struct Quantity {
  double value;       // SI
  Dimension dimension;
};

// Parses "<number> [unit]".  Throws std::invalid_argument with a message saying what is wrong.
Quantity parse_quantity(std::string_view text);

// Parses and checks the dimension; throws std::invalid_argument naming the expected unit.
double parse_quantity(std::string_view text, const Dimension& expected);

// A typical SI unit of a dimension for messages ("Pa", "m", "kg/m^3", ...).
std::string si_unit(const Dimension& d);

}  // namespace porelab

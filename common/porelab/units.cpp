#include "porelab/units.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>
#include <vector>

namespace porelab {
namespace {

struct Unit {
  std::string_view symbol;
  double factor;
  Dimension dimension;
};

// Base symbols; "g" is 1e-3 kg so that "kg" is the prefixed form.
const std::vector<Unit>& units() {
  static const std::vector<Unit> u = {
      {"m", 1.0, dim::length},        {"g", 1e-3, dim::mass},          {"s", 1.0, dim::time},
      {"Pa", 1.0, dim::pressure},     {"N", 1.0, dim::force},          {"J", 1.0, {{2, 1, -2, 0}}},
      {"W", 1.0, {{2, 1, -3, 0}}},    {"Hz", 1.0, dim::rate},          {"P", 0.1, dim::viscosity},
      {"L", 1e-3, {{3, 0, 0, 0}}},    {"bar", 1e5, dim::pressure},     {"psi", 6894.757293168361, dim::pressure},
      {"K", 1.0, {{0, 0, 0, 1}}},     {"min", 60.0, dim::time},        {"h", 3600.0, dim::time},
      {"d", 86400.0, dim::time},      {"day", 86400.0, dim::time},     {"yr", 365.25 * 86400.0, dim::time},
      {"year", 365.25 * 86400.0, dim::time}, {"month", 365.25 * 86400.0 / 12.0, dim::time}, {"ft", 0.3048, dim::length}, {"in", 0.0254, dim::length},
      {"mD", 9.869233e-16, dim::area}, {"D", 9.869233e-13, dim::area}, {"t", 1000.0, dim::mass},
      {"rad", 1.0, dim::none},  // radians are dimensionless: "10 rad/s" is a rate, 1/s
  };
  return u;
}

const std::vector<std::pair<std::string_view, double>>& prefixes() {
  static const std::vector<std::pair<std::string_view, double>> p = {
      {"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6}, {"\xC2\xB5", 1e-6}, {"\xCE\xBC", 1e-6}, {"m", 1e-3},
      {"c", 1e-2},  {"d", 1e-1}, {"k", 1e3},  {"M", 1e6},          {"G", 1e9},          {"T", 1e12}};
  return p;
}

bool lookup(std::string_view sym, double& factor, Dimension& d) {
  for (const auto& u : units())
    if (u.symbol == sym) {
      factor = u.factor;
      d = u.dimension;
      return true;
    }
  for (const auto& [pre, f] : prefixes()) {
    if (sym.size() > pre.size() && sym.substr(0, pre.size()) == pre) {
      const std::string_view rest = sym.substr(pre.size());
      for (const auto& u : units())
        if (u.symbol == rest && rest != "min" && rest != "h" && rest != "d" && rest != "day" && rest != "yr" &&
            rest != "year" && rest != "month" && rest != "psi" && rest != "ft" && rest != "in" && rest != "D" && rest != "mD") {
          factor = f * u.factor;
          d = u.dimension;
          return true;
        }
    }
  }
  return false;
}

}  // namespace

std::string Dimension::str() const {
  static const char* names[4] = {"m", "kg", "s", "K"};
  std::string s;
  for (int k = 0; k < 4; ++k) {
    if (e[k] == 0) continue;
    if (!s.empty()) s += ' ';
    s += names[k];
    if (e[k] != 1) s += fmt::format("^{}", e[k]);
  }
  return s.empty() ? "dimensionless" : s;
}

std::string si_unit(const Dimension& d) {
  if (d == dim::none) return "(dimensionless)";
  if (d == dim::length) return "m";
  if (d == dim::mass) return "kg";
  if (d == dim::time) return "s";
  if (d == dim::pressure) return "Pa";
  if (d == dim::density) return "kg/m^3";
  if (d == dim::velocity) return "m/s";
  if (d == dim::acceleration) return "m/s^2";
  if (d == dim::force) return "N";
  if (d == dim::viscosity) return "Pa s";
  if (d == dim::area) return "m^2";
  if (d == dim::rate) return "1/s";
  if (d == dim::stiffness) return "N/m";
  if (d == dim::compressibility) return "1/Pa";
  if (d == dim::volume) return "m^3";
  if (d == dim::volume_rate) return "m^3/s";
  if (d == dim::mass_rate) return "kg/s";
  return d.str();
}

Quantity parse_quantity(std::string_view text) {
  std::string s(text);
  const char* begin = s.c_str();
  char* end = nullptr;
  const double number = std::strtod(begin, &end);
  if (end == begin) throw std::invalid_argument(fmt::format("'{}' does not start with a number", s));
  std::string_view rest(end);
  Quantity q{number, dim::none};
  size_t k = 0;
  bool divide = false;
  auto skip = [&] {
    while (k < rest.size() && (rest[k] == ' ' || rest[k] == '*' || rest[k] == '.' || rest[k] == '\t')) ++k;
  };
  skip();
  if (rest.substr(k) == "%") return {number * 0.01, dim::none};
  if (rest.substr(k) == "ppm") return {number * 1e-6, dim::none};
  if (rest.substr(k, 2) == "1/") ++k;  // reciprocal units: "1.5e-9 1/Pa", "0.2 1/yr"
  while (k < rest.size()) {
    if (rest[k] == '/') {
      if (divide) throw std::invalid_argument(fmt::format("'{}': only one '/' is allowed in a unit", s));
      divide = true;
      ++k;
      skip();
      continue;
    }
    size_t b = k;
    while (k < rest.size() && (std::isalpha(static_cast<unsigned char>(rest[k])) || static_cast<unsigned char>(rest[k]) >= 0x80)) ++k;
    const std::string_view sym = rest.substr(b, k - b);
    if (sym.empty()) throw std::invalid_argument(fmt::format("'{}': unexpected '{}' in the unit", s, rest.substr(k, 1)));
    int power = 1;
    if (k < rest.size() && (rest[k] == '^' || rest[k] == '-' || std::isdigit(static_cast<unsigned char>(rest[k])))) {
      if (rest[k] == '^') ++k;
      size_t pb = k;
      if (k < rest.size() && rest[k] == '-') ++k;
      while (k < rest.size() && std::isdigit(static_cast<unsigned char>(rest[k]))) ++k;
      const std::string p(rest.substr(pb, k - pb));
      if (p.empty() || p == "-") throw std::invalid_argument(fmt::format("'{}': bad power after '{}'", s, sym));
      if (p.size() > (p[0] == '-' ? 3u : 2u) || std::abs(std::atoi(p.c_str())) > 12)
        throw std::invalid_argument(fmt::format("'{}': power {} of '{}' is out of range (|power| <= 12)", s, p, sym));
      power = std::atoi(p.c_str());
    }
    double factor;
    Dimension d;
    if (!lookup(sym, factor, d)) throw std::invalid_argument(fmt::format("'{}': unknown unit '{}'", s, sym));
    if (divide) power = -power;
    q.value *= std::pow(factor, power);
    for (int c = 0; c < 4; ++c) {
      q.dimension.e[c] += power * d.e[c];
      if (std::abs(q.dimension.e[c]) > 999) throw std::invalid_argument(fmt::format("'{}': the unit's exponents are out of range", s));
    }
    skip();
  }
  if (divide && rest.find_last_not_of(" \t") == rest.rfind('/'))
    throw std::invalid_argument(fmt::format("'{}': a unit must follow '/'", s));
  if (!std::isfinite(q.value)) throw std::invalid_argument(fmt::format("'{}' is not a finite number", s));
  return q;
}

double parse_quantity(std::string_view text, const Dimension& expected) {
  const Quantity q = parse_quantity(text);
  if (!(q.dimension == expected))
    throw std::invalid_argument(fmt::format("'{}' has dimension {}, expected {} ({})", text, q.dimension.str(), expected.str(), si_unit(expected)));
  return q.value;
}

}  // namespace porelab

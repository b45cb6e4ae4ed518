#include "lab/lattice_elastic.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "bond/bond_law.h"
#include "core/types.h"

namespace porescale::lab {

namespace {
void require(bool ok, const char* field, double value, const char* constraint) {
  if (!ok) throw Error(fmt::format("fcc_bonded_elastic: {} = {:.6g} violates {}", field, value, constraint));
}
}  // namespace

CubicElastic fcc_bonded_elastic(double normal_stiffness, double shear_stiffness, double spacing) {
  require(std::isfinite(normal_stiffness) && normal_stiffness > 0.0, "normal_stiffness (N/m)", normal_stiffness, "k_n > 0");
  require(std::isfinite(shear_stiffness) && shear_stiffness >= 0.0, "shear_stiffness (N/m)", shear_stiffness, "k_s >= 0");
  require(std::isfinite(spacing) && spacing > 0.0, "spacing (m)", spacing, "L > 0");
  const double k_n = normal_stiffness, k_s = shear_stiffness;
  const double s = std::numbers::sqrt2 * spacing;  // sqrt(2) L = a, m
  CubicElastic c;
  c.c11 = 2.0 * (k_n + k_s) / s;
  c.c12 = (k_n - k_s) / s;
  c.c44 = (k_n + k_s) / s;
  c.youngs_100 = (c.c11 - c.c12) * (c.c11 + 2.0 * c.c12) / (c.c11 + c.c12);
  c.poisson_100 = c.c12 / (c.c11 + c.c12);
  c.k0 = c.c12 / c.c11;
  c.bulk = (c.c11 + 2.0 * c.c12) / 3.0;
  return c;
}

CubicElastic fcc_bonded_elastic(double bond_youngs, double stiffness_ratio, double lambda, double radius, double spacing) {
  require(std::isfinite(bond_youngs) && bond_youngs > 0.0, "bond_youngs (Pa)", bond_youngs, "E_b > 0");
  require(std::isfinite(stiffness_ratio) && stiffness_ratio >= 0.0, "stiffness_ratio (-)", stiffness_ratio, "G_b/E_b >= 0");
  require(std::isfinite(lambda) && lambda > 0.0, "lambda (-)", lambda, "lambda > 0");
  require(std::isfinite(radius) && radius > 0.0, "radius (m)", radius, "R > 0");
  require(std::isfinite(spacing) && spacing >= 2.0 * radius * (1.0 - 1e-12), "spacing (m)", spacing, "L >= 2 R");
  const BondConstants b = bond_constants(bond_youngs, stiffness_ratio * bond_youngs, lambda * radius, spacing, 0.0, 1.0, 1.0);
  return fcc_bonded_elastic(b.k_n, b.k_s, spacing);
}

}  // namespace porescale::lab

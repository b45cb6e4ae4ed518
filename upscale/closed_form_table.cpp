#include "closed_form_table.h"

#include <cmath>

namespace upscale {

TableData ewing_bank_closed_form_table() {
  const double M = 1.2e9, s_c = 38e6, w = 4e6, de_c = 0.035, phi_0 = 0.40, D_0 = 25e-6, f_D = 0.5, s_ref = 26e6;
  auto crush = [&](double s) { return 1 / (1 + std::exp(-(s - s_c) / w)); };
  auto strain = [&](double s) { return s / M + de_c * (crush(s) - crush(0)); };
  auto porosity = [&](double s) { return (phi_0 - strain(s)) / (1 - strain(s)); };
  auto perm = [&](double s) {
    const double phi = porosity(s), d = D_0 * (1 - f_D * crush(s));
    return d * d / 150 * phi * phi * phi / ((1 - phi) * (1 - phi));
  };
  TableData t;
  t.name = "ewing_bank_closed_form";
  t.attributes["kind"] = "uniaxial_strain";
  t.attributes["provenance"] =
      "DERIVED FROM A CLOSED FORM, not from porescale runs: eps = s/M + de_c (c(s) - c(0)), c = logistic((s - s_c)/w), "
      "phi by seed Eq. 6.2, k by Kozeny-Carman seed Eq. 6.3 with D_a = D_0 (1 - f_D c); M = 1.2 GPa, s_c = 38 MPa, w = 4 MPa, "
      "de_c = 0.035, phi_0 = 0.40, D_0 = 25 um, f_D = 0.5 (upscale/closed_form_table.h)";
  t.attributes["stress_convention"] = "compression positive; effective_stress_Pa is the vertical effective stress";
  t.attributes["reference_effective_stress_Pa"] = "26e6";
  t.attributes["replicates"] = "0";
  t.column_order = {"effective_stress_Pa", "porosity", "strain_zz", "permeability_m2", "k_over_k0", "pv_multiplier",
                    "trans_multiplier", "k0_ratio"};
  for (double s = 5e6; s <= 80e6 + 1; s += 2.5e6) {
    t.columns["effective_stress_Pa"].push_back(s);
    t.columns["porosity"].push_back(porosity(s));
    t.columns["strain_zz"].push_back(strain(s));
    t.columns["permeability_m2"].push_back(perm(s));
    t.columns["k_over_k0"].push_back(perm(s) / perm(s_ref));
    t.columns["pv_multiplier"].push_back(porosity(s) / porosity(s_ref));
    t.columns["trans_multiplier"].push_back(perm(s) / perm(s_ref));
    t.columns["k0_ratio"].push_back(1 - std::sin(30.0 * 3.14159265358979323846 / 180));
  }
  return t;
}

}  // namespace upscale

// The Ewing Bank Block 873 worked example's uniaxial_strain table, DERIVED FROM A CLOSED FORM
// (labelled so in the table's attributes), the second table source besides the sweeps of porescale runs:
//   strain   eps(s) = s/M + de_c (c(s) - c(0)),  c(s) = 1/(1 + exp(-(s - s_c)/w))   (grain crushing onset)
//   porosity seed Eq. 6.2: phi = (phi_0 - eps)/(1 - eps)
//   perm.    seed Eq. 6.3 (Kozeny-Carman) k = D_a^2/150 phi^3/(1 - phi)^2, with the harmonic grain
//            size D_a = D_0 (1 - f_D c(s)) falling as grains crush (fines, seed Fig. 6.6)
// M = 1.2 GPa, s_c = 38 MPa, w = 4 MPa, de_c = 0.035, phi_0 = 0.40, D_0 = 25 um, f_D = 0.5:
// poorly consolidated quartz sand whose crushing threshold sits just below the 40 MPa of seed
// Fig. 6.9 (minor soft clay).  pv_multiplier and trans_multiplier are relative to s = 26 MPa
// (the field's initial effective vertical stress); k0_ratio = 1 - sin 30 deg (Jaky).
#pragma once
#include "table_io.h"

namespace upscale {
TableData ewing_bank_closed_form_table();
}

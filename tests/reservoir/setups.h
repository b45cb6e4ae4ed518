// Depletion setups shared by the reservoir tests.
#pragma once
#include <cmath>

#include "closed_form_table.h"
#include "depletion.h"

namespace reservoir::test {

// Ewing Bank-like: the closed-form uniaxial_strain table, p_i = 50 MPa, sigma_v = 76 MPa, oil.
inline DepletionSetup ewing_table_setup(Geometry geometry, int cells) {
  DepletionSetup s;
  s.grid.geometry = geometry;
  s.grid.cells = cells;
  s.grid.inner = geometry == Geometry::radial ? 0.1 : 0.0;
  s.grid.outer = 1500;
  s.grid.thickness = 30;
  s.grid.width = 500;
  s.fluid.viscosity_Pa_s = 1e-3;
  s.fluid.compressibility_per_Pa = 1.5e-9;
  s.fluid.reference_density = 750;
  s.fluid.reference_pressure = 50e6;
  s.initial_pressure_Pa = 50e6;
  s.vertical_stress_Pa = 76e6;
  s.rock = Rock::from_table(upscale::ewing_bank_closed_form_table(), 26e6, std::nullopt, false);
  return s;
}

// Stress-sensitive closed form: k = k_i exp(-gamma (s - s_i)), gamma = ln(10)/MPa (10x per MPa),
// p_i = 30 MPa, sigma_v = 60 MPa, BHP 28 MPa (k near the well falls 100x).
inline DepletionSetup stress_sensitive_setup(Geometry geometry, int cells) {
  DepletionSetup s;
  s.grid.geometry = geometry;
  s.grid.cells = cells;
  s.grid.inner = geometry == Geometry::radial ? 0.1 : 0.0;
  s.grid.outer = geometry == Geometry::radial ? 500 : 100;
  s.grid.thickness = 10;
  s.fluid.viscosity_Pa_s = 1e-3;
  s.fluid.compressibility_per_Pa = 1e-9;
  s.fluid.reference_density = 1000;
  s.fluid.reference_pressure = 30e6;
  s.initial_pressure_Pa = 30e6;
  s.vertical_stress_Pa = 60e6;
  s.rock = Rock::closed_form(30e6, 0.25, 2e-9, 1e-13, std::log(10.0) / 1e6);
  s.well.model = geometry == Geometry::linear ? WellModel::face : WellModel::peaceman;
  s.well.control = Well::Control::bhp;
  s.well.bhp_Pa = 28e6;
  return s;
}

}  // namespace reservoir::test

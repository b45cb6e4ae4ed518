// Shared check of the sweep tests: a uniaxial_strain table built from one replicate equals that
// run's load points exactly, row by row (test_sweep.cpp, test_sweep_tables.cpp).
#pragma once
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "table_io.h"

inline void expect_rows_equal_load_points(const upscale::TableData& t, const nlohmann::json& lp) {
  ASSERT_EQ(t.column("porosity").size(), lp.size());
  for (size_t r = 0; r < lp.size(); ++r) {
    EXPECT_EQ(t.column("effective_stress_Pa")[r], lp[r].contains("sigma_nominal_Pa") ? lp[r]["sigma_nominal_Pa"].get<double>()
                                                                                        : lp[r]["sigma_target_Pa"].get<double>());
    EXPECT_EQ(t.column("porosity")[r], lp[r]["porosity_eq62_1"].get<double>());
    EXPECT_EQ(t.column("strain_zz")[r], lp[r]["eps_zz_1"].get<double>());
    EXPECT_EQ(t.column("permeability_m2")[r], lp[r]["permeability_m2"].get<double>());
    EXPECT_EQ(t.column("k_over_k0")[r], lp[r]["k_over_k0_1"].get<double>());
    EXPECT_EQ(t.column("k0_ratio")[r], lp[r]["K0_1"].get<double>());
    EXPECT_EQ(t.column("grain_size_m")[r], lp[r]["D_a_m"].get<double>());
    EXPECT_EQ(t.column("broken_bonds")[r], lp[r]["broken_tensile_1"].get<double>() + lp[r]["broken_shear_1"].get<double>());
    if (lp[r].contains("porosity_with_cement_1"))
      EXPECT_EQ(t.column("porosity_with_cement")[r], lp[r]["porosity_with_cement_1"].get<double>());
    else
      EXPECT_FALSE(t.has("porosity_with_cement"));
    EXPECT_EQ(t.column("porosity_std")[r], 0.0);
  }
}

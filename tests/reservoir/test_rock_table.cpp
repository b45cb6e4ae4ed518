// The reservoir's rock from a uniaxial_strain table (rock.h): exact at the nodes, monotone between
// them (porosity falls and permeability falls with effective stress everywhere, sampled densely),
// permeability interpolated in ln k (never below the smaller neighbour), a clear error outside the
// table's range naming the table and the value unless extrapolation is asked for, and the same
// table read back from CSV and HDF5 (docs/tables.md) giving the same rock.
#include <gtest/gtest.h>

#include "scratch.h"

#include <cmath>
#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "closed_form_table.h"
#include "rock.h"
#include "table_io.h"

using namespace reservoir;

namespace {
// Nodes with a sharp crushing knee: the worst case for overshoot.
upscale::TableData knee_table() {
  upscale::TableData t;
  t.name = "knee";
  t.source = "knee.csv";
  t.attributes["kind"] = "uniaxial_strain";
  t.column_order = {"effective_stress_Pa", "porosity", "permeability_m2"};
  t.columns["effective_stress_Pa"] = {10e6, 20e6, 30e6, 35e6, 40e6, 60e6};
  t.columns["porosity"] = {0.40, 0.39, 0.385, 0.33, 0.32, 0.315};
  t.columns["permeability_m2"] = {1e-12, 9e-13, 8.5e-13, 1e-13, 8e-14, 7e-14};
  return t;
}
}  // namespace

TEST(RockTable, ExactAtNodesMonotoneBetween) {
  const upscale::TableData t = knee_table();
  const Rock rock = Rock::from_table(t, 20e6, std::nullopt, false);
  const auto& s = t.column("effective_stress_Pa");
  for (size_t k = 0; k < s.size(); ++k) {
    EXPECT_DOUBLE_EQ(rock.porosity(s[k]), t.column("porosity")[k]) << k;
    EXPECT_DOUBLE_EQ(rock.permeability(s[k]), t.column("permeability_m2")[k]) << k;
  }
  double phi_prev = rock.porosity(s.front()), k_prev = rock.permeability(s.front());
  for (double x = s.front(); x <= s.back(); x += 1e4) {
    const double phi = rock.porosity(x), k = rock.permeability(x);
    EXPECT_LE(phi, phi_prev + 1e-15) << x;
    EXPECT_LE(k, k_prev * (1 + 1e-14)) << x;
    EXPECT_LE(rock.dporosity_ds(x), 1e-30) << x;
    phi_prev = phi;
    k_prev = k;
  }
  // ln k interpolation: inside the knee segment k stays between its end values.
  EXPECT_GT(rock.permeability(32.5e6), 1e-13);
  EXPECT_LT(rock.permeability(32.5e6), 8.5e-13);
}

TEST(RockTable, DerivativesMatchDifferences) {
  const Rock rock = Rock::from_table(upscale::ewing_bank_closed_form_table(), 26e6, std::nullopt, false);
  for (double x : {12.3e6, 26e6 + 1, 37.1e6, 51e6}) {
    const double h = 1e3;
    const double dphi = (rock.porosity(x + h) - rock.porosity(x - h)) / (2 * h);
    EXPECT_NEAR(rock.dporosity_ds(x), dphi, 1e-6 * std::abs(dphi)) << x;
    const double dk = (rock.permeability(x + h) - rock.permeability(x - h)) / (2 * h);
    EXPECT_NEAR(rock.dpermeability_ds(x), dk, 1e-6 * std::abs(dk)) << x;
  }
}

TEST(RockTable, OutsideRangeIsAnErrorUnlessExtrapolating) {
  const Rock rock = Rock::from_table(knee_table(), 20e6, std::nullopt, false);
  try {
    rock.porosity(70e6);
    FAIL() << "expected a TableError";
  } catch (const upscale::TableError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("knee.csv porosity"), std::string::npos) << m;
    EXPECT_NE(m.find("70000000"), std::string::npos) << m;
    EXPECT_NE(m.find("outside the axis range [10000000, 60000000]"), std::string::npos) << m;
  }
  EXPECT_THROW(rock.permeability(5e6), upscale::TableError);
  const Rock extended = Rock::from_table(knee_table(), 20e6, std::nullopt, true);
  EXPECT_LT(extended.porosity(70e6), 0.315);
  EXPECT_LT(extended.permeability(70e6), 7e-14);
  EXPECT_GT(extended.permeability(70e6), 0);
}

TEST(RockTable, KindAndColumnsAreChecked) {
  upscale::TableData t = knee_table();
  t.attributes["kind"] = "dissolution_weakening";
  EXPECT_THROW(Rock::from_table(t, 20e6, std::nullopt, false), upscale::TableError);
  t = knee_table();
  t.columns.erase("permeability_m2");
  t.column_order.pop_back();
  try {
    Rock::from_table(t, 20e6, std::nullopt, false);
    FAIL();
  } catch (const upscale::TableError& e) {
    EXPECT_NE(std::string(e.what()).find("initial permeability"), std::string::npos) << e.what();
  }
}

TEST(RockTable, CsvAndHdf5RoundTrip) {
  const auto dir = porelab_test::scratch_dir("porelab_test_rock_table");
  const upscale::TableData t = upscale::ewing_bank_closed_form_table();
  upscale::write_table_csv(t, dir / "t.csv");
  upscale::write_table_h5(t, dir / "t.h5");
  const upscale::TableData a = upscale::read_table(dir / "t.csv"), b = upscale::read_table(dir / "t.h5");
  EXPECT_EQ(a.kind(), "uniaxial_strain");
  EXPECT_EQ(b.kind(), "uniaxial_strain");
  EXPECT_EQ(b.column_order.front(), "effective_stress_Pa");
  for (const auto& c : t.column_order) {
    EXPECT_EQ(a.column(c), t.column(c)) << c;  // 17 significant digits: exact
    EXPECT_EQ(b.column(c), t.column(c)) << c;
  }
  std::filesystem::remove_all(dir);
}

TEST(RockTable, CompactionFromStrainOrFromPorosityEq62) {
  // With strain_zz: e = (eps(s) - eps(s_i)) / (1 - eps(s_i)).
  const upscale::TableData t = upscale::ewing_bank_closed_form_table();
  const Rock with_strain = Rock::from_table(t, 25e6, std::nullopt, false);
  const auto& eps = t.column("strain_zz");
  EXPECT_NEAR(with_strain.compaction_strain(40e6), (eps[14] - eps[8]) / (1 - eps[8]), 1e-15);  // nodes 40 and 25 MPa
  EXPECT_EQ(with_strain.compaction_strain(25e6), 0.0);
  // Without it, seed Eq. 6.2 solved for the strain: e = (phi_i - phi)/(1 - phi).
  const Rock from_phi = Rock::from_table(knee_table(), 20e6, std::nullopt, false);
  EXPECT_NEAR(from_phi.compaction_strain(40e6), (0.39 - 0.32) / (1 - 0.32), 1e-15);
  // The closed-form table obeys Eq. 6.2 itself, so both routes agree exactly at its nodes.
  upscale::TableData no_strain = t;
  no_strain.columns.erase("strain_zz");
  const Rock via_phi = Rock::from_table(no_strain, 25e6, std::nullopt, false);
  for (double s : {30e6, 40e6, 55e6})
    EXPECT_NEAR(via_phi.compaction_strain(s), with_strain.compaction_strain(s), 1e-14) << s;
}

TEST(RockTable, RocktabExportIsIncreasingInPressure) {
  const auto dir = porelab_test::scratch_dir("porelab_test_rocktab");
  const upscale::TableData t = upscale::ewing_bank_closed_form_table();
  upscale::write_rocktab(t, 76e6, 1.0, 26e6, dir / "rocktab.inc");
  std::ifstream in(dir / "rocktab.inc");
  std::vector<std::array<double, 3>> rows;
  bool in_table = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "ROCKTAB") { in_table = true; continue; }
    if (!in_table || line.rfind("--", 0) == 0) continue;
    if (line == "/") break;
    std::istringstream ss(line);
    std::array<double, 3> r{};
    ss >> r[0] >> r[1] >> r[2];
    rows.push_back(r);
  }
  // Nodes 5..80 MPa of effective stress; p = 76 MPa - s > 0 keeps s < 76 MPa: 29 rows.
  ASSERT_EQ(rows.size(), 29u);
  for (size_t k = 1; k < rows.size(); ++k) {
    EXPECT_GT(rows[k][0], rows[k - 1][0]);
    EXPECT_GT(rows[k][1], rows[k - 1][1]);
    EXPECT_GT(rows[k][2], rows[k - 1][2]);
  }
  EXPECT_NEAR(rows.back()[0], (76e6 - 5e6) / 1e5, 1e-6);  // barsa
  std::filesystem::remove_all(dir);
}

TEST(RockTable, RocktabRoundTrip) {
  // Export the Ewing Bank table as ROCKTAB and read it back: the same porosity and permeability at
  // the nodes (10 significant digits in the file).
  const auto dir = porelab_test::scratch_dir("porelab_test_rocktab_in");
  const upscale::TableData t = upscale::ewing_bank_closed_form_table();
  upscale::write_rocktab(t, 76e6, 1.0, 26e6, dir / "rocktab.inc");
  const double phi_ref = t.column("porosity")[0] / t.column("pv_multiplier")[0];
  const double k_ref = t.column("permeability_m2")[0] / t.column("trans_multiplier")[0];
  const upscale::TableData back = upscale::read_rocktab(dir / "rocktab.inc", 76e6, 1.0, phi_ref, k_ref);
  ASSERT_EQ(back.column("effective_stress_Pa").size(), 29u);
  for (size_t k = 0; k < 29; ++k) {
    EXPECT_NEAR(back.column("effective_stress_Pa")[k], t.column("effective_stress_Pa")[k], 1e-3);
    EXPECT_NEAR(back.column("porosity")[k], t.column("porosity")[k], 1e-9 * t.column("porosity")[k]);
    EXPECT_NEAR(back.column("permeability_m2")[k], t.column("permeability_m2")[k], 1e-9 * t.column("permeability_m2")[k]);
  }
  const Rock rock = Rock::from_table(back, 26e6, std::nullopt, false);
  EXPECT_NEAR(rock.porosity(26e6), Rock::from_table(t, 26e6, std::nullopt, false).porosity(26e6), 1e-9);
  std::filesystem::remove_all(dir);
}

// OPM's ROCK pore volume, phi = phi_i (1 + X + X^2/2) with X = -c (s - s_i), against the linear form
// and its own derivative.
TEST(RockClosedForm, OpmPoreVolumeForm) {
  const double c = 4e-9, phi_i = 0.3, s_i = 30e6;
  const Rock linear = Rock::closed_form(s_i, phi_i, c, 1e-13, 0), opm = Rock::closed_form(s_i, phi_i, c, 1e-13, 0, true);
  for (const double s : {10e6, 25e6, 30e6, 45e6}) {
    const double x = -c * (s - s_i);
    EXPECT_DOUBLE_EQ(linear.porosity(s), phi_i * (1 + x));
    EXPECT_NEAR(opm.porosity(s), phi_i * (1 + x + 0.5 * x * x), 1e-15);
    const double h = 1e3;
    EXPECT_NEAR(opm.dporosity_ds(s), (opm.porosity(s + h) - opm.porosity(s - h)) / (2 * h), 1e-9 * phi_i * c);
    EXPECT_NEAR(opm.porosity_change(s), opm.porosity(s) - phi_i, 1e-16);
  }
  EXPECT_NE(opm.description().find("OPM"), std::string::npos);
}

namespace {
// The knee table's unloading branch from its last node (60 MPa), ending below it as a sweep's does.
upscale::TableData knee_unloading() {
  upscale::TableData t;
  t.name = "knee_unloading";
  t.source = "knee_unloading.csv";
  t.attributes["kind"] = "uniaxial_strain";
  t.column_order = {"effective_stress_Pa", "porosity", "permeability_m2"};
  t.columns["effective_stress_Pa"] = {5e6, 15e6, 30e6, 50e6};
  t.columns["porosity"] = {0.325, 0.322, 0.319, 0.316};
  t.columns["permeability_m2"] = {8.6e-14, 8.1e-14, 7.6e-14, 7.2e-14};
  return t;
}
}  // namespace

// Load-path memory on a closed-form two-branch rock, against the hand computation of rock.h's
// formulas: unloading from s_max = 30 MPa to 25 MPa, then reloading past s_max onto the loading branch.
TEST(RockMemory, ClosedFormTwoBranchesByHand) {
  const double s_i = 20e6, phi_i = 0.3, c = 1e-9, k_i = 1e-13, gamma = 2e-8, c_u = 2e-10, gamma_u = 5e-9;
  Rock rock = Rock::closed_form(s_i, phi_i, c, k_i, gamma);
  rock.set_unloading_closed_form(c_u, gamma_u);
  ASSERT_TRUE(rock.has_memory());
  const double s_max = 30e6;
  const double phi_m = 0.3 * (1 - 1e-9 * 10e6);  // 0.297
  const double k_m = 1e-13 * std::exp(-2e-8 * 10e6);
  EXPECT_DOUBLE_EQ(rock.porosity(s_max, s_max), phi_m);
  EXPECT_NEAR(rock.porosity(25e6, s_max), 0.297 + 0.3 * 2e-10 * 5e6, 1e-15);  // 0.2973
  EXPECT_NEAR(rock.permeability(25e6, s_max), k_m * std::exp(5e-9 * 5e6), 1e-27);
  EXPECT_NEAR(rock.dporosity_ds(25e6, s_max), -phi_i * c_u, 1e-22);
  EXPECT_NEAR(rock.compaction_strain(25e6, s_max), (phi_i - 0.2973) / (1 - 0.2973), 1e-13);
  // the porosity lost to loading is not regained on unloading to the initial stress
  EXPECT_LT(rock.porosity(s_i, s_max), phi_i - 0.002);
  EXPECT_LT(rock.permeability(s_i, s_max), 0.9 * k_i);
  // reloading beyond s_max: the loading branch again
  EXPECT_DOUBLE_EQ(rock.porosity(35e6, s_max), 0.3 * (1 - 1e-9 * 15e6));
  EXPECT_DOUBLE_EQ(rock.permeability(35e6, s_max), 1e-13 * std::exp(-2e-8 * 15e6));
  // without memory the same rock is reversible
  const Rock reversible = Rock::closed_form(s_i, phi_i, c, k_i, gamma);
  EXPECT_DOUBLE_EQ(reversible.porosity(25e6, s_max), 0.3 * (1 - 1e-9 * 5e6));
}

// A load-unload-reload cycle on tables follows the branches exactly at their nodes: unloading from
// the loading table's last node gives the unloading table's values (the loading node joins it as its
// first point); from an intermediate node the branch is shifted through the loading point; reloading
// past s_max returns to the loading nodes.
TEST(RockMemory, TableCycleFollowsTheBranchesAtTheNodes) {
  const upscale::TableData load = knee_table(), unload = knee_unloading();
  Rock rock = Rock::from_table(load, 20e6, std::nullopt, false);
  rock.set_unloading_table(unload);
  EXPECT_DOUBLE_EQ(rock.min_unloading_stress(), 5e6);
  const auto& su = unload.column("effective_stress_Pa");
  for (size_t k = 0; k < su.size(); ++k) {
    EXPECT_NEAR(rock.porosity(su[k], 60e6), unload.column("porosity")[k], 1e-15) << su[k];
    EXPECT_NEAR(rock.permeability(su[k], 60e6), unload.column("permeability_m2")[k], 1e-27) << su[k];
  }
  // from 40 MPa (a loading node) down to 15 MPa and back up through 40 to 60 MPa
  const double s_max = 40e6;
  const double expect_15 = 0.32 + (0.322 - rock.porosity(40e6, 60e6));
  EXPECT_NEAR(rock.porosity(15e6, s_max), expect_15, 1e-15);
  const double k_40u = rock.permeability(40e6, 60e6);
  EXPECT_NEAR(rock.permeability(15e6, s_max), 8e-14 * 8.1e-14 / k_40u, 1e-27);
  const auto& sl = load.column("effective_stress_Pa");
  for (size_t k = 0; k < sl.size(); ++k)
    if (sl[k] >= s_max) {
      EXPECT_DOUBLE_EQ(rock.porosity(sl[k], s_max), load.column("porosity")[k]) << sl[k];
      EXPECT_DOUBLE_EQ(rock.permeability(sl[k], s_max), load.column("permeability_m2")[k]) << sl[k];
    }
  // below the unloading branch's range: the table's error
  EXPECT_THROW(rock.porosity(4e6, s_max), upscale::TableError);
  // an unloading table that stops below the loading's end joins it only with absolute permeabilities
  upscale::TableData ratio = unload;
  ratio.columns["k_over_k0"] = ratio.columns["permeability_m2"];
  ratio.columns.erase("permeability_m2");
  Rock r2 = Rock::from_table(load, 20e6, std::nullopt, false);
  EXPECT_THROW(r2.set_unloading_table(ratio), upscale::TableError);
}

// The unloading branches' derivatives (the depletion Jacobian's) against central differences.
TEST(RockMemory, UnloadingDerivativesMatchDifferences) {
  Rock table = Rock::from_table(knee_table(), 20e6, std::nullopt, false);
  table.set_unloading_table(knee_unloading());
  Rock elastic = Rock::from_table(knee_table(), 20e6, std::nullopt, false);
  elastic.set_unloading_elastic(3e9);
  Rock closed = Rock::closed_form(20e6, 0.3, 1e-9, 1e-13, 2e-8);
  closed.set_unloading_closed_form(2e-10, 5e-9);
  for (const Rock* rock : {&table, &elastic, &closed})
    for (const double s : {12.3e6, 21e6, 33.3e6}) {
      const double s_max = 38e6, h = 1e3;
      const double dphi = (rock->porosity(s + h, s_max) - rock->porosity(s - h, s_max)) / (2 * h);
      EXPECT_NEAR(rock->dporosity_ds(s, s_max), dphi, 1e-6 * std::abs(dphi) + 1e-24) << rock->description() << " " << s;
      const double dk = (rock->permeability(s + h, s_max) - rock->permeability(s - h, s_max)) / (2 * h);
      EXPECT_NEAR(rock->dpermeability_ds(s, s_max), dk, 1e-6 * std::abs(dk) + 1e-32) << rock->description() << " " << s;
      EXPECT_LT(rock->dporosity_ds(s, s_max), 0);
    }
  // elastic: the compaction comes back by (s_max - s)/M only
  EXPECT_NEAR(elastic.compaction_strain(20e6, 38e6), elastic.compaction_strain(38e6) - 18e6 / 3e9, 1e-15);
}

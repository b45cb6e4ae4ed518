// Constitutive tables (docs/tables.md) from the summaries of a sweep's finished points: stateless
// functions over the summary.json "test" objects, testable without running DEM.
//
//   uniaxial_strain (base test uniaxial_strain): one row per load point (the seated point, then
//     each load step), axis effective_stress_Pa = the stress the point is recorded for,
//     sigma_nominal_Pa (sigma_target_Pa in summaries without it; identical across replicates,
//     else refused); columns porosity (porosity_eq62_1, seed Eq. 6.2),
//     strain_zz (eps_zz_1), permeability_m2 (Kozeny-Carman, seed Eq. 6.3), k_over_k0
//     (k_over_k0_1), k0_ratio (K0_1 = sigma_h / sigma_v), grain_size_m (D_a_m, seed Eq. 6.4),
//     broken_bonds (broken_tensile_1 + broken_shear_1), porosity_with_cement
//     (porosity_with_cement_1, seed Eq. 4.3, where the summaries have it), then pv_multiplier = phi / phi(row 0) and
//     trans_multiplier = k / k(row 0) from the table's mean columns (attribute
//     reference_effective_stress_Pa = the first row's stress; no _std columns of their own).
//     Attributes porosity_source, porosity_with_cement_source (the lab test's mapping) and
//     permeability_m2_source (Kozeny-Carman; a permeability from another model, e.g. CFD,
//     replaces the column and says so here).
//     Scenes that unload also give `uniaxial_strain_unloading` from unload_points (rows in
//     increasing stress; multipliers against the loading table's first row).
//   triaxial_strength (base test triaxial): one row per confinement, axis sigma3_Pa (the
//     summary's confining_stress_Pa); columns peak_Pa (deviatoric), residual_Pa, youngs_Pa,
//     poisson, strain_at_peak, BI_p; with >= 2 confinements the attributes of a least-squares
//     Mohr-Coulomb line through the mean peaks, seed Eq. 2.37: sigma_1 = UCS + q sigma_3,
//     q = (1 + sin phi) / (1 - sin phi), c = UCS / (2 sqrt q): ucs_Pa, cohesion_Pa,
//     friction_angle_deg, mohr_coulomb_r2.
//   stressed_dissolution (base test stressed_dissolution): one row per recorded point, axis
//     lambda (lambda_1; the test lowers it, the table lists it increasing) or, for grain
//     dissolution, removed_fraction (V_diss_1, the removed number fraction); columns strain_zz
//     (eps_zz_1) and sigma_xx_over_initial (sigma_xx_over_sigma_xx0_1).
//   dissolution_weakening (base test triaxial; a sweep axis on bonds.lambda or
//     bonds.remove_fraction, and usually test.confining_stress): a two-axis table, rows in
//     increasing (lambda or removed_fraction, sigma3_Pa) (attribute axes = "lambda,sigma3_Pa");
//     at each level the triaxial_strength columns and _std columns, peak_over_intact,
//     residual_over_intact and youngs_over_intact (against the least dissolved level -- the
//     largest lambda or the smallest removed fraction -- at the same sigma_3; attribute intact),
//     and, where every level has >= 2 confinements, that level's Mohr-Coulomb ucs_Pa,
//     cohesion_Pa and friction_angle_deg on each of its rows.
// Replicates: each value column is the mean over the replicates, plus `<column>_std`, the sample
// standard deviation (n - 1; 0 when n = 1); the `replicates` attribute gives the count.  Axis
// values taken from several replicates must agree (stresses exactly, lambda and removed fraction
// within 1e-9 relative: the first replicate's value is written).  Every axis must come out
// strictly increasing, else TableError says why.  Units SI, stresses compression positive.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "table_io.h"

namespace upscale::sweep {

// A finished point as the tables see it.
struct PointSummary {
  size_t index = 0;           // point number (for messages: "point 0003")
  std::vector<size_t> value;  // index into each sweep axis's values
  long replicate = 0;
  std::string scene_sha256;
  nlohmann::json test;  // summary.json "test"
};

// What the tables' provenance attributes need of the sweep.
struct SweepInfo {
  std::string name;
  std::string text;  // the sweep file's text
  std::string porelab_version, commit, created;
  std::vector<std::string> axis_keys;                 // "section.key"
  std::vector<std::vector<std::string>> axis_values;  // TOML text of each axis's values
  std::vector<std::vector<double>> axis_si;           // their SI values (NaN where not a number)
  long replicates = 1;
};

// Mean and sample standard deviation (n - 1; 0 for one value).  Throws TableError for none.
struct MeanStd {
  double mean = 0.0, std = 0.0;
};
MeanStd mean_std(const std::vector<double>& values);

// Least-squares line sigma_1 = ucs + q sigma_3 through >= 2 distinct confinements (Pa).
struct MohrCoulombFit {
  double q = 0.0, ucs_Pa = 0.0, friction_angle_deg = 0.0, cohesion_Pa = 0.0, r2 = 0.0;
};
MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma3_Pa, const std::vector<double>& sigma1_Pa);

// Throws TableError "<table>: axis <name> is not strictly increasing: row k ... row k+1 ...".
void check_increasing_axis(const TableData& t);

// One table from the replicates of one axis combination (uniaxial_strain, its unloading branch,
// stressed_dissolution), or from the rows of one triaxial_strength table (rows[r] = the
// replicates at one confinement).  Columns and values only; no provenance attributes.
TableData uniaxial_strain_table(const std::string& name, const std::vector<PointSummary>& replicates, bool unloading);
TableData stressed_dissolution_table(const std::string& name, const std::vector<PointSummary>& replicates);
TableData triaxial_strength_table(const std::string& name, const std::vector<std::vector<PointSummary>>& rows);
// One dissolution level of a dissolution_weakening table: its lambda or removed fraction and its
// rows as for triaxial_strength_table (the replicates at each confinement).
struct DissolutionLevel {
  double value = 0.0;
  std::vector<std::vector<PointSummary>> rows;
};
TableData dissolution_weakening_table(const std::string& name, const std::string& axis, const std::vector<DissolutionLevel>& levels);

// Every table of kind `table_kind` from the finished points: one per combination of the axes
// that are not the table's own (triaxial_strength's own axis is test.confining_stress,
// dissolution_weakening's that and its dissolution axis; the others' rows come from within a
// run, so every sweep axis splits them), named
// `<kind>[_<key>_<value>...]`, each with the provenance attributes kind, axis, provenance,
// sweep (the sweep text as a one-line JSON string), point_sha256, porelab_version, commit,
// created, replicates, stress_convention, version and, with other axes, sweep_values.
// Combinations without any finished point give no table.
std::vector<TableData> build_tables(const SweepInfo& sweep, const std::string& table_kind, const std::vector<PointSummary>& finished);

}  // namespace upscale::sweep

// Field files (TOML): what a forecast reads.  Same rules as porescale scenes: quantities are SI
// numbers or strings with units ("50 MPa", "0.5 cP", "3000 m^3/d", "30 yr", "1 month"), and an
// unknown key, a missing required key, a wrong unit or a value out of range is an error
// "<file>:<line>: <section> key '<key>' = <value>: <constraint>".  Table paths are relative to the
// field file.  Sections (README "reservoir" lists every key):
//   [grid] [fluid] [rock] [initial] [well] [outer_boundary]   the depletion model (depletion.h)
//   [schedule] [solver]                                      output times, CVODE settings
//   [subsidence]                                             Geertsma (geomechanics.h), optional
//   [transport] [dissolution]                                injected brine, exposure-driven lambda, optional
//   [stress_transfer] + [[stress_transfer.layers]]           layered column (geomechanics.h), optional
//   [export]                                                 ROCKTAB include file, optional
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "depletion.h"
#include "geomechanics.h"
#include "table_io.h"

namespace reservoir {

struct SubsidenceConfig {
  double depth_m = 0;   // reservoir depth below the surface that subsides (the mudline offshore)
  double poisson = 0.25;
  double radius_m = 0;  // linear grids: the disc radius (radial grids use their rings)
};

// [dissolution]: each cell's lambda against its exposure time tau (depletion.h, needs [transport]):
// first order, lambda = lambda_f + (lambda_0 - lambda_f) exp(-rate tau) (d lambda/dt = -rate c
// (lambda - lambda_f)), or a schedule lambda(tau); weakening over lambda (E, sigma_xx at unchanged
// strain) from a dissolution_weakening table or inline; compaction from a stressed_dissolution
// table's strain_zz, e_d = (eps(lambda) - eps(lambda_0)) / (1 - eps(lambda_0)), added to the
// poroelastic compaction.
struct DissolutionConfig {
  LambdaLaw law;  // over exposure time
  WeakeningTable table;
  std::string table_source;
  std::shared_ptr<const upscale::Table1D> strain;  // optional
};

struct StressTransferConfig {
  std::vector<Layer> layers;
  WeakeningTable table;
  std::string table_source;
  LambdaLaw lambda;
  bool lambda_from_dissolution = false;  // lambda and tables from [dissolution] at the column's cell
  double friction = 0.6;
  double threshold_Pa = 0.1e6;  // dCFS that flags possible reactivation
  // Coupled to the depletion model (when the field has one): the column stands at `cell`
  // (nearest to [stress_transfer] position; the well cell by default); K0 from the rock table's
  // k0_ratio (k0 = "table") or poroelastic nu/(1 - nu) of the weakening layer.
  bool coupled = false;
  size_t cell = 0;
  std::shared_ptr<const upscale::Table1D> k0_ratio;  // null: poroelastic
};

struct Field {
  std::string path, text, title;
  std::optional<DepletionSetup> depletion;
  std::optional<upscale::TableData> rock_table;  // when the rock comes from a table
  double end_s = 0, output_interval_s = 0;
  // profiles.csv holds every cell at every profile_every-th output time (t = 0 and the last always);
  // forecast.h5 holds every cell at every output ([schedule] profile_interval, a whole multiple of
  // output_interval; default every output)
  long profile_every = 1;
  SolveOptions solver;
  std::optional<SubsidenceConfig> subsidence;
  std::optional<StressTransferConfig> stress_transfer;
  std::optional<DissolutionConfig> dissolution;
  bool export_rocktab = false;
  std::vector<double> output_times() const;  // output_interval, 2 output_interval, ..., end
};

Field load_field(const std::string& path);
Field load_field_text(const std::string& text, const std::string& path);

}  // namespace reservoir

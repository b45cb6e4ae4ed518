// Field files (TOML): what a forecast reads.  Same rules as porescale scenes: quantities are SI
// numbers or strings with units ("50 MPa", "0.5 cP", "3000 m^3/d", "30 yr", "1 month"), and an
// unknown key, a missing required key, a wrong unit or a value out of range is an error
// "<file>:<line>: <section> key '<key>' = <value>: <constraint>".  Table paths are relative to the
// field file.  Sections (README "reservoir" lists every key):
//   [grid] [fluid] [rock] [initial] [well] [outer_boundary]   the depletion model (depletion.h)
//   [schedule] [solver]                                      output times, CVODE settings
//   [subsidence]                                             Geertsma (geomechanics.h), optional
//   [stress_transfer] + [[stress_transfer.layers]]           layered column (geomechanics.h), optional
//   [export]                                                 ROCKTAB include file, optional
#pragma once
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

struct StressTransferConfig {
  std::vector<Layer> layers;
  WeakeningTable table;
  std::string table_source;
  LambdaLaw lambda;
  double friction = 0.6;
  double threshold_Pa = 0.1e6;  // dCFS that flags possible reactivation
};

struct Field {
  std::string path, text, title;
  std::optional<DepletionSetup> depletion;
  std::optional<upscale::TableData> rock_table;  // when the rock comes from a table
  double end_s = 0, output_interval_s = 0;
  SolveOptions solver;
  std::optional<SubsidenceConfig> subsidence;
  std::optional<StressTransferConfig> stress_transfer;
  bool export_rocktab = false;
  std::vector<double> output_times() const;  // output_interval, 2 output_interval, ..., end
};

Field load_field(const std::string& path);
Field load_field_text(const std::string& text, const std::string& path);

}  // namespace reservoir

// `reservoir run`: a field file to a forecast folder.
//   forecast.csv        one row per output time (every column names its unit, e.g. time_s,
//                       rate_m3_per_s (volume at the reference density), cumulative_kg, depletion_Pa, compaction_mean_m)
//   profiles.csv        one row per cell and output time: position_m, pressure_Pa, effective_stress_Pa,
//                       max_effective_stress_Pa, unloading_branch_1 (the load-path memory), porosity,
//                       k_over_k0, compaction_m
//   stress_transfer.csv per layer sigma_h_Pa, dsigma_h_Pa, dcfs_Pa, and the column force (with [stress_transfer])
//   forecast.h5         the same: series/<column> and profiles/<quantity> (times x cells), unit attributes,
//                       the field text and version as attributes
//   rocktab.inc         ECLIPSE/OPM ROCKTAB of the rock table (with [export] rocktab = true)
//   summary.json        headline numbers, CVODE counts, wall time, status ("ok" or "failed" + error)
// CSV rows are written as they are computed, so a failing run leaves valid files up to its last
// good output; the HDF5 file and summary are written in both cases (`porelab plot DIR` draws them).  SIGINT/SIGTERM stop the
// run after the current output with everything written (status "interrupted").
#pragma once
#include <filesystem>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "field.h"

namespace reservoir {

class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs the field; returns summary.json's content.  On a solver failure the outputs are still
// written (status "failed") and the SolverError is rethrown; after a signal, RunInterrupted.
// The output directory is claimed first (porelab/output_dir.h): a directory in use by another
// run, or holding an earlier forecast without `overwrite`, is refused before anything is written.
nlohmann::json run_forecast(const Field& field, const std::filesystem::path& out_dir, bool quiet = false, bool overwrite = false);

}  // namespace reservoir

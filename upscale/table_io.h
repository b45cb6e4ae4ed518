// Constitutive tables on disk, in the schema of docs/tables.md: one table per HDF5 group
// `tables/<name>` (1-D datasets over the axis, attribute `kind`, provenance attributes) or one CSV
// per table (one row per point, SI column names with the unit as suffix, e.g.
// `effective_stress_Pa`, `permeability_m2`; leading `# key = value` lines carry the attributes).
// Also the ECLIPSE/OPM Flow ROCKTAB export (METRIC: pressure in barsa, then pore-volume and
// transmissibility multipliers), with effective stress mapped to pore pressure p = (sigma_v - s')/alpha.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "table.h"

namespace upscale {

struct TableData {
  std::string name;    // the table's name (HDF5 group name, or the CSV file stem)
  std::string source;  // "file.csv" or "file.h5:/tables/name", for messages
  std::map<std::string, std::string> attributes;  // kind, provenance, ...
  std::vector<std::string> column_order;
  std::map<std::string, std::vector<double>> columns;

  std::string kind() const;
  bool has(const std::string& column) const { return columns.count(column) > 0; }
  // Throws TableError "<source>: no column '<name>' (columns: ...)".
  const std::vector<double>& column(const std::string& name) const;
};

// Reads `path` (.csv, or .h5 with `name` the group under tables/; empty name = the only table).
TableData read_table(const std::filesystem::path& path, const std::string& name = "");
void write_table_csv(const TableData& t, const std::filesystem::path& path);
void write_table_h5(const TableData& t, const std::filesystem::path& path);  // creates the file
// Several tables in one file (groups tables/<name>, names unique), written atomically.
void write_tables_h5(const std::vector<TableData>& tables, const std::filesystem::path& path);

// ROCKTAB include file from a uniaxial_strain table (pv_multiplier, trans_multiplier columns, or
// porosity/permeability normalised at the initial effective stress).  Rows in increasing pressure.
void write_rocktab(const TableData& t, double vertical_stress_Pa, double biot, double initial_effective_stress_Pa,
                   const std::filesystem::path& path);

// Reads the first table of an ECLIPSE/OPM ROCKTAB include (METRIC: pressure in barsa, pore-volume
// and transmissibility multipliers; "--" comments; rows up to "/") as a uniaxial_strain table over
// effective stress s = sigma_v - alpha p (increasing), with porosity = porosity_ref x PV multiplier
// and permeability_m2 = permeability_ref x transmissibility multiplier (the references are the
// values where the multipliers are 1, ECLIPSE's ROCK reference pressure).
TableData read_rocktab(const std::filesystem::path& path, double vertical_stress_Pa, double biot, double porosity_ref,
                       double permeability_ref_m2);

}  // namespace upscale

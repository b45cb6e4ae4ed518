// Lab data as CSV with the units in the header: '#' lines (the source, kept as the table's notes),
// then a header of column names that end in their unit after the last '_' ("peak_MPa",
// "confining_stress_MPa", "axial_strain_1", "axial_strain_percent", "force_kN", "depth_um"), then
// one row of numbers per line.  Every value is converted to SI on reading.
// Units: "1" (dimensionless), "percent", or any porelab unit expression written with '_per_' for
// '/' ("kg_per_m3" as kg/m^3).  Errors (porelab::Error) name the file, the line and the column:
// a column without a unit, an unknown unit, a row of the wrong length, a value that is not a
// finite number, no header, no rows.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "porelab/units.h"

namespace calibrate {

struct LabColumn {
  std::string name;          // as written ("peak_MPa")
  std::string quantity;      // without the unit ("peak")
  std::string unit;          // as written ("MPa")
  porelab::Dimension dimension;
  std::vector<double> si;    // one value per row, SI
};

struct LabTable {
  std::filesystem::path path;
  std::vector<std::string> notes;  // the '#' lines, without '#'
  std::vector<LabColumn> columns;
  std::vector<size_t> row_lines;   // the file line of each row
  size_t header_line = 0;

  size_t rows() const { return row_lines.size(); }
  // The column of that name, else Error naming the file and its columns.
  const LabColumn& column(const std::string& name) const;
  bool has(const std::string& name) const;
};

// The SI factor and dimension of a column's unit suffix; false when it is not a unit.
bool column_unit(const std::string& unit, double& factor, porelab::Dimension& dimension);

LabTable read_lab_csv(const std::filesystem::path& path);

}  // namespace calibrate

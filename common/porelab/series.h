// Time series, one row per output, as every porelab program writes them: a CSV (header row = the
// column names; each value as the shortest text that reads back to the same double; flushed and checked
// after each row, so a full disk ends the run naming the file) and HDF5 datasets with a `unit`
// attribute, either appended row by row (an extendible dataset per column in a group: a run killed
// between rows leaves every row before it) or written at the end from the rows kept in memory.
//
// Column names carry their SI unit after the last '_': "time_s", "kinetic_energy_J",
// "wall_top_stress_Pa"; "_per_" joins a compound unit ("rate_m3_per_s" -> "m3/s", since '/'
// cannot appear in an HDF5 name); dimensionless quantities end in "_1" ("porosity_1").
#pragma once
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "porelab/h5.h"

namespace porelab {

// SI unit of a column from its suffix ("m3/s", "Pa", "1"); throws Error naming the column when it
// has none.
std::string series_unit(const std::string& column);

class SeriesWriter {
 public:
  // Creates (truncates) `csv` and writes the header.  Columns: each name valid (no '/', '.', ',',
  // quotes, blanks), given once and ending in a unit, else Error.  append_to: a group in which
  // each column becomes an extendible dataset, appended per row; keep: hold the rows in memory
  // (column(), write_h5()).
  SeriesWriter(std::filesystem::path csv, std::vector<std::string> columns, std::optional<h5::Group> append_to = {},
               bool keep = false);
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;

  // One value per column, in order; flushed to the file unless `flush` is false (then flush()
  // once after a block of rows, e.g. every cell of one output time).
  void row(const std::vector<double>& values, bool flush = true);
  void row(const double* values, size_t count, bool flush = true);
  void flush();

  const std::vector<std::string>& columns() const { return names_; }
  long rows() const { return rows_; }
  const std::filesystem::path& path() const { return path_; }
  // A kept column's values (keep = true), else Error.
  const std::vector<double>& column(const std::string& name) const;
  // The kept columns as datasets of `g`, each with its unit.
  void write_h5(h5::Group& g) const;

 private:
  std::filesystem::path path_;
  std::vector<std::string> names_;
  std::ofstream out_;
  std::string line_;  // one row's text, reused
  std::vector<h5::Dataset> appended_;
  bool keep_;
  std::vector<std::vector<double>> kept_;
  long rows_ = 0;
};

// The rows of a series CSV as SeriesWriter wrote them, read back exactly (the shortest text of each
// double reads back to the same double): the header's columns, then every row up to the first that
// is incomplete or does not read (the line a killed writer left half-written ends the rows; a line
// without its newline counts as incomplete).  Error naming the file when it cannot be read or has
// no header.
struct SeriesRows {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};
SeriesRows read_series_csv(const std::filesystem::path& csv);

}  // namespace porelab

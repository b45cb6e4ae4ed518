#include "porelab/series.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <iterator>
#include <set>

#include "porelab/types.h"

namespace porelab {

std::string series_unit(const std::string& column) {
  const size_t last = column.rfind('_');
  if (last == std::string::npos || last == 0 || last + 1 == column.size())
    throw Error(fmt::format("series column '{}': the name must end in its SI unit after '_' (e.g. 'time_s', 'porosity_1')", column));
  std::string unit = column.substr(last + 1);
  size_t end = last;
  // "..._m_per_s" -> "m/s"; "..._kg_per_m3" -> "kg/m3"
  while (end >= 5 && column.compare(end - 4, 4, "_per") == 0) {
    const size_t before = column.rfind('_', end - 5);
    if (before == std::string::npos || before == 0) break;
    unit = column.substr(before + 1, end - 4 - before - 1) + "/" + unit;
    end = before;
  }
  return unit;
}

SeriesWriter::SeriesWriter(std::filesystem::path csv, std::vector<std::string> columns, std::optional<h5::Group> append_to, bool keep)
    : path_(std::move(csv)), names_(std::move(columns)), keep_(keep) {
  if (names_.empty()) throw Error(fmt::format("series '{}': at least one column is required", path_.string()));
  std::set<std::string> seen;
  for (const auto& n : names_) {
    if (n.find_first_of("/.,\" \t\n") != std::string::npos)
      throw Error(fmt::format("series column '{}': the name must not contain '/', '.', ',', quotes or blanks", n));
    if (!seen.insert(n).second) throw Error(fmt::format("series column '{}' is given twice", n));
    series_unit(n);  // validates the suffix
  }
  if (append_to)
    for (const auto& n : names_) {
      h5::Dataset d = append_to->create_series<double>(n);
      d.set_attribute("unit", series_unit(n));
      appended_.push_back(std::move(d));
    }
  if (keep_) kept_.resize(names_.size());
  errno = 0;
  out_.open(path_, std::ios::out | std::ios::trunc);
  if (!out_) throw Error(fmt::format("output: cannot create '{}': {}", path_.string(), errno ? std::strerror(errno) : "open failed"));
  out_ << fmt::format("{}\n", fmt::join(names_, ",")) << std::flush;
  if (!out_) throw Error(fmt::format("output: cannot write '{}': {}", path_.string(), errno ? std::strerror(errno) : "write failed"));
}

void SeriesWriter::row(const std::vector<double>& v, bool flush) { row(v.data(), v.size(), flush); }

void SeriesWriter::row(const double* v, size_t n, bool flush) {
  if (n != names_.size())
    throw Error(fmt::format("output: series row has {} values, but {} columns are declared ({})", n, names_.size(),
                            fmt::join(names_, ", ")));
  for (size_t c = 0; c < appended_.size(); ++c) appended_[c].append(v[c]);
  if (keep_)
    for (size_t c = 0; c < n; ++c) kept_[c].push_back(v[c]);
  errno = 0;
  // the shortest text that reads back to the same double (std::to_chars), at most 24 characters
  line_.resize(25 * n + 1);
  char* p = line_.data();
  char* const end = p + line_.size();
  for (size_t c = 0; c < n; ++c) {
    if (c) *p++ = ',';
    p = std::to_chars(p, end, v[c]).ptr;
  }
  *p++ = '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(p - line_.data()));
  if (flush) out_ << std::flush;
  if (!out_) throw Error(fmt::format("output: cannot write '{}': {}", path_.string(), errno ? std::strerror(errno) : "write failed"));
  ++rows_;
}

void SeriesWriter::flush() {
  errno = 0;
  out_.flush();
  if (!out_) throw Error(fmt::format("output: cannot write '{}': {}", path_.string(), errno ? std::strerror(errno) : "write failed"));
}

const std::vector<double>& SeriesWriter::column(const std::string& name) const {
  if (keep_)
    for (size_t c = 0; c < names_.size(); ++c)
      if (names_[c] == name) return kept_[c];
  throw Error(fmt::format("series '{}': no kept column '{}'", path_.string(), name));
}

void SeriesWriter::write_h5(h5::Group& g) const {
  for (size_t c = 0; c < kept_.size(); ++c) g.write(names_[c], kept_[c]).set_attribute("unit", series_unit(names_[c]));
}

SeriesRows read_series_csv(const std::filesystem::path& csv) {
  errno = 0;
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw Error(fmt::format("series '{}': cannot read it: {}", csv.string(), errno ? std::strerror(errno) : "open failed"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  SeriesRows out;
  size_t at = text.find('\n');
  if (at == std::string::npos || at == 0) throw Error(fmt::format("series '{}': no header row", csv.string()));
  for (size_t b = 0; b <= at;) {
    const size_t e = std::min(text.find(',', b), at);
    out.columns.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  for (size_t b = at + 1; b < text.size();) {
    const size_t eol = text.find('\n', b);
    if (eol == std::string::npos) break;  // no newline: cut off
    std::vector<double> row;
    const char* p = text.data() + b;
    const char* const end = text.data() + eol;
    while (p <= end && row.size() < out.columns.size()) {
      double v;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || (q != end && *q != ',')) break;
      row.push_back(v);
      p = q + 1;
    }
    if (row.size() != out.columns.size() || p != end + 1) break;
    out.rows.push_back(std::move(row));
    b = eol + 1;
  }
  return out;
}

}  // namespace porelab

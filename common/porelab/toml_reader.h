// Reading validated input from TOML (scenes, and later field and sweep files) in one place:
// every value is looked up through a TomlTable that knows the file and the section it reads, so
// each error names file, line, key and the broken constraint, and finish() rejects unknown keys.
// Quantities accept SI numbers or strings with units (core/units.h).
#pragma once
#include <optional>
#include <set>
#include <string>
#include <toml.hpp>
#include <vector>

#include "porelab/types.h"
#include "porelab/units.h"

namespace porelab {

// Limits of TOML input (scenes, fields, sweeps), checked before the parser sees the text: its
// size, and the nesting depth of arrays and inline tables (deeper input would exhaust the
// recursive parser's stack).
inline constexpr size_t kMaxTomlBytes = size_t(16) << 20;
inline constexpr int kMaxTomlDepth = 64;

// Parses TOML text; a syntax error becomes Error "<path>: TOML syntax error:\n<toml11's message>";
// text beyond the limits above is refused with the line where it goes beyond.
toml::value parse_toml(const std::string& text, const std::string& path);

class TomlTable {
 public:
  TomlTable(const toml::value& v, std::string file, std::string where);

  bool has(const std::string& key) const;
  bool is_table(const std::string& key) const;  // present and a table (for keys that take a table or an array)
  const std::string& where() const { return where_; }

  double quantity(const std::string& key, const Dimension& d) const;
  double quantity(const std::string& key, const Dimension& d, double fallback) const;
  Vec3 vector(const std::string& key, const Dimension& d) const;
  Vec3 vector(const std::string& key, const Dimension& d, const Vec3& fallback) const;
  std::vector<double> quantities(const std::string& key, const Dimension& d) const;  // an array
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  long integer(const std::string& key) const;
  long integer(const std::string& key, long fallback) const;
  // An integer in [lo, hi] (checked before any narrowing); `meaning` is added to the message.
  long integer_in(const std::string& key, long lo, long hi, const std::string& meaning = "") const;
  long integer_in(const std::string& key, long fallback, long lo, long hi, const std::string& meaning = "") const;
  bool boolean(const std::string& key, bool fallback) const;
  TomlTable table(const std::string& key) const;
  std::optional<TomlTable> optional_table(const std::string& key) const;
  std::vector<TomlTable> tables(const std::string& key) const;  // array of tables; empty if absent

  // Throws Error "<file>:<line>: <section> key '<key>' = <value>: <constraint>".
  [[noreturn]] void fail(const std::string& key, const std::string& constraint) const;
  void require(bool ok, const std::string& key, const std::string& constraint) const {
    if (!ok) fail(key, constraint);
  }
  // Unknown keys are errors listing the allowed ones.
  void finish() const;

 private:
  const toml::value& get(const std::string& key) const;
  double to_quantity(const toml::value& v, const std::string& key, const Dimension& d) const;

  const toml::value* v_;
  std::string file_, where_;
  mutable std::set<std::string> used_;
};

}  // namespace porelab

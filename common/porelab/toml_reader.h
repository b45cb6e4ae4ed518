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
  // The value itself (marked as read), null when absent: for values passed on as TOML text.
  const toml::value* raw(const std::string& key) const;

  // Throws Error "<file>:<line>: <section> key '<key>' = <value>: <constraint>".
  [[noreturn]] void fail(const std::string& key, const std::string& constraint) const;
  void require(bool ok, const std::string& key, const std::string& constraint) const;
  // Unknown keys are errors listing the allowed ones.
  void finish() const;

  // For the key reference (porelab/key_catalogue.h) only; messages are unchanged:
  // the section's name in the reference (e.g. "[test] kind = \"triaxial\"" for a lab test's keys);
  void set_catalogue_section(std::string name) {
    catalogue_section_ = std::move(name);
    catalogue_before_ = used_;  // (keys read before stay in the first section)
  }
  // what the reader falls back to when `key` is absent, where that depends on the scene
  // (e.g. "the particles' extent"); shown instead of the value a file happened to give.
  void document_default(const std::string& key, const std::string& text) const;
  // a constraint the reader checks elsewhere (e.g. a registry lookup), in words for the reference.
  void document_constraint(const std::string& key, const std::string& text) const;

 private:
  const toml::value& get(const std::string& key) const;
  // The key reference (porelab/key_catalogue.h), while one records: a lookup of `key`.
  void note(const std::string& key, const char* kind, const std::string& unit, const std::string* fallback) const;
  struct Quiet;  // a fallback accessor's inner lookup is not noted again
  double to_quantity(const toml::value& v, const std::string& key, const Dimension& d) const;

  const toml::value* v_;
  std::string file_, where_;
  mutable std::set<std::string> used_;
  mutable int quiet_ = 0;
  std::string catalogue_section_;  // empty: from where_
  std::set<std::string> catalogue_before_;
  std::string section() const;
};

// Sets one key of a TOML text, `section.key` (a top-level table; `key` alone for the top level is
// not supported), to `value` (TOML syntax: 0.5, "6.9 MPa", [10, 12]): replaces the key's line in
// that section or adds it right after the section header, so every other line keeps its number
// for error messages.  An array of tables is named by its only table ("material.youngs") or by
// its index from 0 ("material[1].youngs").  Throws Error when the section does not exist or the
// key is malformed.
// (`porescale run --set test.confining_stress='"6.9 MPa"'`, `reservoir run --set ...`, sweeps.)
std::string override_toml_key(const std::string& text, const std::string& dotted_key, const std::string& value);
// Every "section.key=value" of a --set option in turn (Error "--set '<s>': expected section.key=value").
std::string apply_toml_sets(std::string text, const std::vector<std::string>& sets);

// A value's text as written in the file (one line: `"6.9 MPa"`, `[10, 12]`), else toml11's inline
// form; for overrides that pass values through as TOML text.
std::string toml_value_text(const toml::value& v);
// The keys of a table in file order (toml11 keeps no order).
std::vector<std::string> keys_in_file_order(const toml::value& table);

}  // namespace porelab

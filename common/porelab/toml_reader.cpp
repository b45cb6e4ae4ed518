#include "porelab/toml_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "porelab/key_catalogue.h"

namespace porelab {

namespace {

// Scans TOML text for the nesting depth of arrays and inline tables (outside strings and
// comments), so that input nested deeper than the parser's recursion can take is refused before
// toml11 sees it.  Returns the line of the first bracket beyond `limit`, or 0.
size_t line_beyond_depth(const std::string& text, int limit) {
  int depth = 0;
  size_t line = 1;
  const size_t n = text.size();
  for (size_t k = 0; k < n; ++k) {
    const char c = text[k];
    if (c == '\n') {
      ++line;
    } else if (c == '#') {
      while (k + 1 < n && text[k + 1] != '\n') ++k;
    } else if (c == '"' || c == '\'') {
      const bool multi = k + 2 < n && text[k + 1] == c && text[k + 2] == c;
      const std::string close(multi ? 3 : 1, c);
      size_t e = k + (multi ? 3 : 1);
      while (e < n) {
        if (c == '"' && text[e] == '\\') {
          e += 2;
          continue;
        }
        if (text.compare(e, close.size(), close) == 0) break;
        if (text[e] == '\n') {
          ++line;
          if (!multi) break;  // an unterminated one-line string: the parser reports it
        }
        ++e;
      }
      k = std::min(n, e + close.size()) - 1;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return line;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
  return 0;
}

}  // namespace

toml::value parse_toml(const std::string& text, const std::string& path) {
  if (text.size() > kMaxTomlBytes)
    throw Error(fmt::format("{}: the file is {} bytes; TOML input is limited to {} MiB", path, text.size(), kMaxTomlBytes >> 20));
  if (const size_t line = line_beyond_depth(text, kMaxTomlDepth))
    throw Error(fmt::format("{}:{}: arrays and inline tables nest deeper than {} levels (the limit of TOML input)", path, line,
                            kMaxTomlDepth));
  try {
    std::istringstream in(text);
    return toml::parse(in, path);
  } catch (const toml::syntax_error& e) {
    throw Error(fmt::format("{}: TOML syntax error:\n{}", path, e.what()));
  } catch (const std::exception& e) {  // toml11 reports some malformed input (e.g. integer overflow) otherwise
    throw Error(fmt::format("{}: TOML error: {}", path, e.what()));
  }
}

TomlTable::TomlTable(const toml::value& v, std::string file, std::string where)
    : v_(&v), file_(std::move(file)), where_(std::move(where)) {
  if (!v.is_table()) throw Error(fmt::format("{}:{}: {} must be a table", file_, v.location().line(), where_));
}

struct TomlTable::Quiet {
  explicit Quiet(const TomlTable& t) : t_(t) { ++t_.quiet_; }
  ~Quiet() { --t_.quiet_; }
  const TomlTable& t_;
};

std::string TomlTable::section() const { return catalogue_section_.empty() ? catalogue_section(where_) : catalogue_section_; }

void TomlTable::document_default(const std::string& key, const std::string& text) const {
  if (KeyCatalogue* c = KeyCatalogue::active()) c->document_default(section(), key, text);
}

void TomlTable::document_constraint(const std::string& key, const std::string& text) const {
  if (KeyCatalogue* c = KeyCatalogue::active()) c->constraint(section(), key, text);
}

void TomlTable::note(const std::string& key, const char* kind, const std::string& unit, const std::string* fallback) const {
  if (quiet_) return;
  if (KeyCatalogue* c = KeyCatalogue::active()) c->note(section(), key, kind, unit, fallback);
}

void TomlTable::require(bool ok, const std::string& key, const std::string& constraint) const {
  if (KeyCatalogue* c = KeyCatalogue::active()) c->constraint(section(), key, constraint);
  if (!ok) fail(key, constraint);
}

bool TomlTable::has(const std::string& key) const {
  used_.insert(key);
  if (!quiet_)
    if (KeyCatalogue* c = KeyCatalogue::active()) c->tested(section(), key);
  return v_->as_table().count(key) > 0;
}

const toml::value* TomlTable::raw(const std::string& key) const {
  if (!has(key)) return nullptr;
  return &v_->as_table().at(key);
}

bool TomlTable::is_table(const std::string& key) const { return has(key) && get(key).is_table(); }

const toml::value& TomlTable::get(const std::string& key) const {
  used_.insert(key);
  const auto& t = v_->as_table();
  auto it = t.find(key);
  if (it == t.end())
    throw Error(fmt::format("{}:{}: {}: missing required key '{}'", file_, v_->location().line(), where_.empty() ? "top level" : where_, key));
  return it->second;
}

namespace {

// A value as a message shows it: on one line (arrays inline, a table's entries joined by ", ")
// and floats to 15 digits, so 0.7 reads 0.7 rather than 0.69999999999999996.
std::string one_line(const toml::value& v) {
  std::string s = toml::format(v, 1000, 15, true, true);
  while (!s.empty() && s.back() == '\n') s.pop_back();
  for (size_t k = 0; (k = s.find('\n', k)) != std::string::npos;) s.replace(k, 1, ", ");
  return s;
}

}  // namespace

void TomlTable::fail(const std::string& key, const std::string& constraint) const {
  if (KeyCatalogue* c = KeyCatalogue::active()) c->constraint(section(), key, constraint);
  const auto& t = v_->as_table();
  auto it = t.find(key);
  const std::string where = where_.empty() ? std::string("top level") : where_;
  if (it == t.end()) throw Error(fmt::format("{}:{}: {} key '{}': {}", file_, v_->location().line(), where, key, constraint));
  throw Error(fmt::format("{}:{}: {} key '{}' = {}: {}", file_, it->second.location().line(), where, key, one_line(it->second),
                          constraint));
}

double TomlTable::to_quantity(const toml::value& v, const std::string& key, const Dimension& d) const {
  if (v.is_floating() || v.is_integer()) {
    return v.is_floating() ? v.as_floating() : static_cast<double>(v.as_integer());
  }
  if (v.is_string()) {
    try {
      return parse_quantity(v.as_string().str, d);
    } catch (const std::invalid_argument& e) {
      fail(key, fmt::format("{} (expected a number in {} or a string with units)", e.what(), si_unit(d)));
    }
  }
  fail(key, fmt::format("expected a number in {} or a string with units", si_unit(d)));
}

namespace {
std::string unit_of(const Dimension& d) { return d == dim::none ? "1" : si_unit(d); }
std::string default_text(double x, const Dimension& d) { return d == dim::none ? fmt::format("{:g}", x) : fmt::format("{:g} {}", x, si_unit(d)); }
}  // namespace

double TomlTable::quantity(const std::string& key, const Dimension& d) const {
  note(key, "quantity", unit_of(d), nullptr);
  const Quiet q(*this);
  const double x = to_quantity(get(key), key, d);
  if (!std::isfinite(x)) fail(key, "must be finite");
  return x;
}
double TomlTable::quantity(const std::string& key, const Dimension& d, double fallback) const {
  const std::string text = default_text(fallback, d);
  note(key, "quantity", unit_of(d), &text);
  const Quiet q(*this);
  return has(key) ? quantity(key, d) : fallback;
}

std::vector<double> TomlTable::quantities(const std::string& key, const Dimension& d) const {
  note(key, "array of quantities", unit_of(d), nullptr);
  const Quiet q(*this);
  const toml::value& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array of quantities in {}", si_unit(d)));
  std::vector<double> out;
  for (const auto& e : v.as_array()) {
    out.push_back(to_quantity(e, key, d));
    if (!std::isfinite(out.back())) fail(key, fmt::format("element {} must be finite", out.size()));
  }
  return out;
}

Vec3 TomlTable::vector(const std::string& key, const Dimension& d) const {
  note(key, "vector [x, y, z]", unit_of(d), nullptr);
  const Quiet quiet(*this);
  const std::vector<double> q = quantities(key, d);
  if (q.size() != 3) fail(key, "expected 3 components [x, y, z]");
  return Vec3(q[0], q[1], q[2]);
}
Vec3 TomlTable::vector(const std::string& key, const Dimension& d, const Vec3& fallback) const {
  const std::string text = fmt::format("[{:g}, {:g}, {:g}]{}", fallback.x(), fallback.y(), fallback.z(), d == dim::none ? "" : " " + si_unit(d));
  note(key, "vector [x, y, z]", unit_of(d), &text);
  const Quiet q(*this);
  return has(key) ? vector(key, d) : fallback;
}

std::string TomlTable::string(const std::string& key) const {
  note(key, "string", "", nullptr);
  const Quiet q(*this);
  const toml::value& v = get(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.as_string().str;
}
std::string TomlTable::string(const std::string& key, const std::string& fallback) const {
  const std::string text = "\"" + fallback + "\"";
  note(key, "string", "", &text);
  const Quiet q(*this);
  return has(key) ? string(key) : fallback;
}

long TomlTable::integer(const std::string& key) const {
  note(key, "integer", "", nullptr);
  const Quiet q(*this);
  const toml::value& v = get(key);
  if (!v.is_integer()) fail(key, "expected an integer");
  return static_cast<long>(v.as_integer());
}
long TomlTable::integer(const std::string& key, long fallback) const {
  const std::string text = std::to_string(fallback);
  note(key, "integer", "", &text);
  const Quiet q(*this);
  return has(key) ? integer(key) : fallback;
}
long TomlTable::integer_in(const std::string& key, long lo, long hi, const std::string& meaning) const {
  note(key, "integer", "", nullptr);
  const std::string constraint = fmt::format("must be in [{}, {}]{}", lo, hi, meaning.empty() ? "" : " (" + meaning + ")");
  if (KeyCatalogue* c = KeyCatalogue::active()) c->constraint(section(), key, constraint);
  const Quiet q(*this);
  const long x = integer(key);
  if (x < lo || x > hi) fail(key, constraint);
  return x;
}
long TomlTable::integer_in(const std::string& key, long fallback, long lo, long hi, const std::string& meaning) const {
  const std::string text = std::to_string(fallback);
  note(key, "integer", "", &text);
  if (KeyCatalogue* c = KeyCatalogue::active())
    c->constraint(section(), key, fmt::format("must be in [{}, {}]{}", lo, hi, meaning.empty() ? "" : " (" + meaning + ")"));
  const Quiet q(*this);
  return has(key) ? integer_in(key, lo, hi, meaning) : fallback;
}

bool TomlTable::boolean(const std::string& key, bool fallback) const {
  const std::string text = fallback ? "true" : "false";
  note(key, "boolean", "", &text);
  const Quiet q(*this);
  if (!has(key)) return fallback;
  const toml::value& v = get(key);
  if (!v.is_boolean()) fail(key, "expected true or false");
  return v.as_boolean();
}

TomlTable TomlTable::table(const std::string& key) const {
  note(key, "table", "", nullptr);
  const Quiet q(*this);
  const toml::value& v = get(key);
  if (!v.is_table()) fail(key, "expected a table");
  return TomlTable(v, file_, where_.empty() ? "[" + key + "]" : where_ + "." + key);
}

std::optional<TomlTable> TomlTable::optional_table(const std::string& key) const {
  const std::string text = "none";
  note(key, "table", "", &text);
  const Quiet q(*this);
  if (!has(key)) return std::nullopt;
  return table(key);
}

std::vector<TomlTable> TomlTable::tables(const std::string& key) const {
  const std::string text = "none";
  note(key, "array of tables", "", &text);
  const Quiet q(*this);
  std::vector<TomlTable> out;
  if (!has(key)) return out;
  const toml::value& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array of tables ([[{}]])", key));
  size_t k = 0;
  for (const auto& e : v.as_array()) {
    if (!e.is_table()) fail(key, fmt::format("expected an array of tables ([[{}]])", key));
    out.emplace_back(e, file_, fmt::format("[[{}]] #{}", key, ++k));
  }
  return out;
}

void TomlTable::finish() const {
  if (KeyCatalogue* c = KeyCatalogue::active()) {
    const std::string name = std::filesystem::path(file_).filename().string(), here = section();
    for (const auto& [k, value] : v_->as_table())
      if (!catalogue_before_.count(k)) c->present(here, k, name);
  }
  for (const auto& [k, v] : v_->as_table()) {
    if (used_.count(k)) continue;
    std::string allowed;
    for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
    throw Error(fmt::format("{}:{}: {}: unknown key '{}' (allowed here: {})", file_, v.location().line(),
                            where_.empty() ? "top level" : where_, k, allowed));
  }
}

std::string override_toml_key(const std::string& text, const std::string& dotted_key, const std::string& value) {
  const size_t dot = dotted_key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == dotted_key.size() || dotted_key.find('.', dot + 1) != std::string::npos)
    throw Error(fmt::format("--set '{}': expected section.key", dotted_key));
  std::string section = dotted_key.substr(0, dot);
  const std::string key = dotted_key.substr(dot + 1);
  // "material[1].youngs": the second [[material]] table; "material.youngs": the only one
  long index = -1;
  if (const size_t open = section.find('['); open != std::string::npos) {
    const std::string n = section.substr(open + 1, section.size() - open - 2);
    if (section.back() != ']' || n.empty() || n.find_first_not_of("0123456789") != std::string::npos || n.size() > 6)
      throw Error(fmt::format("--set '{}': expected section.key or section[i].key (i from 0)", dotted_key));
    index = std::stol(n);
    section = section.substr(0, open);
  }
  auto trim = [](std::string s) {
    const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  long header = -1, found = -1, tables = 0;
  bool inside = false;
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string l = trim(lines[k]);
    if (!l.empty() && l[0] == '[') {
      if (l == "[[" + section + "]]") {
        inside = index >= 0 ? tables == index : tables == 0;
        ++tables;
      } else {
        inside = index < 0 && l == "[" + section + "]";
      }
      if (inside) header = static_cast<long>(k);
      continue;
    }
    if (!inside) continue;
    const size_t eq = l.find('=');
    if (eq != std::string::npos && trim(l.substr(0, eq)) == key) found = static_cast<long>(k);
  }
  if (index < 0 && tables > 1)
    throw Error(fmt::format("--set '{}': there are {} [[{}]] tables; name one as {}[i].{} (i from 0)", dotted_key, tables, section, section, key));
  if (header < 0) {
    if (index >= 0) throw Error(fmt::format("--set '{}': there is no [[{}]] table number {} (from 0; {} in the file)", dotted_key, section, index, tables));
    throw Error(fmt::format("--set '{}': there is no [{}] section", dotted_key, section));
  }
  const std::string line = key + " = " + value + "  # set on the command line";
  if (found >= 0) lines[static_cast<size_t>(found)] = line;
  else lines.insert(lines.begin() + header + 1, line);
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string apply_toml_sets(std::string text, const std::vector<std::string>& sets) {
  for (const auto& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos) throw Error(fmt::format("--set '{}': expected section.key=value", s));
    text = override_toml_key(text, s.substr(0, eq), s.substr(eq + 1));
  }
  return text;
}

std::string toml_value_text(const toml::value& v) {
  const auto loc = v.location();
  const std::string line = loc.line_str();
  if (loc.column() >= 1 && loc.region() > 0 && loc.column() - 1 + loc.region() <= line.size())
    return line.substr(loc.column() - 1, loc.region());
  std::string s = toml::format(v, 0, 17, true, true);
  while (!s.empty() && s.back() == '\n') s.pop_back();
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

std::vector<std::string> keys_in_file_order(const toml::value& table) {
  std::vector<std::pair<std::pair<size_t, size_t>, std::string>> keyed;
  for (const auto& [k, v] : table.as_table()) keyed.push_back({{v.location().line(), v.location().column()}, k});
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::string> out;
  for (const auto& [at, k] : keyed) out.push_back(k);
  return out;
}

}  // namespace porelab

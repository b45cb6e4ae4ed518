#include "porelab/key_catalogue.h"

#include <fmt/format.h>

#include <algorithm>
#include <regex>
#include <stdexcept>
#include <vector>

namespace porelab {

namespace {
thread_local KeyCatalogue* current = nullptr;

// Markdown table cell: no pipes or line breaks.
std::string cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

std::string joined(const std::set<std::string>& items, const std::string& sep, size_t most = 0) {
  std::string out;
  size_t n = 0;
  for (const auto& s : items) {
    if (most && n == most) {
      out += fmt::format("{}+{} more", sep, items.size() - most);
      break;
    }
    out += (n++ ? sep : "") + s;
  }
  return out;
}
}  // namespace

KeyCatalogue* KeyCatalogue::active() { return current; }

KeyCatalogue::Recording::Recording(KeyCatalogue& c) {
  if (current) throw std::logic_error("KeyCatalogue: one recording at a time");
  current = &c;
}
KeyCatalogue::Recording::~Recording() { current = nullptr; }

std::string catalogue_section(const std::string& where) {
  if (where.empty()) return "top level";
  static const std::regex index(" #[0-9]+");
  return std::regex_replace(where, index, "");
}

void KeyCatalogue::note(const std::string& section, const std::string& key, const std::string& kind, const std::string& unit,
                        const std::string* fallback) {
  order_.emplace(section, static_cast<int>(order_.size()));
  Entry& e = sections_[section][key];
  if (e.kind.empty()) e.kind = kind;
  if (e.unit.empty()) e.unit = unit;
  if (fallback) e.defaults.insert(*fallback);
  else e.required = true;
}

void KeyCatalogue::tested(const std::string& section, const std::string& key) {
  order_.emplace(section, static_cast<int>(order_.size()));
  sections_[section][key].tested = true;
}

void KeyCatalogue::document_default(const std::string& section, const std::string& key, const std::string& text) {
  order_.emplace(section, static_cast<int>(order_.size()));
  sections_[section][key].default_doc = text;
}

void KeyCatalogue::constraint(const std::string& section, const std::string& key, const std::string& text) {
  order_.emplace(section, static_cast<int>(order_.size()));
  sections_[section][key].constraints.insert(text);
}

void KeyCatalogue::present(const std::string& section, const std::string& key, const std::string& file) {
  order_.emplace(section, static_cast<int>(order_.size()));
  sections_[section][key].files.insert(file);
}

std::string KeyCatalogue::markdown() const {
  std::vector<std::pair<int, std::string>> by_order;
  for (const auto& [name, n] : order_) by_order.emplace_back(n, name);
  std::sort(by_order.begin(), by_order.end());
  std::string out;
  for (const auto& [n, name] : by_order) {
    const auto& keys = sections_.at(name);
    out += fmt::format("\n### `{}`\n\n| key | kind | unit (SI) | default | constraints | set in |\n|---|---|---|---|---|---|\n", name);
    for (const auto& [key, e] : keys) {
      // the default: the reader's words, the value(s) it falls back to, "required", or "conditional"
      // (looked up without a default only where another key asks for it)
      std::string def = !e.default_doc.empty() ? e.default_doc
                        : !e.defaults.empty()  ? joined(e.defaults, " or ", 3)
                        : e.required && !e.tested ? "required"
                                                  : "conditional";
      if (e.default_doc.empty() && !e.defaults.empty() && e.required && !e.tested) def += " (required in some cases)";
      out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", key, e.kind.empty() ? "—" : cell(e.kind), cell(e.unit), cell(def),
                         cell(joined(e.constraints, "; ")), cell(joined(e.files, ", ", 3)));
    }
  }
  return out;
}

std::string key_reference(const std::string& title, const std::string& intro, const std::vector<std::string>& files,
                          const std::function<void(const std::string& file)>& read) {
  KeyCatalogue c;
  {
    const KeyCatalogue::Recording recording(c);
    for (const auto& f : files) read(f);
  }
  std::string out = fmt::format("# {}\n\n{}\n", title, intro);
  out += "\nColumns: the key; its kind; the SI unit a plain number is read in (a string with units, e.g. \"6.9 MPa\", is converted); "
         "the default when the key is left out (\"required\": it must be given; \"conditional\": needed only with the keys its "
         "constraints name; \"none\": the section is optional); the "
         "constraints the reader checks (an input outside them is refused with the file, line, key and constraint); example "
         "files that set the key.  A dash for the kind: the reader tests for the key, and its kind shows once a file read for this "
         "page sets it.\n";
  out += c.markdown();
  out += "\n## Files read for this page\n\n";
  for (const auto& f : files) out += fmt::format("- `{}`\n", f);
  return out;
}

}  // namespace porelab

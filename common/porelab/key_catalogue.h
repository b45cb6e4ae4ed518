// The input-key reference, recorded from the readers themselves: while a KeyCatalogue is active
// (KeyCatalogue::Recording), every TomlTable lookup notes its section, key, kind (quantity with its
// SI unit, integer, string, boolean, table, array of tables), default and the constraints the
// reader checks (TomlTable::require, integer_in), and which files used it.  `porescale keys` and
// `reservoir keys` read the project's scenes and fields this way and print the reference as
// Markdown (docs/scene-keys.md, docs/field-keys.md; ./porelab keys regenerates them, and a test
// fails when they differ from what the readers accept).  A key a reader never looks up in any of
// the files read is not listed; a constraint checked only on an error path (TomlTable::fail) is
// listed once a file triggers it.
#pragma once
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace porelab {

class KeyCatalogue {
 public:
  struct Entry {
    std::string kind;                 // "quantity", "integer", "string", "boolean", "table", ...
    std::string unit;                 // SI unit of a quantity ("Pa", "m s^-2"), "1" dimensionless
    std::set<std::string> defaults;   // as the reader falls back to them; empty: required
    bool required = false;            // read somewhere without a default
    bool tested = false;              // the reader tests for it (TomlTable::has): then conditional, not required
    std::string default_doc;          // the reader's own words for a scene-dependent default
    std::set<std::string> constraints;
    std::set<std::string> files;      // the files (names only) that set this key
  };

  // The active catalogue of this thread, or null (the readers then note nothing).
  static KeyCatalogue* active();
  // Makes `c` active for its lifetime (one at a time).
  class Recording {
   public:
    explicit Recording(KeyCatalogue& c);
    ~Recording();
    Recording(const Recording&) = delete;
    Recording& operator=(const Recording&) = delete;
  };

  // section: "top level", "[run]", "[[material]]", "[[group]].region", ...  (array indices dropped)
  void note(const std::string& section, const std::string& key, const std::string& kind, const std::string& unit,
            const std::string* fallback);
  void constraint(const std::string& section, const std::string& key, const std::string& text);
  void tested(const std::string& section, const std::string& key);
  void document_default(const std::string& section, const std::string& key, const std::string& text);
  void present(const std::string& section, const std::string& key, const std::string& file);

  // Markdown: a table per section (key, kind, unit, default, constraints, set in), sections in
  // order of first use.
  std::string markdown() const;
  const std::map<std::string, std::map<std::string, Entry>>& sections() const { return sections_; }

 private:
  std::map<std::string, std::map<std::string, Entry>> sections_;
  std::map<std::string, int> order_;
};

// The reference page: `title`, `intro`, the tables recorded while `read` read each of `files`
// (in that order; a file that fails to read throws), and the list of files read.
std::string key_reference(const std::string& title, const std::string& intro, const std::vector<std::string>& files,
                          const std::function<void(const std::string& file)>& read);

// "[[material]] #2" -> "[[material]]", "[[group]] #1.region" -> "[[group]].region", "" -> "top level".
std::string catalogue_section(const std::string& where);

}  // namespace porelab

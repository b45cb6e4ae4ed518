// The bad-input catalogue (tests/data/bad_input/catalogue.toml): over 100 bad scenes, fields,
// particle files, tables, ROCKTAB files, calibration files and command lines, each run through the
// built `porescale`, `reservoir`, `upscale` or `calibrate` binary.  Every case asserts the exit status (2 for bad input, 3 for
// a run found unstable), that no signal ended the program, that it finished within 60 s, and
// that stderr names the file, key or line and the broken constraint (each `expect` string,
// case-insensitive).  Every child runs with OMP_NUM_THREADS=1 and a private scratch directory.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <toml.hpp>
#include <vector>

#include "scratch.h"
#include "spawn.h"

#if !defined(PORESCALE_EXE) || !defined(RESERVOIR_EXE) || !defined(UPSCALE_EXE) || !defined(CALIBRATE_EXE) || !defined(PORELAB_TEST_DATA_DIR)
#error "tests/CMakeLists.txt defines PORESCALE_EXE, RESERVOIR_EXE, UPSCALE_EXE, CALIBRATE_EXE and PORELAB_TEST_DATA_DIR"
#endif

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name, run;
  std::map<std::string, std::string> files;  // key -> content
  std::vector<std::string> expect;
  int code = 2;
};

// base key -> file name in the case directory ("fake_h5" -> "fake.h5")
std::string file_name(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"scene", "scene.toml"},          {"scene_particles", "scene_particles.toml"}, {"particles", "particles.csv"},
      {"field", "field.toml"},          {"field_table", "field_table.toml"},         {"field_rocktab", "field_rocktab.toml"},
      {"table", "table.csv"},           {"rocktab", "rocktab.inc"},                  {"calib", "calib.toml"}};
  if (auto it = names.find(key); it != names.end()) return it->second;
  std::string n = key;
  if (const size_t u = n.rfind('_'); u != std::string::npos) n[u] = '.';
  return n;
}

std::vector<Case> load_cases() {
  const std::string path = std::string(PORELAB_TEST_DATA_DIR) + "/bad_input/catalogue.toml";
  const toml::value root = toml::parse(path);
  std::map<std::string, std::string> base;
  for (const auto& [k, v] : toml::find(root, "base").as_table()) base[k] = v.as_string().str;
  std::vector<Case> cases;
  for (const auto& c : toml::find(root, "case").as_array()) {
    Case k;
    k.name = toml::find<std::string>(c, "name");
    k.run = toml::find<std::string>(c, "run");
    k.files = base;
    if (c.contains("edit"))
      for (const auto& e : toml::find(c, "edit").as_array()) {
        const std::string key = e.as_array().at(0).as_string().str, from = e.as_array().at(1).as_string().str,
                          to = e.as_array().at(2).as_string().str;
        std::string& text = k.files.at(key);
        const size_t at = text.find(from);
        if (at == std::string::npos) throw std::runtime_error(k.name + ": '" + from + "' is not in base " + key);
        text.replace(at, from.size(), to);
      }
    if (c.contains("text"))
      for (const auto& [key, v] : toml::find(c, "text").as_table()) k.files[key] = v.as_string().str;
    if (c.contains("big"))
      for (const auto& [key, v] : toml::find(c, "big").as_table()) {
        const auto& a = v.as_array();
        std::string text = a.at(0).as_string().str;
        const std::string unit = a.at(1).as_string().str;
        for (long n = a.at(2).as_integer(); n > 0; --n) text += unit;
        k.files[key] = text + a.at(3).as_string().str;
      }
    for (const auto& e : toml::find(c, "expect").as_array()) k.expect.push_back(e.as_string().str);
    if (c.contains("code")) k.code = static_cast<int>(toml::find<long>(c, "code"));
    cases.push_back(std::move(k));
  }
  return cases;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

void PrintTo(const Case& c, std::ostream* os) { *os << "'" << c.name << "': " << c.run; }

class BadInput : public testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitsWithItsCodeAndNamesTheProblem) {
  const Case& c = GetParam();
  std::string id = c.name;
  for (char& ch : id)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  const fs::path dir = porelab_test::scratch_dir("bad_" + id);
  for (const auto& [key, text] : c.files) std::ofstream(dir / file_name(key), std::ios::binary) << text;
  std::string line = c.run;
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (size_t at; (at = line.find(from)) != std::string::npos;) line.replace(at, from.size(), to);
  };
  for (const auto& [key, text] : c.files) replace_all("{" + key + "}", (dir / file_name(key)).string());
  replace_all("{dir}", dir.string());
  std::vector<std::string> argv;
  std::istringstream words(line);
  for (std::string w; words >> w;) argv.push_back(w);
  ASSERT_FALSE(argv.empty());
  if (argv[0] == "porescale") argv[0] = PORESCALE_EXE;
  else if (argv[0] == "reservoir") argv[0] = RESERVOIR_EXE;
  else if (argv[0] == "upscale") argv[0] = UPSCALE_EXE;
  else if (argv[0] == "calibrate") argv[0] = CALIBRATE_EXE;
  else FAIL() << "unknown program " << argv[0];

  const porelab_test::Outcome r = porelab_test::spawn(argv, dir);
  ASSERT_FALSE(r.timed_out) << c.run << ": still running after 60 s";
  ASSERT_EQ(r.signal, 0) << c.run << ": ended by signal " << r.signal << "\n" << r.err;
  EXPECT_EQ(r.code, c.code) << c.run << "\n" << r.err;
  const std::string err = lower(r.err);
  for (const auto& e : c.expect) EXPECT_NE(err.find(lower(e)), std::string::npos) << "'" << e << "' missing from stderr:\n" << r.err;
  EXPECT_EQ(r.err.find("/tmp/porelab-restart"), std::string::npos) << "an internal temporary name in the message";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, testing::ValuesIn(load_cases()), [](const testing::TestParamInfo<Case>& info) {
  std::string n = info.param.name;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

TEST(BadInputCatalogue, HasAtLeastAHundredCasesOverEveryReader) {
  const std::vector<Case> cases = load_cases();
  EXPECT_GE(cases.size(), 100u);
  for (const char* reader : {"scene ", "particle file", "cli ", "field ", "table ", "rocktab", "reservoir cli", "calibrate "}) {
    const long n = std::count_if(cases.begin(), cases.end(), [&](const Case& c) { return c.name.rfind(reader, 0) == 0; });
    EXPECT_GE(n, 5) << reader;
  }
}

}  // namespace

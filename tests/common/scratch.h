// Scratch folders for tests: <tmp>/porelab_test_XXXXXX/<name> (mkdtemp: private, not
// predictable), one root per test process, removed when the test binary ends (a gtest global
// environment registered once by this header).
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace porelab_test {

inline std::filesystem::path scratch_root() {
  static const std::filesystem::path root = [] {
    std::string t = (std::filesystem::temp_directory_path() / "porelab_test_XXXXXX").string();
    if (!mkdtemp(t.data())) throw std::runtime_error("scratch: mkdtemp failed for " + t);
    return std::filesystem::path(t);
  }();
  return root;
}

struct ScratchCleanup : testing::Environment {
  void TearDown() override { std::filesystem::remove_all(scratch_root()); }
};
[[maybe_unused]] inline const testing::Environment* const scratch_cleanup = testing::AddGlobalTestEnvironment(new ScratchCleanup);

// An empty, existing folder `name`.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = scratch_root() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A file path `name` in the (existing) scratch root.
inline std::filesystem::path scratch_file(const std::string& name) {
  std::filesystem::create_directories(scratch_root());
  return scratch_root() / name;
}

}  // namespace porelab_test

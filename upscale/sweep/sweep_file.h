// Sweep files of `upscale run`: a virtual-lab sweep over porescale scene keys (TOML).
//
//   [sweep]
//   name = "small oedometer"         # default: the file's stem
//   scene = "oedometer_small.toml"   # base lab scene, relative to this file; must have a [test]
//   replicates = 2                   # packing seeds [run] seed + 0, 1, ... (default 1, at most 1000)
//   tables = ["uniaxial_strain"]     # tables to build (default: the one the base test kind makes)
//   [axes]                           # scene keys "section.key" = [values in order]
//   "test.confining_stress" = ["0.69 MPa", "2 MPa"]
//   [set]                            # fixed overrides of every point
//   "output.frames" = 2
//
// Points: the Cartesian product of the axes in file order (the last axis varies fastest), each
// with `replicates` seeds (the replicate varies fastest of all), at most 100000.  A point's
// canonical scene text is the base text with the [set] overrides, then its axis values, then
// `run.seed` applied by porescale's override_scene_text (values pass through as TOML text, so
// units are accepted wherever the scene takes them); its SHA-256 identifies the point.
// Checks (each a porelab::Error naming the file, line and key): unknown keys, an empty axis,
// duplicate values on an axis (numbers and quantity strings compared in SI), numeric values that
// are not strictly increasing or strictly decreasing, axes on run.seed (use replicates) or
// test.kind, a base scene that is missing or has no [test], a table the base test kind cannot
// make, dissolution_weakening without exactly one numeric axis on bonds.lambda or
// bonds.remove_fraction, and keys the scene does not have.  check_points_load then loads each distinct axis
// combination's scene into a throwaway Simulation (packings are built; replicates, which differ
// only in run.seed, are not loaded again), so wrong units and out-of-range values are found
// before anything runs.
#pragma once
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace upscale::sweep {

inline constexpr long kMaxReplicates = 1000;
inline constexpr size_t kMaxPoints = 100000;

// The tables a sweep can build and the base test kind each needs.
struct TableKind {
  const char* table;
  const char* test_kind;
};
inline constexpr TableKind kTableKinds[] = {
    {"uniaxial_strain", "uniaxial_strain"},
    {"triaxial_strength", "triaxial"},
    {"stressed_dissolution", "stressed_dissolution"},
    {"dissolution_weakening", "triaxial"},
};

struct AxisValue {
  std::string toml;        // the value's TOML text as written (the scene override)
  nlohmann::json written;  // the same value as JSON (manifest)
  std::optional<double> si;  // SI value of a number or a quantity string
};

struct Axis {
  std::string key;  // "section.key" of the scene
  size_t line = 0;  // in the sweep file
  std::vector<AxisValue> values;
};

struct FixedValue {
  std::string key, toml;
  size_t line = 0;
};

struct Point {
  size_t index = 0;
  std::vector<size_t> value;  // index into each axis's values
  long replicate = 0;
  int64_t seed = 0;
  std::string scene_text;
  std::string scene_sha256;
};

struct Sweep {
  std::filesystem::path path;  // the sweep file, as given
  std::string text;            // its text
  std::string name;
  std::filesystem::path scene_path;  // the base scene (relative names in it resolve from there)
  std::string test_kind;             // the base scene's [test] kind (after [set])
  long replicates = 1;
  std::vector<std::string> tables;
  std::vector<Axis> axes;
  std::vector<FixedValue> set;
  std::vector<Point> points;

  size_t combinations() const { return points.size() / static_cast<size_t>(replicates); }
  // "test.confining_stress = "2 MPa", replicate 1" (for messages and progress)
  std::string describe(const Point& p) const;
};

// Reads and checks a sweep file and expands its points (no scene is built).
Sweep read_sweep(const std::filesystem::path& path);

// Loads the scene of each distinct axis combination (replicate 0) into a throwaway Simulation;
// a refusal names the sweep file, the line and key of the axis (or [set] value) the scene's
// message is about, else the point's values, and the scene's own message.
void check_points_load(const Sweep& sweep);

}  // namespace upscale::sweep

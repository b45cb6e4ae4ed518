// Scene validation (docs/scene-keys.md, docs/outputs.md): a bad scene is an Error naming the file, the key (with
// its section, and the line where the scene has one) and the broken constraint — never a silent
// default.  Each case edits one line of a valid base scene and checks the message for the file
// name, the key and the constraint words.  Then the positive side: the base scene builds with
// the expected counts, settings and modules, and only the physics a scene names is built (no
// [[wall]]: no walls; no [gravity]: none).  Last, the `source = "frame"` particle source
// (scene/scene_particles.h) against a run.h5 written here by RunWriter: state taken over by id,
// materials mapped by name, frame counting from either end, and its errors.
#include <gtest/gtest.h>

#include "scratch.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "engine/simulation.h"
#include "core/types.h"
#include "porelab/h5.h"
#include "io/output.h"
#include "scene/scene.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

using porelab_test::scratch_dir;

const std::string kFile = "bad_scene.toml";

// 27 spheres (3 x 3 x 3 simple cubic, R = 1 mm, spacing 2.2 mm) over a floor, with gravity.
const std::string kBase = R"([run]
name = "base"
steps = 100
seed = 3

[output]
frames = 2

[gravity]
acceleration = [0, 0, "-9.81 m/s^2"]

[contact]
law = "hertz_mindlin"

[[material]]
name = "glass"
density = "2500 kg/m^3"
youngs = "100 MPa"
poisson = 0.3
restitution = 0.5

[particles]
source = "lattice"
lattice = "simple_cubic"
radius = "1 mm"
spacing = "2.2 mm"
min = [0, 0, 0]
max = ["6.6 mm", "6.6 mm", "6.6 mm"]

[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
)";

// kBase with the first line starting with `from` replaced by `to` ("" deletes it).
std::string edit(const std::string& from, const std::string& to, const std::string& text = kBase) {
  const size_t at = text.find("\n" + from);
  EXPECT_NE(at, std::string::npos) << "no line '" << from << "' in the scene";
  if (at == std::string::npos) return text;
  const size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + to + (to.empty() ? "" : "\n") + text.substr(end + 1);
}

// 1-based line of the first line starting with `prefix`.
int line_of(const std::string& text, const std::string& prefix) {
  int line = 1;
  for (size_t pos = 0; pos < text.size();) {
    if (text.compare(pos, prefix.size(), prefix) == 0) return line;
    pos = text.find('\n', pos);
    if (pos == std::string::npos) break;
    ++pos;
    ++line;
  }
  ADD_FAILURE() << "no line '" << prefix << "'";
  return -1;
}

// The Error message of loading `text` (named `path`), or a test failure if it loads.
std::string error_of(const std::string& text, const std::string& path = kFile) {
  Simulation sim;
  try {
    load_scene_text(text, path, sim);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the scene loaded without error:\n" << text;
  return "";
}

// Every word in `words` occurs in `message`.
void expect_contains(const std::string& message, std::initializer_list<std::string> words) {
  for (const auto& w : words) EXPECT_NE(message.find(w), std::string::npos) << "'" << w << "' missing from:\n" << message;
}




}  // namespace

// ---------------------------------------------------------------------------------------------
// Errors

TEST(SceneErrors, UnknownKeyNamesKeySectionLineAndAllowedKeys) {
  const std::string text = edit("poisson = 0.3", "poisson = 0.3\nyoung = \"1 GPa\"");
  const std::string m = error_of(text);
  expect_contains(m, {kFile + ":" + std::to_string(line_of(text, "young =")) + ":", "[[material]] #1", "unknown key 'young'",
                      "allowed here", "youngs"});

  const std::string run = error_of(edit("seed = 3", "seed = 3\nstep = 5"));
  expect_contains(run, {kFile, "[run]", "unknown key 'step'", "steps"});

  const std::string section = error_of(kBase + "\n[fluid]\nviscosity = \"1 cP\"\n");  // a section this engine lacks
  expect_contains(section, {kFile, "top level", "unknown key 'fluid'"});
}

TEST(SceneErrors, MissingRequiredKey) {
  const std::string m = error_of(edit("youngs = \"100 MPa\"", ""));
  expect_contains(m, {kFile, "[[material]] #1", "missing required key 'youngs'"});
  expect_contains(error_of(edit("law = \"hertz_mindlin\"", "")), {kFile, "[contact]", "missing required key 'law'"});
  const std::string no_particles = kBase.substr(0, kBase.find("[particles]")) + kBase.substr(kBase.find("[[wall]]"));
  expect_contains(error_of(no_particles), {kFile, "missing required key 'particles'"});
  expect_contains(error_of(edit("radius = \"1 mm\"", "")), {kFile, "[particles]", "missing required key 'radius'"});
}

TEST(SceneErrors, WrongUnit) {
  const std::string text = edit("youngs = \"100 MPa\"", "youngs = \"4 m\"");
  const std::string m = error_of(text);
  expect_contains(m, {kFile + ":" + std::to_string(line_of(text, "youngs")) + ":", "[[material]] #1", "key 'youngs'", "\"4 m\"",
                      "has dimension m", "Pa", "string with units"});
  expect_contains(error_of(edit("radius = \"1 mm\"", "radius = \"1 kg\"")), {kFile, "[particles]", "key 'radius'", "expected m"});
  expect_contains(error_of(edit("radius = \"1 mm\"", "radius = \"1 furlong\"")), {kFile, "key 'radius'", "unknown unit 'furlong'"});
  expect_contains(error_of(edit("radius = \"1 mm\"", "radius = true")), {kFile, "key 'radius'", "expected a number in m"});
}

TEST(SceneErrors, OutOfRangeValues) {
  struct Case {
    std::string from, to, key, constraint;
  };
  const std::vector<Case> cases = {
      {"poisson = 0.3", "poisson = 0.5", "poisson", "must be in [0, 0.5)"},
      {"poisson = 0.3", "poisson = -0.1", "poisson", "must be in [0, 0.5)"},
      {"restitution = 0.5", "restitution = 0", "restitution", "must be in (0, 1]"},
      {"radius = \"1 mm\"", "radius = \"-1 mm\"", "radius", "must be > 0"},
      {"seed = 3", "seed = 3\nsafety = 0.7", "safety", "must be in (0, 0.5]"},
      {"density = \"2500 kg/m^3\"", "density = 0", "density", "must be in (0, 1e5]"},
      {"steps = 100", "steps = -1", "steps", "must be in [0, "},
      {"seed = 3", "seed = 3\ndensity_scale = 0.5", "density_scale", "must be in [1, 1e12]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string text = edit(c.from, c.to);
    const std::string m = error_of(text);
    const std::string line = c.to.substr(c.to.rfind('\n') + 1);
    // the value as written (floats to 15 digits: 0.7, not 0.69999999999999996)
    const std::string value = line.substr(line.find("= ") + 2);
    expect_contains(m, {kFile + ":" + std::to_string(line_of(text, line)) + ":", "key '" + c.key + "' = " + value + ": " + c.constraint});
  }
  // porosity of a random packing
  const std::string random_particles = R"([particles]
source = "random"
region = "box"
min = [0, 0, 0]
max = ["6 mm", "6 mm", "6 mm"]
diameter = "1 mm"
porosity = 1.2
)";
  const std::string text = kBase.substr(0, kBase.find("[particles]")) + random_particles + kBase.substr(kBase.find("\n[[wall]]"));
  expect_contains(error_of(text), {kFile + ":" + std::to_string(line_of(text, "porosity")) + ":", "[particles]", "key 'porosity'",
                                   "must be in (0, 1)"});
}

TEST(SceneErrors, UnknownContactLaw) {
  const std::string m = error_of(edit("law = \"hertz_mindlin\"", "law = \"jkr\""));
  expect_contains(m, {kFile, "[contact]", "key 'law'", "\"jkr\"", "unknown contact law 'jkr'", "hertz_mindlin", "linear"});
}

TEST(SceneErrors, StepsAndDurationExclusive) {
  expect_contains(error_of(edit("steps = 100", "steps = 100\nduration = \"1 ms\"")),
                  {kFile, "[run]", "duration", "give exactly one of 'steps' and 'duration'"});
  expect_contains(error_of(edit("steps = 100", "")), {kFile, "[run]", "steps", "give exactly one of 'steps' and 'duration'"});
}

TEST(SceneErrors, TimeStepLargerThanAutomaticAtInitialize) {
  // 1 ms is far above 0.2 x the Hertz time scale of 1 mm glass spheres (~5 us): loading succeeds,
  // initialising refuses it
  const std::string text = edit("seed = 3", "seed = 3\ndt = \"1 ms\"");
  Simulation sim;
  const Scene scene = load_scene_text(text, kFile, sim);
  try {
    sim.initialize();
    ADD_FAILURE() << "initialize accepted dt = 1 ms";
  } catch (const Error& e) {
    expect_contains(e.what(), {"time step 0.001 s exceeds the automatic stable step", "may only lower it"});
  }
  // the scene layer adds file and key
  Simulation sim2;
  const Scene scene2 = load_scene_text(text, kFile, sim2);
  try {
    initialize_scene(scene2, sim2);
    ADD_FAILURE() << "initialize_scene accepted dt = 1 ms";
  } catch (const Error& e) {
    expect_contains(e.what(), {kFile, "[run] key 'dt'", "exceeds the automatic stable step", "may only lower it"});
  }
  // a smaller dt is taken as given
  Simulation sim3;
  const Scene scene3 = load_scene_text(edit("seed = 3", "seed = 3\ndt = \"1 us\""), kFile, sim3);
  initialize_scene(scene3, sim3);
  EXPECT_EQ(sim3.dt(), 1e-6);
  EXPECT_GT(sim3.dt_automatic(), 1e-6);
}

// Density scaling multiplies every mass and rotational inertia by S, so the automatic step (a
// sqrt(m/k) time scale) grows by sqrt(S); the summary names the factor.
TEST(SceneBuild, DensityScaleMultipliesMassesAndStretchesTheStep) {
  Simulation plain, scaled;
  const Scene a = load_scene_text(kBase, kFile, plain);
  const Scene b = load_scene_text(edit("seed = 3", "seed = 3\ndensity_scale = 100"), kFile, scaled);
  initialize_scene(a, plain);
  initialize_scene(b, scaled);
  EXPECT_EQ(a.run.density_scale, 1.0);
  EXPECT_EQ(b.run.density_scale, 100.0);
  ASSERT_EQ(plain.particles().size(), scaled.particles().size());
  for (size_t i = 0; i < plain.particles().size(); ++i) {
    EXPECT_NEAR(scaled.particles().mass[i] / plain.particles().mass[i], 100.0, 1e-12);
    EXPECT_NEAR(plain.particles().inv_inertia[i] / scaled.particles().inv_inertia[i], 100.0, 1e-12);
  }
  EXPECT_NEAR(scaled.dt() / plain.dt(), 10.0, 1e-9);
}

TEST(SceneErrors, UnknownMaterialOnWall) {
  const std::string text = edit("normal = [0, 0, 1]", "normal = [0, 0, 1]\nmaterial = \"steel\"");
  expect_contains(error_of(text), {kFile + ":" + std::to_string(line_of(text, "material =")) + ":", "[[wall]] #1", "key 'material'",
                                   "\"steel\"", "no [[material]] of this name"});
}

TEST(SceneErrors, MissingParticleFileNamesTheFile) {
  const std::string particles = "[particles]\nsource = \"file\"\nfile = \"no_such_spheres.txt\"\n";
  const std::string text = kBase.substr(0, kBase.find("[particles]")) + particles + kBase.substr(kBase.find("\n[[wall]]"));
  const std::string m = error_of(text, "/some/folder/" + kFile);
  expect_contains(m, {"/some/folder/" + kFile, "[particles]", "key 'file'", "/some/folder/no_such_spheres.txt", "cannot open"});
}

TEST(SceneErrors, ParticleFileMaterials) {
  // with two materials a 4-column file needs `material`; a 5-column one names each sphere's own
  const fs::path dir = scratch_dir("particle_file");
  const std::string two = edit("[particles]", "[[material]]\nname = \"clay\"\ndensity = 1800\nyoungs = \"10 MPa\"\n\n[particles]",
                               kBase.substr(0, kBase.find("\n[[wall]]") + 1));
  const std::string head = two.substr(0, two.find("[particles]"));
  {
    std::ofstream(dir / "four.txt") << "x,y,z,radius\n0,0,0,1e-3\n";
    std::ofstream(dir / "five.txt") << "x,y,z,radius,material\n0,0,0,1e-3,clay\n3e-3,0,0,1e-3,glass\n";
  }
  const std::string path = (dir / "s.toml").string();
  expect_contains(error_of(head + "[particles]\nsource = \"file\"\nfile = \"four.txt\"\n", path),
                  {path, "[particles]", "key 'material'", "required when the scene has more than one [[material]]"});
  Simulation sim;
  load_scene_text(head + "[particles]\nsource = \"file\"\nfile = \"five.txt\"\n", path, sim);
  ASSERT_EQ(sim.particles().size(), 2u);
  EXPECT_EQ(sim.materials()[sim.particles().material[0]].name, "clay");
  EXPECT_EQ(sim.materials()[sim.particles().material[1]].name, "glass");
  // a material name the scene lacks: file, line and the known names
  {
    std::ofstream(dir / "five.txt") << "x,y,z,radius,material\n0,0,0,1e-3,silt\n";
  }
  expect_contains(error_of(head + "[particles]\nsource = \"file\"\nfile = \"five.txt\"\n", path),
                  {path, "key 'file'", (dir / "five.txt").string(), "line 2", "material 'silt' unknown"});
}

// [[group]] sections (scene/scene_groups.h) and named particle-file columns (pack/particle_file.h):
// each bad input names the file, the line and the key (or the file's line and column).
TEST(SceneErrors, GroupErrorsNameFileLineAndKey) {
  const auto group_error = [](const std::string& groups, const std::string& line_prefix, std::initializer_list<std::string> words) {
    const std::string text = kBase + "\n" + groups;
    SCOPED_TRACE(groups);
    const std::string m = error_of(text);
    expect_contains(m, {kFile + ":" + std::to_string(line_of(text, line_prefix)) + ":"});
    expect_contains(m, words);
  };
  // a selection that selects nothing
  group_error("[[group]]\nname = \"far\"\nregion = { type = \"box\", min = [1, 1, 1], max = [2, 2, 2] }\n", "region =",
              {"[[group]] #1", "key 'region'", "selects no particle (of 27)"});
  group_error("[[group]]\nname = \"late\"\nids = [100, 200]\n", "ids =", {"key 'ids'", "selects no particle"});
  // clamp and prescribed velocity on one component, in one group and across groups
  group_error("[[group]]\nname = \"both\"\nall = true\nfixed = \"z\"\nprescribed_velocity = { z = \"1 mm/s\" }\n",
              "prescribed_velocity", {"[[group]] #1", "key 'prescribed_velocity'", "component z is also clamped"});
  group_error("[[group]]\nname = \"a\"\nall = true\nfixed = \"x\"\n\n[[group]]\nname = \"b\"\nids = [3, 5]\n"
              "prescribed_velocity = [\"1 mm/s\", 0, 0]\n",
              "prescribed_velocity", {"[[group]] #2", "key 'prescribed_velocity'", "particle 3: component x is clamped by [[group]] 'a'"});
  // unknown keys, duplicate names, bad codes and units, no selection
  group_error("[[group]]\nname = \"g\"\nall = true\nvelocty = [0, 0, 1]\n", "velocty", {"[[group]] #1", "unknown key 'velocty'", "velocity"});
  group_error("[[group]]\nname = \"g\"\nall = true\n\n[[group]]\nname = \"g\"\nids = [0, 0]\n", "name = \"g\"\nids",
              {"[[group]] #2", "key 'name'", "another [[group]] has this name"});
  group_error("[[group]]\nname = \"g\"\nall = true\nfixed = \"xq\"\n", "fixed", {"key 'fixed'", "not a clamp code"});
  group_error("[[group]]\nname = \"g\"\nall = true\nforce = [0, 0, \"1 m/s\"]\n", "force", {"key 'force'", "has dimension m s^-1", "(N)"});
  group_error("[[group]]\nname = \"g\"\nfixed = \"x\"\n", "[[group]]", {"[[group]] #1", "give exactly one selection"});
  group_error("[[group]]\nname = \"g\"\nall = true\nids = [0, 1]\n", "all =", {"give exactly one selection"});
  group_error("[[group]]\nname = \"a b\"\nall = true\n", "name = \"a b\"", {"key 'name'", "letters, digits"});
  // file_group without a file (lattice particles)
  group_error("[[group]]\nname = \"g\"\nfile_group = \"tip\"\n", "file_group", {"key 'file_group'", "source = \"file\""});
}

TEST(SceneErrors, GroupFileColumnErrors) {
  const fs::path dir = scratch_dir("group_file");
  const std::string head = kBase.substr(0, kBase.find("[particles]"));
  const std::string path = (dir / "s.toml").string();
  const auto scene = [&](const std::string& file, const std::string& groups = "") {
    return head + "[particles]\nsource = \"file\"\nfile = \"" + file + "\"\n" + groups;
  };
  // a column unit of the wrong dimension: the file, the header's line and the column
  std::ofstream(dir / "unit.txt") << "# spheres\nx[mm] y[mm] z[mm] radius[m/s]\n0 0 0 1\n";
  expect_contains(error_of(scene("unit.txt"), path),
                  {path, "key 'file'", (dir / "unit.txt").string() + "', line 2", "header column 4 'radius[m/s]'", "not a length unit",
                   "has dimension m s^-1"});
  std::ofstream(dir / "spin.txt") << "x,y,z,r,wx[m/s],wy,wz\n0,0,0,1e-3,0,0,0\n";
  expect_contains(error_of(scene("spin.txt"), path), {"line 1", "header column 5 'wx[m/s]'", "not a rate unit"});
  std::ofstream(dir / "text.txt") << "x,y,z,r,group[mm]\n0,0,0,1e-3,a\n";
  expect_contains(error_of(scene("text.txt"), path), {"line 1", "header column 5 'group[mm]'", "takes no unit"});
  // rows with the wrong column count
  std::ofstream(dir / "rows.csv") << "x[mm],y[mm],z[mm],radius[mm],group\n0,0,0,1,a\n3,0,0,1\n";
  expect_contains(error_of(scene("rows.csv"), path),
                  {path, (dir / "rows.csv").string() + "', line 3", "4 columns; expected 5 like the header (line 1: x, y, z, radius, group)"});
  // unknown, repeated and incomplete columns
  std::ofstream(dir / "names.csv") << "x,y,z,radius,colour\n0,0,0,1e-3,red\n";
  expect_contains(error_of(scene("names.csv"), path), {"line 1", "header column 5 'colour' is not a known column"});
  std::ofstream(dir / "twice.csv") << "x,y,z,radius,d\n0,0,0,1e-3,2e-3\n";
  expect_contains(error_of(scene("twice.csv"), path), {"header column 5 'd' repeats column 'radius'"});
  std::ofstream(dir / "half.csv") << "x,y,z,radius,vx,vy\n0,0,0,1e-3,0,0\n";
  expect_contains(error_of(scene("half.csv"), path), {"header has 2 of the 3 columns of the velocity"});
  std::ofstream(dir / "fixed.csv") << "x,y,z,radius,fixed\n0,0,0,1e-3,xyw\n";
  expect_contains(error_of(scene("fixed.csv"), path), {"line 2", "column 5 (fixed)", "not a clamp code"});
  // file_group when the file has no group column, and a group name the column lacks
  std::ofstream(dir / "plain.txt") << "0 0 0 1e-3\n3e-3 0 0 1e-3\n";
  const std::string no_column = scene("plain.txt", "\n[[group]]\nname = \"tip\"\nfile_group = \"tip\"\n");
  expect_contains(error_of(no_column, path), {path + ":" + std::to_string(line_of(no_column, "file_group")) + ":", "[[group]] #1",
                                               "key 'file_group'", "has no group column"});
  std::ofstream(dir / "labels.csv") << "x,y,z,radius,group\n0,0,0,1e-3,base\n3e-3,0,0,1e-3,beam\n";
  expect_contains(error_of(scene("labels.csv", "\n[[group]]\nname = \"tip\"\nfile_group = \"tip\"\n"), path),
                  {"key 'file_group'", "no particle of", "its groups: base, beam"});
  // a clamp from the file and a prescribed velocity on the same component
  std::ofstream(dir / "clamped.csv") << "x,y,z,radius,fixed\n0,0,0,1e-3,z\n3e-3,0,0,1e-3,-\n";
  expect_contains(error_of(scene("clamped.csv", "\n[[group]]\nname = \"all\"\nall = true\nprescribed_velocity = { z = 0.1 }\n"), path),
                  {"key 'prescribed_velocity'", "particle 0: component z is clamped by the particle file's 'fixed' column"});
  // [particles] velocity together with velocity columns
  std::ofstream(dir / "moving.csv") << "x,y,z,radius,vx,vy,vz\n0,0,0,1e-3,1,0,0\n";
  expect_contains(error_of(scene("moving.csv") + "velocity = [0, 0, 1]\n", path), {"key 'velocity'", "velocity columns"});
}

TEST(SceneBuild, GroupsAreBuiltOnlyWhenTheSceneHasThem) {
  Simulation plain;
  load_scene_text(kBase, kFile, plain);
  EXPECT_EQ(plain.particle_groups(), nullptr);
  EXPECT_FALSE(plain.particles().has_groups());
  EXPECT_FALSE(plain.particles().has_external_loads());
  Simulation grouped;
  load_scene_text(kBase + "\n[[group]]\nname = \"top\"\nregion = { type = \"box\", min = [-1, -1, \"5 mm\"], max = [1, 1, 1] }\n"
                          "fixed = \"xyzr\"\n",
                  kFile, grouped);
  ASSERT_NE(grouped.particle_groups(), nullptr);
  EXPECT_TRUE(grouped.particles().has_groups());
  EXPECT_FALSE(grouped.particles().has_external_loads());  // no group has a force or torque
  long clamped = 0;
  for (uint8_t f : grouped.particles().fixed) clamped += f == dof::kFixAll;
  EXPECT_EQ(clamped, 9);  // the top layer of 3 x 3
}

TEST(SceneErrors, TomlSyntaxErrorNamesTheFile) {
  const std::string m = error_of(edit("[contact]", "[contact"));
  expect_contains(m, {kFile, "TOML syntax error"});
  expect_contains(error_of(edit("poisson = 0.3", "poisson = ")), {kFile, "TOML syntax error"});
}

TEST(SceneErrors, MissingSceneFile) {
  Simulation sim;
  try {
    load_scene("/no/such/scene.toml", sim);
    ADD_FAILURE() << "loaded a missing file";
  } catch (const Error& e) {
    expect_contains(e.what(), {"/no/such/scene.toml", "cannot open"});
  }
}

// ---------------------------------------------------------------------------------------------
// What a valid scene builds

TEST(SceneBuild, BaseSceneBuildsWithExpectedCountsAndModules) {
  Simulation sim;
  const Scene scene = load_scene_text(kBase, kFile, sim);
  EXPECT_EQ(scene.path, kFile);
  EXPECT_EQ(scene.text, kBase);
  EXPECT_EQ(scene.run.name, "base");
  EXPECT_EQ(scene.run.steps, 100);
  EXPECT_EQ(scene.run.seed, 3u);
  EXPECT_EQ(scene.run.frames, 2);
  EXPECT_EQ(sim.particles().size(), 27u);  // 3 sites per axis: R + 2 x 2.2 mm + R <= 6.6 mm
  EXPECT_EQ(sim.materials().size(), 1);
  EXPECT_DOUBLE_EQ(sim.materials()[0].youngs, 100e6);
  EXPECT_DOUBLE_EQ(sim.materials()[0].density, 2500.0);
  ASSERT_EQ(sim.walls().size(), 1u);
  EXPECT_EQ(sim.walls()[0]->name, "floor");
  EXPECT_TRUE(sim.settings().gravity_on);
  EXPECT_EQ(sim.settings().gravity, Vec3(0, 0, -9.81));
  for (double r : sim.particles().radius) EXPECT_EQ(r, 1e-3);
  const double mass = 2500.0 * 4.0 / 3.0 * std::numbers::pi * 1e-9;
  EXPECT_NEAR(sim.particles().mass[0], mass, 1e-12 * mass);
  EXPECT_EQ(sim.modules(), (std::vector<std::string>{"particles", "contact:hertz_mindlin", "walls", "gravity"}));

  initialize_scene(scene, sim);
  EXPECT_GT(sim.dt(), 0.0);
  EXPECT_EQ(sim.dt(), sim.dt_automatic());
}

TEST(SceneBuild, OnlyThePhysicsTheSceneNamesIsBuilt) {
  const std::string no_walls = kBase.substr(0, kBase.find("\n[[wall]]") + 1);
  {
    Simulation sim;
    load_scene_text(no_walls, kFile, sim);
    EXPECT_TRUE(sim.walls().empty());
    const auto m = sim.modules();
    EXPECT_EQ(std::count(m.begin(), m.end(), "walls"), 0);
    EXPECT_EQ(std::count(m.begin(), m.end(), "gravity"), 1);
  }
  const std::string no_gravity = edit("acceleration = [0, 0, \"-9.81 m/s^2\"]", "", edit("[gravity]", ""));
  {
    Simulation sim;
    load_scene_text(no_gravity, kFile, sim);
    EXPECT_FALSE(sim.settings().gravity_on);
    EXPECT_EQ(sim.settings().gravity, Vec3::Zero());
    const auto m = sim.modules();
    EXPECT_EQ(std::count(m.begin(), m.end(), "gravity"), 0);
    EXPECT_EQ(std::count(m.begin(), m.end(), "walls"), 1);
    EXPECT_EQ(std::count(m.begin(), m.end(), "local_damping"), 0);  // no [damping]
    EXPECT_EQ(std::count(m.begin(), m.end(), "servo"), 0);
  }
  {
    Simulation sim;
    load_scene_text(edit("[gravity]", "[damping]\nlocal = 0.3\n\n[gravity]"), kFile, sim);
    const auto m = sim.modules();
    EXPECT_EQ(std::count(m.begin(), m.end(), "local_damping"), 1);
  }
}

// ---------------------------------------------------------------------------------------------
// source = "frame"

namespace {

// Writes DIR/run.h5 with two frames of 5 spheres of materials "sand" (0) and "glass" (1), ids
// 0, 1, 3, 4, 5 (id 2 removed), each with its own velocity, spin and orientation.
void write_run(const fs::path& dir) {
  Simulation sim;
  Material sand, glass;
  sand.name = "sand";
  glass.name = "glass";
  sim.materials().add(sand);
  sim.materials().add(glass);
  sim.set_contact_law("hertz_mindlin");
  ParticleStore& P = sim.particles();
  for (int k = 0; k < 6; ++k) P.add(Vec3(k * 3e-3, 0.5e-3 * k, 1e-3), (1.0 + 0.1 * k) * 1e-3, k % 2, sim.materials());
  P.remove_if({0, 0, 1, 0, 0, 0});
  RunWriter writer(dir, "[run]\n");
  writer.write_frame(sim);
  for (size_t p = 0; p < P.size(); ++p) {
    const double s = static_cast<double>(p + 1);
    P.position[p] += Vec3(0, 0, 1e-4 * s);
    P.velocity[p] = Vec3(0.1 * s, -0.2 * s, 0.3);
    P.angular_velocity[p] = Vec3(1.0, 2.0 * s, -3.0);
    P.orientation[p] = Quat(Eigen::AngleAxisd(0.3 * s, Vec3(1, 2, 3).normalized()));
  }
  sim.set_clock(1e-3, 100);
  writer.write_frame(sim);
}

const std::string kFrameScene = R"([run]
steps = 10

[contact]
law = "hertz_mindlin"

[[material]]
name = "glass"
density = "2000 kg/m^3"
youngs = "50 MPa"

[[material]]
name = "clay"
density = "1800 kg/m^3"
youngs = "10 MPa"

[[material]]
name = "sand"
density = "2650 kg/m^3"
youngs = "70 MPa"

[particles]
source = "frame"
file = "earlier/run.h5"
)";

}  // namespace

TEST(SceneFrameSource, TakesOverTheFrameByIdWithMaterialsMappedByName) {
  const fs::path dir = scratch_dir("frame_ok");
  write_run(dir / "earlier");
  const porelab::h5::File f = porelab::h5::File::open(dir / "earlier" / "run.h5");
  for (const auto& [frame_line, frame_name] : std::vector<std::pair<std::string, std::string>>{
           {"", "000001"}, {"frame = -1", "000001"}, {"frame = 1", "000001"}, {"frame = 0", "000000"}, {"frame = -2", "000000"}}) {
    SCOPED_TRACE(frame_line.empty() ? "frame absent" : frame_line);
    Simulation sim;
    const Scene scene = load_scene_text(kFrameScene + frame_line + "\n", (dir / "scene.toml").string(), sim);
    const porelab::h5::Group g = f.group("frames/" + frame_name);
    const auto id = g.read<int64_t>("id");
    const auto x = g.read_vec3("position"), v = g.read_vec3("velocity"), w = g.read_vec3("angular_velocity");
    const auto q = g.read<double>("orientation");
    const auto r = g.read<double>("radius");
    const auto mat = g.read<int32_t>("material");
    const std::vector<std::string> run_names = f.read_strings("materials");
    const ParticleStore& P = sim.particles();
    ASSERT_EQ(P.size(), id.size());
    for (size_t k = 0; k < id.size(); ++k) {
      const long p = sim.index_of(id[k]);
      ASSERT_GE(p, 0) << "id " << id[k] << " not kept";
      EXPECT_EQ(P.position[p], x[k]);
      EXPECT_EQ(P.velocity[p], v[k]);
      EXPECT_EQ(P.angular_velocity[p], w[k]);
      EXPECT_EQ(P.radius[p], r[k]);
      const Quat& o = P.orientation[p];
      EXPECT_EQ(o.w(), q[4 * k]);
      EXPECT_EQ(o.x(), q[4 * k + 1]);
      EXPECT_EQ(o.y(), q[4 * k + 2]);
      EXPECT_EQ(o.z(), q[4 * k + 3]);
      // the earlier run's material, found by name in this scene's (reordered) table
      const std::string name = run_names.at(static_cast<size_t>(mat[k]));
      EXPECT_EQ(sim.materials()[P.material[p]].name, name);
      // mass from this scene's density
      const double m = sim.materials()[P.material[p]].density * 4.0 / 3.0 * std::numbers::pi * std::pow(r[k], 3);
      EXPECT_NEAR(P.mass[p], m, 1e-12 * m);
    }
    EXPECT_GT(P.next_id(), *std::max_element(id.begin(), id.end()));
    EXPECT_EQ(sim.time(), 0.0);  // a new run starts its clock at 0
    initialize_scene(scene, sim);
    sim.run(5);
  }
}

TEST(SceneFrameSource, Errors) {
  const fs::path dir = scratch_dir("frame_errors");
  write_run(dir / "earlier");
  const std::string path = (dir / "scene.toml").string();
  const std::string run_file = (dir / "earlier" / "run.h5").string();

  // a material of the earlier run that this scene lacks
  const std::string no_sand = kFrameScene.substr(0, kFrameScene.find("[[material]]\nname = \"sand\"")) +
                              kFrameScene.substr(kFrameScene.find("[particles]"));
  expect_contains(error_of(no_sand, path), {path, "[particles]", "key 'file'", run_file, "material 'sand'",
                                            "not a [[material]] of this scene", "glass, clay"});

  for (const char* frame : {"frame = 2", "frame = -3"}) {
    SCOPED_TRACE(frame);
    const std::string text = kFrameScene + frame + "\n";
    expect_contains(error_of(text, path), {path + ":" + std::to_string(line_of(text, "frame =")) + ":", "key 'frame'", run_file,
                                           "has 2 frames", "0 .. 1", "-2 .. -1"});
  }
  expect_contains(error_of(kFrameScene + "frame = -1.0\n", path), {path, "key 'frame'", "expected an integer"});

  const std::string missing = edit("file = \"earlier/run.h5\"", "file = \"nowhere/run.h5\"", kFrameScene);
  expect_contains(error_of(missing, path), {path, "key 'file'", (dir / "nowhere" / "run.h5").string(), "cannot read a frame"});

  // an HDF5 file that is not a run
  {
    porelab::h5::File other = porelab::h5::File::create(dir / "other.h5");
    other.create_group("something");
  }
  const std::string other = edit("file = \"earlier/run.h5\"", "file = \"other.h5\"", kFrameScene);
  expect_contains(error_of(other, path), {path, "key 'file'", (dir / "other.h5").string(), "no 'frames' group"});

  // materials and velocities come from the frame: a scene-wide one is refused, not ignored
  expect_contains(error_of(kFrameScene + "material = \"sand\"\n", path), {path, "key 'material'", "not allowed with source = \"frame\""});
  expect_contains(error_of(kFrameScene + "velocity = [1, 0, 0]\n", path), {path, "key 'velocity'", "not allowed with source = \"frame\""});
  expect_contains(error_of(kFrameScene + "radius = 1\n", path), {path, "unknown key 'radius'"});
}

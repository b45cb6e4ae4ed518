// RunWriter output layout (docs/outputs.md): run.h5 attributes, series datasets with units,
// frame datasets with their shapes and times, the wall table, series.csv's header and rows, and a
// well-formed run.xdmf that references every frame.  A writer whose process dies without closing
// anything (fork + _exit) must still leave files that open and hold everything written so far.
#include <gtest/gtest.h>

#include "scratch.h"
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <cstring>
#include <limits>
#include <iterator>
#include <sstream>

#include "engine/simulation.h"
#include "core/types.h"
#include "porelab/h5.h"
#include "io/output.h"
#include "porelab/series.h"
#include "wall/wall.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

using porelab_test::scratch_dir;

const std::string kScene = "[contact]\nlaw = \"hertz_mindlin\"\n\n[output]\nframes = 3\n";




// 27 spheres dropping onto a floor inside a cylinder.
void build_scene(Simulation& sim) {
  Material m;
  m.name = "glass";
  m.density = 2500;
  m.youngs = 1e8;
  const int mat = sim.materials().add(m);
  sim.set_contact_law("hertz_mindlin");
  sim.settings().gravity_on = true;
  sim.settings().gravity = Vec3(0, 0, -9.81);
  auto floor = std::make_unique<PlaneWall>(Vec3::Zero(), Vec3(0, 0, 1));
  floor->name = "floor";
  sim.add_wall(std::move(floor));
  auto tube = std::make_unique<CylinderWall>(Vec3::Zero(), Vec3(0, 0, 1), 5e-3, true);
  tube->name = "tube";
  sim.add_wall(std::move(tube));
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) sim.particles().add(Vec3((i - 1) * 2.5e-3, (j - 1) * 2.5e-3, (k + 0.5) * 2.5e-3), 1e-3, mat, sim.materials());
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Minimal XML well-formedness check: one root, tags nest and close, attribute values quoted.
// Returns "" when well formed, else what is wrong.
std::string xml_problem(const std::string& x) {
  std::vector<std::string> open;
  size_t pos = 0;
  int roots = 0;
  while ((pos = x.find('<', pos)) != std::string::npos) {
    const size_t end = x.find('>', pos);
    if (end == std::string::npos) return "unterminated tag";
    std::string tag = x.substr(pos + 1, end - pos - 1);
    pos = end + 1;
    if (tag.starts_with("?") || tag.starts_with("!")) continue;
    if (tag.starts_with("/")) {
      if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag.substr(1) + ">";
      open.pop_back();
      continue;
    }
    const bool empty = tag.ends_with("/");
    if (empty) tag.pop_back();
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
    size_t quotes = 0;
    for (char c : tag) quotes += c == '"';
    if (quotes % 2) return "unbalanced quotes in <" + name + ">";
    if (open.empty()) ++roots;
    if (!empty) open.push_back(name);
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

TEST(RunWriter, UnitsFromColumnNames) {
  EXPECT_EQ(porelab::series_unit("time_s"), "s");
  EXPECT_EQ(porelab::series_unit("kinetic_energy_J"), "J");
  EXPECT_EQ(porelab::series_unit("wall_floor_stress_Pa"), "Pa");
  EXPECT_EQ(porelab::series_unit("wall_lid_speed_m_per_s"), "m/s");
  EXPECT_EQ(porelab::series_unit("porosity_1"), "1");
  EXPECT_THROW(porelab::series_unit("porosity"), porelab::Error);
  EXPECT_EQ(RunWriter::frame_name(42), "000042");
}

// A continued run reads its earlier rows back from series.csv: every double exactly (extremes,
// subnormals, NaN and infinities included), up to the first row a killed writer left incomplete.
TEST(RunWriter, SeriesRowsReadBackBitForBitUpToAnIncompleteLine) {
  const fs::path dir = scratch_dir("series_rows");
  const std::vector<std::vector<double>> rows = {{0.0, -0.0, 1.0 / 3.0},
                                                 {std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(), -2.5e-308},
                                                 {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                                  -std::numeric_limits<double>::infinity()},
                                                 {6.02214076e23, 0.1 + 0.2, -1e-300}};
  {
    porelab::SeriesWriter w(dir / "series.csv", {"time_s", "a_Pa", "b_1"});
    for (const auto& r : rows) w.row(r);
  }
  auto same_bits = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  };
  porelab::SeriesRows back = porelab::read_series_csv(dir / "series.csv");
  EXPECT_EQ(back.columns, (std::vector<std::string>{"time_s", "a_Pa", "b_1"}));
  ASSERT_EQ(back.rows.size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) EXPECT_TRUE(same_bits(back.rows[k], rows[k])) << "row " << k;
  // what a kill leaves at the end: a cut-off row (no newline), a row cut inside a number, a row
  // with a value too many or one that does not read: the rows before it only
  std::ifstream in(dir / "series.csv", std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string tail : {"1,2", "1,2,3", "1,2,\n1,2,3\n", "1,2,3,4\n1,2,3\n", "1,x,3\n1,2,3\n", "1,,3\n1,2,3\n"}) {
    std::ofstream(dir / "cut.csv", std::ios::binary) << whole << tail;
    back = porelab::read_series_csv(dir / "cut.csv");
    EXPECT_EQ(back.rows.size(), rows.size()) << "tail '" << tail << "'";
  }
  std::ofstream(dir / "empty.csv", std::ios::binary) << "";
  EXPECT_THROW(porelab::read_series_csv(dir / "empty.csv"), porelab::Error);
  EXPECT_THROW(porelab::read_series_csv(dir / "none.csv"), porelab::Error);
}

TEST(RunWriter, WritesSeriesFramesCsvAndXdmf) {
  const fs::path dir = scratch_dir("layout");
  Simulation sim;
  build_scene(sim);
  sim.initialize();
  const std::vector<std::string> columns{"time_s", "kinetic_energy_J", "wall_floor_stress_Pa", "wall_floor_speed_m_per_s"};
  std::vector<double> frame_times;
  std::vector<long> frame_steps;
  {
    RunWriter out(dir, kScene);
    out.set_series_columns(columns);
    EXPECT_THROW(out.set_series_columns({"time_s"}), Error);
    EXPECT_THROW(out.append_series({1.0}), Error);
    for (int f = 0; f < 3; ++f) {
      for (int r = 0; r < 2; ++r) {
        sim.run(100);
        out.append_series({sim.time(), sim.translational_energy(), sim.walls()[0]->stress, sim.walls()[0]->normal_velocity});
      }
      out.write_frame(sim);
      frame_times.push_back(sim.time());
      frame_steps.push_back(sim.steps());
      const std::string x = text_of(dir / "run.xdmf");
      EXPECT_EQ(xml_problem(x), "") << "after frame " << f;
    }
    EXPECT_EQ(out.frames(), 3);
    EXPECT_EQ(out.series_rows(), 6);
  }
  const size_t n = sim.particles().size();

  const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
  EXPECT_EQ(f.string_attribute("scene"), kScene);
  EXPECT_EQ(f.string_attribute("porelab_version"), PORELAB_VERSION);
  const std::string created = f.string_attribute("created");
  EXPECT_EQ(created.size(), 20u) << created;
  EXPECT_EQ(created.back(), 'Z');
  EXPECT_EQ(f.read_strings("materials"), std::vector<std::string>{"glass"});

  const porelab::h5::Group series = f.group("series");
  EXPECT_EQ(series.children().size(), columns.size());
  const char* units[] = {"s", "J", "Pa", "m/s"};
  for (size_t c = 0; c < columns.size(); ++c) {
    const porelab::h5::Dataset d = series.dataset(columns[c]);
    EXPECT_EQ(d.dims(), std::vector<hsize_t>{6}) << columns[c];
    EXPECT_EQ(d.string_attribute("unit"), units[c]) << columns[c];
  }
  EXPECT_EQ(series.read<double>("time_s")[5], frame_times[2]);

  const porelab::h5::Group frames = f.group("frames");
  EXPECT_EQ(frames.children(), (std::vector<std::string>{"000000", "000001", "000002"}));
  for (int k = 0; k < 3; ++k) {
    const porelab::h5::Group g = frames.group(RunWriter::frame_name(k));
    EXPECT_EQ(g.double_attribute("time_s"), frame_times[k]);
    EXPECT_EQ(g.int_attribute("step"), frame_steps[k]);
    EXPECT_EQ(g.dataset("position").dims(), (std::vector<hsize_t>{n, 3}));
    EXPECT_EQ(g.dataset("velocity").dims(), (std::vector<hsize_t>{n, 3}));
    EXPECT_EQ(g.dataset("angular_velocity").dims(), (std::vector<hsize_t>{n, 3}));
    EXPECT_EQ(g.dataset("orientation").dims(), (std::vector<hsize_t>{n, 4}));
    EXPECT_EQ(g.dataset("radius").dims(), (std::vector<hsize_t>{n}));
    EXPECT_EQ(g.dataset("id").dims(), (std::vector<hsize_t>{n}));
    EXPECT_EQ(g.dataset("material").dims(), (std::vector<hsize_t>{n}));
    EXPECT_EQ(g.dataset("position").string_attribute("unit"), "m");
    EXPECT_EQ(g.dataset("velocity").string_attribute("unit"), "m/s");
    const porelab::h5::Group w = g.group("walls");
    EXPECT_EQ(w.read_strings("name"), (std::vector<std::string>{"floor", "tube"}));
    EXPECT_EQ(w.read_strings("kind"), (std::vector<std::string>{"plane", "cylinder_inside"}));
    EXPECT_EQ(w.dataset("force").dims(), (std::vector<hsize_t>{2, 3}));
    EXPECT_EQ(w.read<double>("radius")[1], 5e-3);
    EXPECT_EQ(w.dataset("stress").string_attribute("unit"), "Pa");
  }
  // the last frame holds the final state exactly
  const porelab::h5::Group last = frames.group("000002");
  EXPECT_EQ(last.read_vec3("position"), sim.particles().position);
  EXPECT_EQ(last.read<int64_t>("id"), sim.particles().id);
  EXPECT_EQ(last.group("walls").read<double>("stress")[0], sim.walls()[0]->stress);

  const std::vector<std::string> csv = lines_of(dir / "series.csv");
  ASSERT_EQ(csv.size(), 7u);
  EXPECT_EQ(csv[0], "time_s,kinetic_energy_J,wall_floor_stress_Pa,wall_floor_speed_m_per_s");
  EXPECT_EQ(std::stod(csv[6].substr(0, csv[6].find(','))), frame_times[2]);

  const std::string x = text_of(dir / "run.xdmf");
  EXPECT_EQ(xml_problem(x), "");
  EXPECT_NE(x.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_NE(x.find("CollectionType=\"Temporal\""), std::string::npos);
  for (int k = 0; k < 3; ++k) {
    const std::string fr = RunWriter::frame_name(k);
    for (const char* name : {"position", "radius", "velocity", "id"})
      EXPECT_NE(x.find("run.h5:/frames/" + fr + "/" + name + "<"), std::string::npos) << fr << " " << name;
  }
  EXPECT_NE(x.find("TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(n) + "\""), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "run.xdmf.tmp"));
}

TEST(RunWriter, KilledProcessLeavesValidFiles) {
  const fs::path dir = scratch_dir("killed");
  Simulation sim;
  build_scene(sim);
  sim.initialize();
  sim.run(50);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // No stepping here (OpenMP threads do not survive fork); only output, then die without
    // running a destructor or closing the HDF5 file.
    try {
      auto* out = new RunWriter(dir, kScene);
      out->set_series_columns({"time_s", "kinetic_energy_J"});
      out->append_series({sim.time(), sim.translational_energy()});
      out->write_frame(sim);
      out->append_series({sim.time(), 2.0});
      out->write_frame(sim);
    } catch (...) {
      _exit(2);
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);

  const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
  EXPECT_EQ(f.group("series").dataset("time_s").dims(), std::vector<hsize_t>{2});
  EXPECT_EQ(f.group("series").read<double>("kinetic_energy_J")[1], 2.0);
  EXPECT_EQ(f.group("frames").children(), (std::vector<std::string>{"000000", "000001"}));
  EXPECT_EQ(f.group("frames/000001").read_vec3("position"), sim.particles().position);
  EXPECT_EQ(lines_of(dir / "series.csv").size(), 3u);
  const std::string x = text_of(dir / "run.xdmf");
  EXPECT_EQ(xml_problem(x), "");
  EXPECT_NE(x.find("run.h5:/frames/000001/position<"), std::string::npos);
}

}  // namespace

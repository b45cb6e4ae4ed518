// The `porescale` command end to end (app/main.cpp, run/runner.h, docs/outputs.md and
// "Numerical contract"), driving the built binary on tiny scenes (a few to 64 spheres):
//   check    a valid scene exits 0 and prints OK; a bad one exits 2 with the message on stderr
//   run      writes run.h5, run.xdmf, series.csv and summary.json (status, modules, particles)
//   restart  N steps straight == N1 steps, then --restart --steps N - N1 (positions, velocities
//            and spins bit-identical, matched by id)
//   SIGINT   an interrupted run exits 130 with status "interrupted", a readable last frame and a
//            checkpoint that a restart continues from
//   unstable a run that blows up (spheres driven into a floor, a runaway speed, spheres
//            overlapping at the start) exits 3, names the particle and the time on stderr,
//            writes status "unstable" with the error, and its last frame is the last good state
//   frame    source = "frame" starts a new scene from an earlier run's last frame
// Every child runs with OMP_NUM_THREADS=1.
#include <fcntl.h>
#include <gtest/gtest.h>

#include "scratch.h"
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "core/types.h"
#include "porelab/h5.h"

#ifndef PORESCALE_EXE
#error "PORESCALE_EXE (path of the porescale binary) must be defined by tests/CMakeLists.txt"
#endif

using namespace porescale;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using porelab_test::scratch_dir;


struct Environment : testing::Environment {
  void SetUp() override { setenv("OMP_NUM_THREADS", "1", 1); }
};
[[maybe_unused]] const auto* const kEnvironment = testing::AddGlobalTestEnvironment(new Environment);


void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Result {
  int code = -1;  // exit status; -1 when killed by a signal
  std::string out, err;
};

// Runs `porescale ARGS` (arguments already shell-quoted where needed), capturing both streams.
Result run_cli(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + PORESCALE_EXE + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// A path quoted for the shell (scratch paths hold no quotes).
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  EXPECT_TRUE(in.good()) << "no " << (dir / "summary.json");
  return json::parse(in);
}

// One frame of a run.h5, indexable by particle id.
struct Frame {
  double time = 0;
  long step = 0;
  std::vector<int64_t> id;
  std::vector<Vec3> position, velocity, angular_velocity;
  std::vector<double> orientation, radius;  // orientation: 4 per particle, w x y z
  std::vector<int32_t> material;
  std::vector<std::string> material_names;  // the file's `materials`
  std::map<int64_t, size_t> row;            // id -> row
  int frames_in_file = 0;
  bool finite() const {
    for (size_t k = 0; k < id.size(); ++k)
      if (!(position[k].allFinite() && velocity[k].allFinite() && angular_velocity[k].allFinite() && std::isfinite(radius[k]))) return false;
    return true;
  }
};

// Frame `k` of DIR/run.h5 (negative: from the end).
Frame read_frame(const fs::path& dir, int k = -1) {
  const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
  const porelab::h5::Group frames = f.group("frames");
  const auto names = frames.children();
  Frame fr;
  fr.frames_in_file = static_cast<int>(names.size());
  if (names.empty()) {
    ADD_FAILURE() << dir / "run.h5" << " has no frames";
    return fr;
  }
  const porelab::h5::Group g = frames.group(names.at(static_cast<size_t>(k < 0 ? static_cast<int>(names.size()) + k : k)));
  fr.time = g.double_attribute("time_s");
  fr.step = static_cast<long>(g.int_attribute("step"));
  fr.id = g.read<int64_t>("id");
  fr.position = g.read_vec3("position");
  fr.velocity = g.read_vec3("velocity");
  fr.angular_velocity = g.read_vec3("angular_velocity");
  fr.orientation = g.read<double>("orientation");
  fr.radius = g.read<double>("radius");
  fr.material = g.read<int32_t>("material");
  fr.material_names = f.read_strings("materials");
  for (size_t r = 0; r < fr.id.size(); ++r) fr.row[fr.id[r]] = r;
  return fr;
}

// 64 frictional Hertz-Mindlin glass spheres (4 x 4 x 4 jittered simple cubic, R = 1 mm) dropping
// onto a floor under gravity; the bottom layer starts on the floor.
std::string box_scene(long steps, int frames = 3, const std::string& extra_run = "") {
  return "[run]\nname = \"cli box\"\nseed = 7\nsteps = " + std::to_string(steps) + "\n" + extra_run + R"(
[output]
frames = )" + std::to_string(frames) + R"(

[gravity]
acceleration = [0, 0, "-9.81 m/s^2"]

[contact]
law = "hertz_mindlin"

[[material]]
name = "glass"
density = "2500 kg/m^3"
youngs = "100 MPa"
poisson = 0.3
friction = 0.5

[particles]
source = "lattice"
lattice = "simple_cubic"
radius = "1 mm"
spacing = "2.05 mm"
jitter = "0.03 mm"
min = [0, 0, 0]
max = ["8.2 mm", "8.2 mm", "8.2 mm"]

[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
)";
}

const std::vector<std::string> kBoxModules = {"particles", "contact:hertz_mindlin", "walls", "gravity"};

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST(Cli, CheckGoodAndBadScene) {
  const fs::path dir = scratch_dir("check");
  write_text(dir / "good.toml", box_scene(500));
  const Result good = run_cli("check " + q(dir / "good.toml"), dir);
  EXPECT_EQ(good.code, 0) << good.err;
  EXPECT_NE(good.out.find("good.toml: OK"), std::string::npos) << good.out;
  EXPECT_NE(good.out.find("particles 64, walls 1"), std::string::npos) << good.out;
  EXPECT_NE(good.out.find("steps 500"), std::string::npos) << good.out;
  EXPECT_FALSE(fs::exists(dir / "run.h5"));  // check runs nothing

  std::string bad = box_scene(500);
  bad.replace(bad.find("youngs = \"100 MPa\""), 18, "youngs = \"4 m\"");
  write_text(dir / "bad.toml", bad);
  const Result r = run_cli("check " + q(dir / "bad.toml"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("porescale: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("key 'youngs'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(Pa)"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");

  // a dt above the automatic step is caught by check too, naming file and key
  write_text(dir / "dt.toml", box_scene(500, 3, "dt = \"1 ms\"\n"));
  const Result dt = run_cli("check " + q(dir / "dt.toml"), dir);
  EXPECT_EQ(dt.code, 2);
  EXPECT_NE(dt.err.find("dt.toml: [run] key 'dt'"), std::string::npos) << dt.err;

  // --steps belongs to --restart
  const Result steps = run_cli("run " + q(dir / "good.toml") + " --steps 5 --out " + q(dir / "o"), dir);
  EXPECT_NE(steps.code, 0);
  EXPECT_NE(steps.err.find("--steps requires --restart"), std::string::npos) << steps.err;
}

// Bad [[group]] input and bad particle-file columns exit 2 naming the file, line and key.
TEST(Cli, BadGroupsAndParticleColumnsExitTwo) {
  const fs::path dir = scratch_dir("check_groups");
  struct Case {
    std::string name, scene_tail, expected;
  };
  const std::vector<Case> cases = {
      {"empty", "\n[[group]]\nname = \"far\"\nregion = { type = \"sphere\", centre = [1, 1, 1], radius = \"1 mm\" }\n",
       "[[group]] #1 key 'region'"},
      {"clash", "\n[[group]]\nname = \"g\"\nall = true\nfixed = \"xyzr\"\nprescribed_velocity = [0, 0, \"-1 mm/s\"]\n",
       "key 'prescribed_velocity'"},
      {"unknown", "\n[[group]]\nname = \"g\"\nall = true\nspeed = 1\n", "unknown key 'speed'"},
  };
  for (const Case& c : cases) {
    write_text(dir / (c.name + ".toml"), box_scene(100) + c.scene_tail);
    const Result r = run_cli("check " + q(dir / (c.name + ".toml")), dir);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.name + ".toml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
  // a particle file whose radius column has a velocity unit
  write_text(dir / "spheres.txt", "x[mm] y[mm] z[mm] radius[m/s]\n1 1 1 1\n");
  std::string scene = box_scene(100);
  const size_t a = scene.find("[particles]"), b = scene.find("[[wall]]");
  scene.replace(a, b - a, "[particles]\nsource = \"file\"\nfile = \"spheres.txt\"\n\n");
  write_text(dir / "unit.toml", scene);
  const Result r = run_cli("check " + q(dir / "unit.toml"), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("spheres.txt', line 1: header column 4 'radius[m/s]'"), std::string::npos) << r.err;
}

TEST(Cli, RunWritesAllOutputs) {
  const fs::path dir = scratch_dir("run");
  const std::string scene = box_scene(600, 3);
  write_text(dir / "box.toml", scene);
  const Result r = run_cli("run " + q(dir / "box.toml") + " --out " + q(dir / "out") + " --quiet", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"run.h5", "run.xdmf", "series.csv", "summary.json"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_NE(r.out.find("status            completed"), std::string::npos) << r.out;

  const json s = summary(dir / "out");
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["modules"].get<std::vector<std::string>>(), kBoxModules);
  EXPECT_EQ(s["particles"], 64);
  EXPECT_EQ(s["steps"], 600);
  EXPECT_EQ(s["steps_this_run"], 600);
  EXPECT_EQ(s["name"], "cli box");
  EXPECT_EQ(s["seed"], 7);
  EXPECT_GT(s["dt_s"].get<double>(), 0.0);
  EXPECT_EQ(s["dt_s"].get<double>(), s["dt_automatic_s"].get<double>());
  EXPECT_NEAR(s["time_s"].get<double>(), 600 * s["dt_s"].get<double>(), 1e-12 * s["time_s"].get<double>());
  EXPECT_TRUE(s["walls"].contains("floor"));
  EXPECT_FALSE(s.contains("error"));

  // frames at steps 0, 200, 400, 600; the scene text is stored
  const Frame last = read_frame(dir / "out");
  EXPECT_EQ(last.frames_in_file, 4);
  EXPECT_EQ(last.step, 600);
  EXPECT_EQ(last.id.size(), 64u);
  EXPECT_TRUE(last.finite());
  EXPECT_EQ(porelab::h5::File::open(dir / "out" / "run.h5").string_attribute("scene"), scene);

  // series.csv: a header with units and one row per series interval (600 / 1000 -> every step)
  std::ifstream csv(dir / "out" / "series.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("time_s,step_1,kinetic_energy_J", 0), 0u) << header;
  EXPECT_NE(header.find("wall_floor_stress_Pa"), std::string::npos) << header;
  long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 601);
  const std::string xdmf = read_text(dir / "out" / "run.xdmf");
  EXPECT_NE(xdmf.find("run.h5:/frames/000003/position"), std::string::npos);
}

TEST(Cli, RestartContinuesBitIdentically) {
  const fs::path dir = scratch_dir("restart");
  write_text(dir / "full.toml", box_scene(1000, 4));
  write_text(dir / "first.toml", box_scene(600, 2));
  const Result straight = run_cli("run " + q(dir / "full.toml") + " --out " + q(dir / "straight") + " -q", dir);
  ASSERT_EQ(straight.code, 0) << straight.err;
  const Result first = run_cli("run " + q(dir / "first.toml") + " --out " + q(dir / "first") + " -q", dir);
  ASSERT_EQ(first.code, 0) << first.err;
  const Result rest = run_cli("run " + q(dir / "full.toml") + " --restart " + q(dir / "first" / "run.h5") + " --steps 400 --out " +
                                    q(dir / "restarted") + " -q",
                                dir);
  ASSERT_EQ(rest.code, 0) << rest.err;
  const json s = summary(dir / "restarted");
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["steps"], 1000);
  EXPECT_EQ(s["steps_this_run"], 400);

  const Frame a = read_frame(dir / "straight"), b = read_frame(dir / "restarted"), mid = read_frame(dir / "first");
  EXPECT_EQ(a.step, 1000);
  EXPECT_EQ(b.step, 1000);
  EXPECT_EQ(a.time, b.time);
  ASSERT_EQ(a.id.size(), b.id.size());
  long moved = 0;
  for (size_t k = 0; k < a.id.size(); ++k) {
    ASSERT_TRUE(b.row.count(a.id[k])) << "id " << a.id[k];
    const size_t r = b.row.at(a.id[k]);
    EXPECT_EQ(a.position[k], b.position[r]) << "id " << a.id[k];
    EXPECT_EQ(a.velocity[k], b.velocity[r]) << "id " << a.id[k];
    EXPECT_EQ(a.angular_velocity[k], b.angular_velocity[r]) << "id " << a.id[k];
    moved += a.position[k] != mid.position[mid.row.at(a.id[k])];
  }
  EXPECT_EQ(moved, static_cast<long>(a.id.size()));  // the 400 steps after the restart did move everything
}

TEST(Cli, SigintLeavesAValidRestartableRun) {
  const fs::path dir = scratch_dir("sigint");
  write_text(dir / "long.toml", box_scene(10'000'000, 5));
  const fs::path out = dir / "out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open((dir / "child.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(PORESCALE_EXE, "porescale", "run", (dir / "long.toml").c_str(), "--out", out.c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  // wait until the step loop runs (series.csv has its header and first row: the signal handler is
  // installed before the output files are created), then let it step for about a second
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto rows = [&] {
    std::ifstream in(out / "series.csv");
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  };
  while (rows() < 2 && clock::now() - t0 < std::chrono::seconds(20)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(rows(), 2) << "the run did not start: " << read_text(dir / "child.txt");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  pid_t done = 0;
  const auto t1 = clock::now();
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 && clock::now() - t1 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "porescale did not stop within 30 s of SIGINT";
  }
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(dir / "child.txt");

  const json s = summary(out);
  EXPECT_EQ(s["status"], "interrupted");
  const long steps = s["steps"].get<long>();
  EXPECT_GT(steps, 0);
  EXPECT_LT(steps, 10'000'000);
  const Frame last = read_frame(out);
  EXPECT_EQ(last.step, steps);  // the state at the interruption is the last frame
  EXPECT_EQ(last.id.size(), 64u);
  EXPECT_TRUE(last.finite());

  const Result r = run_cli("run " + q(dir / "long.toml") + " --restart " + q(out / "run.h5") + " --steps 50 --out " + q(dir / "more") + " -q", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const json s2 = summary(dir / "more");
  EXPECT_EQ(s2["status"], "completed");
  EXPECT_EQ(s2["steps"], steps + 50);
  EXPECT_EQ(read_frame(dir / "more", 0).position, last.position);  // continues from the interrupted state
}

namespace {

// Spheres of `particles` (a [particles] section) with an optional floor, no gravity: for runs
// that are meant to go unstable.
std::string unstable_scene(const std::string& particles, long steps, bool floor, const std::string& youngs = "100 MPa") {
  std::string s = "[run]\nsteps = " + std::to_string(steps) +
                  "\n\n[output]\nframes = 2\n\n[contact]\nlaw = \"hertz_mindlin\"\n\n[[material]]\nname = \"glass\"\ndensity = \"2500 kg/m^3\"\n"
                  "youngs = \"" + youngs + "\"\n\n" + particles;
  if (floor) s += "\n[[wall]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n";
  return s;
}

// Checks what every unstable run leaves: exit 3, "unstable" on stderr with a particle and a time,
// the summary's status and error, a finite last frame; returns the summary.
json expect_unstable(const Result& r, const fs::path& out) {
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("porescale: unstable:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("particle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = "), std::string::npos) << r.err;
  const json s = summary(out);
  EXPECT_EQ(s["status"], "unstable");
  EXPECT_TRUE(s.contains("error"));
  if (s.contains("error")) {
    EXPECT_NE(r.err.find(s["error"].get<std::string>()), std::string::npos) << r.err;
  }
  EXPECT_TRUE(read_frame(out).finite());
  return s;
}

}  // namespace

TEST(Cli, SpheresDrivenIntoTheFloorStopWithTheLastGoodState) {
  // 8 spheres at 20 m/s towards a floor 20 mm below: Hertz contacts of E = 100 MPa cannot stop
  // them within 0.1 R (kinetic 2e-3 J per sphere against ~2e-4 J elastic at 0.1 R), so the overlap
  // bound trips after a few hundred steps, past at least one of the runner's snapshots
  const fs::path dir = scratch_dir("unstable_floor");
  const std::string particles = R"([particles]
source = "lattice"
lattice = "simple_cubic"
radius = "1 mm"
spacing = "3 mm"
min = [0, 0, "20 mm"]
max = ["6 mm", "6 mm", "26 mm"]
velocity = [0, 0, "-20 m/s"]
)";
  write_text(dir / "floor.toml", unstable_scene(particles, 5000, true));
  const Result r = run_cli("run " + q(dir / "floor.toml") + " --out " + q(dir / "out") + " -q", dir);
  const json s = expect_unstable(r, dir / "out");
  EXPECT_NE(r.err.find("wall 'floor'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exceeds max_overlap_fraction"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("last good state"), std::string::npos) << r.err;
  const Frame last = read_frame(dir / "out");
  // the last snapshot (every 100 steps) before the failing step named in the message
  const auto at = r.err.find("(step ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const long failed = std::stol(r.err.substr(at + 6));
  EXPECT_GT(last.step, 0);
  EXPECT_EQ(last.step, (failed - 1) / 100 * 100) << "failed at step " << failed;
  EXPECT_EQ(s["steps"], last.step);
  for (size_t k = 0; k < last.id.size(); ++k) EXPECT_GT(last.position[k].z(), last.radius[k]) << "id " << last.id[k];  // not yet at the floor
}

TEST(Cli, RunawaySpeedStopsAtTheFirstStep) {
  // 1 km/s moves a 1 mm sphere ~5 radii per step, far past the 0.25 radius limit
  const fs::path dir = scratch_dir("unstable_speed");
  const std::string particles = R"([particles]
source = "lattice"
lattice = "simple_cubic"
radius = "1 mm"
spacing = "3 mm"
min = [0, 0, 0]
max = ["6 mm", "3 mm", "3 mm"]
velocity = ["1 km/s", 0, 0]
)";
  write_text(dir / "fast.toml", unstable_scene(particles, 100, false));
  const Result r = run_cli("run " + q(dir / "fast.toml") + " --out " + q(dir / "out") + " -q", dir);
  expect_unstable(r, dir / "out");
  EXPECT_NE(r.err.find("runaway kinetic energy"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(step 1)"), std::string::npos) << r.err;
  const Frame last = read_frame(dir / "out"), first = read_frame(dir / "out", 0);
  EXPECT_EQ(last.step, 0);
  EXPECT_EQ(last.position, first.position);  // the initial state is the last good one
}

TEST(Cli, SpheresOverlappingAtTheStartAreReportedWithOutputs) {
  // two stiff spheres (E = 70 GPa) whose centres are 1.5 R apart: a 50 % overlap before any step
  const fs::path dir = scratch_dir("unstable_overlap");
  write_text(dir / "pair.txt", "x,y,z,radius\n0,0,0,1e-3\n1.5e-3,0,0,1e-3\n");
  write_text(dir / "pair.toml", unstable_scene("[particles]\nsource = \"file\"\nfile = \"pair.txt\"\n", 100, false, "70 GPa"));
  const Result r = run_cli("run " + q(dir / "pair.toml") + " --out " + q(dir / "out") + " -q", dir);
  const json s = expect_unstable(r, dir / "out");
  EXPECT_NE(r.err.find("between particles 0 and 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = 0 s (step 0)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at the start"), std::string::npos) << r.err;
  EXPECT_EQ(s["steps"], 0);
  const Frame only = read_frame(dir / "out");
  EXPECT_EQ(only.frames_in_file, 1);
  EXPECT_EQ(only.id.size(), 2u);
  EXPECT_EQ(only.position[1], Vec3(1.5e-3, 0, 0));
}

TEST(Cli, FrameSourceStartsFromAnEarlierRun) {
  const fs::path dir = scratch_dir("frame");
  // 9 spheres of two materials sliding over a floor at 0.5 m/s: friction spins them up
  std::string spheres = "x,y,z,radius,material\n";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      spheres += std::to_string(i * 2.5e-3) + "," + std::to_string(j * 2.5e-3) + ",0.99e-3,1e-3," + ((i + j) % 2 ? "b" : "a") + "\n";
  write_text(dir / "spheres.txt", spheres);
  const std::string materials = R"(
[[material]]
name = "a"
density = "2500 kg/m^3"
youngs = "100 MPa"
friction = 0.5

[[material]]
name = "b"
density = "2600 kg/m^3"
youngs = "100 MPa"
friction = 0.5
)";
  const std::string floor = "\n[[wall]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nmaterial = \"a\"\n";
  const std::string head = "[output]\nframes = 2\n\n[gravity]\nacceleration = [0, 0, \"-9.81 m/s^2\"]\n\n[contact]\nlaw = \"hertz_mindlin\"\n";
  write_text(dir / "slide.toml", "[run]\nsteps = 300\n\n" + head + materials +
                                     "\n[particles]\nsource = \"file\"\nfile = \"spheres.txt\"\nvelocity = [\"0.5 m/s\", 0, 0]\n" + floor);
  const Result first = run_cli("run " + q(dir / "slide.toml") + " --out " + q(dir / "slide") + " -q", dir);
  ASSERT_EQ(first.code, 0) << first.err;

  // the next scene lists the materials in another order (and one more), with a new density
  const std::string next_materials = R"(
[[material]]
name = "c"
density = "1000 kg/m^3"
youngs = "10 MPa"

[[material]]
name = "b"
density = "2600 kg/m^3"
youngs = "100 MPa"
friction = 0.5

[[material]]
name = "a"
density = "3000 kg/m^3"
youngs = "100 MPa"
friction = 0.5
)";
  const std::string particles = "\n[particles]\nsource = \"frame\"\nfile = \"slide/run.h5\"\nframe = -1\n";
  write_text(dir / "next.toml", "[run]\nsteps = 50\n\n" + head + next_materials + particles + floor);
  const Result check = run_cli("check " + q(dir / "next.toml"), dir);
  EXPECT_EQ(check.code, 0) << check.err;
  EXPECT_NE(check.out.find("particles 9, walls 1"), std::string::npos) << check.out;
  const Result next = run_cli("run " + q(dir / "next.toml") + " --out " + q(dir / "next") + " -q", dir);
  ASSERT_EQ(next.code, 0) << next.err;
  EXPECT_EQ(summary(dir / "next")["particles"], 9);

  const Frame was = read_frame(dir / "slide"), now = read_frame(dir / "next", 0);
  EXPECT_EQ(was.step, 300);
  EXPECT_EQ(now.step, 0);
  ASSERT_EQ(now.id.size(), was.id.size());
  double spin = 0;
  for (size_t k = 0; k < was.id.size(); ++k) {
    ASSERT_TRUE(now.row.count(was.id[k])) << "id " << was.id[k];
    const size_t r = now.row.at(was.id[k]);
    EXPECT_EQ(now.position[r], was.position[k]);
    EXPECT_EQ(now.velocity[r], was.velocity[k]);
    EXPECT_EQ(now.angular_velocity[r], was.angular_velocity[k]);
    EXPECT_EQ(now.radius[r], was.radius[k]);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(now.orientation[4 * r + c], was.orientation[4 * k + c]);
    EXPECT_EQ(now.material_names.at(static_cast<size_t>(now.material[r])), was.material_names.at(static_cast<size_t>(was.material[k])));
    spin += was.angular_velocity[k].norm();
  }
  EXPECT_GT(spin, 0.0);  // the frame carried spins (and hence orientations) worth checking
  EXPECT_NE(now.material_names, was.material_names);  // the indices really were remapped

  // a material of the earlier run that the scene lacks: exit 2 naming the run file and material
  const std::string without_b = next_materials.substr(0, next_materials.find("[[material]]\nname = \"b\"")) +
                                next_materials.substr(next_materials.find("[[material]]\nname = \"a\""));
  write_text(dir / "no_b.toml", "[run]\nsteps = 50\n\n" + head + without_b + particles + floor);
  const Result no_b = run_cli("check " + q(dir / "no_b.toml"), dir);
  EXPECT_EQ(no_b.code, 2);
  EXPECT_NE(no_b.err.find((dir / "slide" / "run.h5").string()), std::string::npos) << no_b.err;
  EXPECT_NE(no_b.err.find("material 'b'"), std::string::npos) << no_b.err;
}

// Fault injection on the built programs (porescale and reservoir run as child processes):
//   kill -9   a run with frequent frames and checkpoints killed at 20 seeded random moments: each
//             time every frame that run.xdmf lists reads back, summary.json says "running", and
//             the last checkpoint restarts (exit 0);
//   full disk a run under a file-size limit (RLIMIT_FSIZE, writes then fail with EFBIG as on a
//             full disk): exit 2 naming the file and the reason, no signal, earlier frames and the
//             last checkpoint valid, summary "failed";
//   two runs  a second run into a directory in use is refused before it touches anything (also
//             with HDF5_USE_FILE_LOCKING=FALSE), and the first completes with valid files;
//   outputs   a second run into a finished run's directory is refused without --overwrite; a
//             symbolic link planted as an output or as the lock is never followed;
//   restart   a checkpoint of another scene is refused (unless --allow-scene-change); a restart
//             leaves no file in TMPDIR;
//   continue  a run killed at seeded moments and continued in place (--continue, wall-time
//             checkpoints) each time ends with the uninterrupted run's series, bit for bit (falling
//             spheres; a bonded triaxial lab test); a finished run is not continued over;
//   damage    checkpoints, table files and run.h5 files read by source = "frame", with a flipped
//             bit (seeded): refused with exit 2 or read, never a signal or a hang.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "porelab/h5.h"
#include "scratch.h"
#include "spawn.h"

#if !defined(PORESCALE_EXE) || !defined(RESERVOIR_EXE) || !defined(UPSCALE_EXE)
#error "tests/CMakeLists.txt defines PORESCALE_EXE, RESERVOIR_EXE and UPSCALE_EXE"
#endif

namespace fs = std::filesystem;
using porelab_test::Outcome;
using porelab_test::spawn;
using porelab_test::SpawnOptions;

namespace {

// 125 spheres falling onto a floor: many frames and checkpoints in a run of about two seconds
// (the default 30,000 steps).
std::string scene(long steps = 30000, const std::string& name = "faults", bool step_checkpoints = true) {
  return "[run]\nname = \"" + name + "\"\nsteps = " + std::to_string(steps) + R"(
seed = 1
[output]
frame_every = 250
)" + std::string(step_checkpoints ? "checkpoint_every = 500\n" : "") + R"(
[gravity]
acceleration = [0, 0, "-9.81 m/s^2"]
[contact]
law = "hertz_mindlin"
[[material]]
name = "glass"
density = "2500 kg/m^3"
youngs = "100 MPa"
restitution = 0.5
[particles]
source = "lattice"
lattice = "simple_cubic"
radius = "1 mm"
spacing = "2.2 mm"
min = [0, 0, "1 mm"]
max = ["11 mm", "11 mm", "12 mm"]
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
)";
}

// A radial depletion field with the given rock section and schedule.
std::string field_text(int cells, const std::string& rock, const std::string& end, const std::string& interval) {
  return "[grid]\ngeometry = \"radial\"\ncells = " + std::to_string(cells) + R"(
well_radius = "0.1 m"
outer_radius = "500 m"
thickness = "30 m"
[fluid]
viscosity = "1 cP"
compressibility = "1.5e-9 1/Pa"
density = "750 kg/m^3"
[rock]
)" + rock + R"(
[initial]
pressure = "50 MPa"
vertical_effective_stress = "26 MPa"
[well]
control = "rate"
rate = "200 m^3/d"
bhp_limit = "25 MPa"
[schedule]
end = ")" + end + "\"\noutput_interval = \"" + interval + "\"\n";
}

fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::vector<std::string> args(std::initializer_list<std::string> a) { return a; }

// The frames run.xdmf lists; each must read (positions of the right shape).  Returns their count.
int check_frames(const fs::path& dir) {
  const std::string xdmf = porelab_test::read_file(dir / "run.xdmf");
  const std::regex frame("Grid Name=\"frame_([0-9]+)\"");
  std::vector<std::string> listed;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), frame); it != std::sregex_iterator(); ++it) listed.push_back((*it)[1]);
  if (listed.empty()) return 0;
  const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
  for (const auto& n : listed) {
    const porelab::h5::Group g = f.group("frames/" + n);
    std::vector<hsize_t> d;
    const std::vector<double> x = g.read<double>("position", &d);
    EXPECT_EQ(d.size(), 2u) << n;
    EXPECT_EQ(x.size(), 125u * 3u) << n;
    g.read<double>("velocity");
    g.double_attribute("time_s");
  }
  return static_cast<int>(listed.size());
}

std::string status_of(const fs::path& dir) {
  return nlohmann::json::parse(porelab_test::read_file(dir / "summary.json"))["status"].get<std::string>();
}

double straight_run_seconds() {
  static const double s = [] {
    const fs::path dir = porelab_test::scratch_dir("straight");
    const fs::path sc = write(dir / "scene.toml", scene());
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome r = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir);
    EXPECT_EQ(r.code, 0) << r.err;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }();
  return s;
}

}  // namespace

TEST(Faults, KillAtTwentyRandomMomentsLeavesReadableFramesAndARestartableCheckpoint) {
  const double total = straight_run_seconds();
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> moment(0.15 * total, 0.95 * total);
  // The killed runs are four times longer than the timed one, so that a kill moment drawn from the
  // timed run's span falls inside the run even when the machine's load changes between the two.
  int killed = 0, restarted = 0, frames = 0;
  for (int k = 0; k < 20; ++k) {
    const fs::path dir = porelab_test::scratch_dir("kill_" + std::to_string(k));
    const fs::path sc = write(dir / "scene.toml", scene(4 * 30000));
    SpawnOptions o;
    o.kill_after_s = moment(rng);
    const Outcome r = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir, o);
    if (!r.killed) continue;  // finished before the moment: nothing to check
    ++killed;
    SCOPED_TRACE("killed after " + std::to_string(o.kill_after_s) + " s");
    // "completed" when the kill came after the final summary, while the process was exiting
    const std::string status = status_of(dir / "out");
    EXPECT_TRUE(status == "running" || status == "completed") << status;
    frames += check_frames(dir / "out");
    ASSERT_TRUE(fs::exists(dir / "out" / "checkpoint.h5")) << "no checkpoint after " << o.kill_after_s << " s";
    const Outcome c = spawn(args({PORESCALE_EXE, "run", sc.string(), "--restart", (dir / "out").string(), "--out", (dir / "cont").string(),
                                  "--steps", "300", "--quiet"}),
                            dir);
    EXPECT_EQ(c.code, 0) << c.err;
    restarted += c.code == 0;
    EXPECT_EQ(status_of(dir / "cont"), "completed");
  }
  EXPECT_GE(killed, 15) << "most of the 20 kills must fall inside the run";
  EXPECT_EQ(restarted, killed) << "every killed run must restart from its last checkpoint";
  EXPECT_GT(frames, 0);
}

TEST(Faults, FullDiskEndsWithAClearErrorAndValidEarlierFiles) {
  const fs::path dir = porelab_test::scratch_dir("full");
  const fs::path sc = write(dir / "scene.toml", scene());
  SpawnOptions o;
  o.file_size_limit = 400 * 1024;  // run.h5 outgrows it; the checkpoint (~40 KB) does not
  const Outcome r = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir, o);
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run.h5"), std::string::npos) << r.err;
  EXPECT_EQ(status_of(dir / "out"), "failed");
  EXPECT_GT(check_frames(dir / "out"), 0);
  const Outcome c = spawn(args({PORESCALE_EXE, "run", sc.string(), "--restart", (dir / "out").string(), "--out", (dir / "cont").string(),
                                "--steps", "300", "--quiet"}),
                          dir);
  EXPECT_EQ(c.code, 0) << c.err;
}

// A real full disk where the test may mount a small tmpfs (root; skipped elsewhere).
TEST(Faults, NoSpaceLeftOnDeviceOnASmallTmpfs) {
  const fs::path dir = porelab_test::scratch_dir("tmpfs"), disk = porelab_test::scratch_dir("tmpfs_disk");
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=256k") != 0) GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  struct Unmount {
    fs::path at;
    ~Unmount() { ::umount2(at.c_str(), MNT_DETACH); }
  } unmount{disk};
  const fs::path sc = write(dir / "scene.toml", scene());
  const Outcome r = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (disk / "out").string(), "--quiet"}), dir);
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_GT(check_frames(disk / "out"), 0);
  fs::remove_all(disk / "out");
  const fs::path field = write(dir / "field.toml", field_text(200, "porosity = 0.3\npermeability = \"100 mD\"", "10 yr", "1 day"));
  const Outcome f = spawn(args({RESERVOIR_EXE, "run", field.string(), "--out", (disk / "forecast").string(), "--quiet"}), dir);
  EXPECT_EQ(f.signal, 0) << f.err;
  EXPECT_TRUE(f.code == 2 || f.code == 3) << f.code << "\n" << f.err;
  EXPECT_NE(f.err.find("No space left on device"), std::string::npos) << f.err;
}

TEST(Faults, ReservoirFullDiskEndsWithAnError) {
  const fs::path dir = porelab_test::scratch_dir("reservoir_full");
  const fs::path field = write(dir / "field.toml", field_text(200, "porosity = 0.3\npore_compressibility = \"1e-9 1/Pa\"\npermeability = \"100 mD\"", "10 yr", "1 day"));
  SpawnOptions o;
  o.file_size_limit = 64 * 1024;
  const Outcome r = spawn(args({RESERVOIR_EXE, "run", field.string(), "--out", (dir / "out").string(), "--quiet"}), dir, o);
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_TRUE(r.code == 2 || r.code == 3) << r.code << "\n" << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
}

TEST(Faults, SecondRunIntoADirectoryInUseIsRefusedBeforeTouchingIt) {
  for (const bool hdf5_locking : {true, false}) {
    SCOPED_TRACE(hdf5_locking ? "HDF5 file locking on" : "HDF5_USE_FILE_LOCKING=FALSE");
    const fs::path dir = porelab_test::scratch_dir(hdf5_locking ? "two_runs" : "two_runs_nolock");
    const fs::path sc = write(dir / "scene.toml", scene(30000));
    fs::create_directories(dir / "a");
    fs::create_directories(dir / "b");
    SpawnOptions o;
    if (!hdf5_locking) o.env = {{"HDF5_USE_FILE_LOCKING", "FALSE"}};
    Outcome first;
    std::thread t([&] { first = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir / "a", o); });
    for (int k = 0; k < 5000 && !fs::exists(dir / "out" / "run.h5"); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const Outcome second = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet", "--overwrite"}), dir / "b", o);
    t.join();
    EXPECT_EQ(second.code, 2) << second.err;
    EXPECT_NE(second.err.find("in use by another run"), std::string::npos) << second.err;
    EXPECT_EQ(first.code, 0) << first.err;
    EXPECT_EQ(status_of(dir / "out"), "completed");
    EXPECT_EQ(check_frames(dir / "out"), 121);
    const std::string csv = porelab_test::read_file(dir / "out" / "series.csv");
    EXPECT_EQ(csv.find('\0'), std::string::npos) << "NUL bytes in series.csv";
    EXPECT_FALSE(fs::exists(dir / "out" / ".porelab.lock")) << "the lock is released at the end";
  }
}

TEST(Faults, EarlierRunIsNotReplacedWithoutOverwriteAndLinksAreNotFollowed) {
  const fs::path dir = porelab_test::scratch_dir("overwrite");
  const fs::path sc = write(dir / "scene.toml", scene(500));
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return spawn(a, dir);
  };
  ASSERT_EQ(run({}).code, 0);
  const std::string before = porelab_test::read_file(dir / "out" / "series.csv");
  const Outcome again = run({});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("holds an earlier run"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(porelab_test::read_file(dir / "out" / "series.csv"), before) << "the refused run touched the earlier outputs";
  EXPECT_EQ(run({"--overwrite"}).code, 0);

  // a link planted where an output goes is removed, not written through
  const fs::path victim = write(dir / "victim.txt", "precious");
  fs::remove(dir / "out" / "run.h5");
  fs::create_symlink(victim, dir / "out" / "run.h5");
  EXPECT_EQ(run({"--overwrite"}).code, 0);
  EXPECT_EQ(porelab_test::read_file(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(dir / "out" / "run.h5"));
  // a link as the lock is refused
  fs::create_symlink(victim, dir / "out" / ".porelab.lock");
  const Outcome locked = run({"--overwrite"});
  EXPECT_EQ(locked.code, 2);
  EXPECT_NE(locked.err.find("symbolic link"), std::string::npos) << locked.err;
  EXPECT_EQ(porelab_test::read_file(victim), "precious");
}

TEST(Faults, RestartChecksTheSceneAndUsesNoTemporaryFiles) {
  const fs::path dir = porelab_test::scratch_dir("restart_scene");
  const fs::path sc = write(dir / "scene.toml", scene(500));
  ASSERT_EQ(spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir).code, 0);
  // the same scene, run longer and with other outputs: accepted
  std::string longer = scene(900);
  longer.replace(longer.find("frame_every = 250"), 17, "frame_every = 300");
  const fs::path sl = write(dir / "longer.toml", longer);
  const fs::path tmp = porelab_test::scratch_dir("restart_tmpdir");
  SpawnOptions o;
  o.env = {{"TMPDIR", tmp.string()}};
  const Outcome ok = spawn(args({PORESCALE_EXE, "run", sl.string(), "--restart", (dir / "out").string(), "--out", (dir / "cont").string(), "--quiet"}), dir, o);
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::is_empty(tmp)) << "a restart wrote into TMPDIR";
  // another scene (a different material): refused, unless asked for
  std::string other = scene(900);
  other.replace(other.find("restitution = 0.5"), 17, "restitution = 0.6");
  const fs::path so = write(dir / "other.toml", other);
  const Outcome refused = spawn(args({PORESCALE_EXE, "run", so.string(), "--restart", (dir / "out").string(), "--out", (dir / "x").string(), "--quiet"}), dir);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("another scene"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "x" / "run.h5")) << "refused before any output";
  const Outcome forced = spawn(args({PORESCALE_EXE, "run", so.string(), "--restart", (dir / "out").string(), "--out", (dir / "y").string(),
                                     "--allow-scene-change", "--quiet"}),
                               dir);
  EXPECT_EQ(forced.code, 0) << forced.err;
  // continuing into the run's own directory keeps its checkpoint until a new one replaces it
  const Outcome same = spawn(args({PORESCALE_EXE, "run", sl.string(), "--restart", (dir / "out").string(), "--out", (dir / "out").string(),
                                   "--overwrite", "--quiet"}),
                             dir);
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(status_of(dir / "out"), "completed");
}

namespace {

nlohmann::json summary_of(const fs::path& dir) { return nlohmann::json::parse(porelab_test::read_file(dir / "summary.json")); }

// run.h5's series, column by column.
std::map<std::string, std::vector<double>> h5_series(const fs::path& dir) {
  const porelab::h5::File f = porelab::h5::File::open(dir / "run.h5");
  const porelab::h5::Group g = f.group("series");
  std::map<std::string, std::vector<double>> out;
  for (const auto& n : g.children()) out[n] = g.read<double>(n);
  return out;
}

// The scene run straight into `straight`, then into `continued` killed (SIGKILL) at `kills` seeded
// moments of the straight run's span, each attempt a --continue with a checkpoint every 20 ms of
// wall time, and a last --continue to the end.  Returns how many attempts were killed after a
// checkpoint was written (so that the next one continued from it).
int kill_and_continue(const fs::path& sc, const fs::path& dir, int kills, unsigned seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto base = args({PORESCALE_EXE, "run", sc.string(), "--quiet", "--threads", "1"});
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Outcome s = spawn(with({"--out", (dir / "straight").string()}), dir);
  EXPECT_EQ(s.code, 0) << s.err;
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> moment(0.2 * total, 0.8 * total);
  const auto cont = with({"--out", (dir / "continued").string(), "--continue", "--checkpoint-interval", "0.02"});
  int from_checkpoint = 0;
  for (int k = 0; k < kills; ++k) {
    SpawnOptions o;
    o.kill_after_s = moment(rng);
    const Outcome r = spawn(cont, dir, o);
    if (!r.killed) {
      EXPECT_EQ(r.code, 0) << "attempt " << k << ": " << r.err;
      break;  // finished before the moment
    }
    // (no summary: killed while the continuation replaced the earlier outputs)
    const bool summary = fs::exists(dir / "continued" / "summary.json");
    if (summary && status_of(dir / "continued") == "completed") break;  // killed while it exited
    from_checkpoint += summary && fs::exists(dir / "continued" / "checkpoint.h5") && status_of(dir / "continued") == "running";
  }
  if (!fs::exists(dir / "continued" / "summary.json") || status_of(dir / "continued") != "completed") {
    const Outcome r = spawn(cont, dir);
    EXPECT_EQ(r.code, 0) << r.err;
  }
  return from_checkpoint;
}

// The first line in which two texts differ (-1: none).
long first_different_line(const std::string& a, const std::string& b) {
  std::istringstream x(a), y(b);
  std::string lx, ly;
  for (long n = 1;; ++n) {
    const bool gx = static_cast<bool>(std::getline(x, lx)), gy = static_cast<bool>(std::getline(y, ly));
    if (!gx && !gy) return -1;
    if (gx != gy || lx != ly) return n;
  }
}

void expect_same_run(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(first_different_line(porelab_test::read_file(a / "series.csv"), porelab_test::read_file(b / "series.csv")), -1)
      << "series.csv differs from that line on (continued from step " << summary_of(b).value("continued_from_step", -1L) << ")";
  const auto ha = h5_series(a), hb = h5_series(b);
  ASSERT_EQ(ha.size(), hb.size());
  for (const auto& [name, x] : ha) {  // bit for bit (NaN included)
    const std::vector<double>& y = hb.at(name);
    EXPECT_TRUE(x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0) << "run.h5 series " << name;
  }
  const nlohmann::json sa = summary_of(a), sb = summary_of(b);
  EXPECT_EQ(sb["status"], "completed");
  for (const char* k : {"steps", "time_s", "kinetic_energy_J", "elastic_energy_J", "contacts_per_particle", "walls", "test", "bonds"})
    EXPECT_EQ(sa.value(k, nlohmann::json()), sb.value(k, nlohmann::json())) << k;
  // and the last attempt went on from a checkpoint rather than from the start
  EXPECT_TRUE(sb.contains("continued_from_step"));
  EXPECT_LT(sb["steps_this_run"].get<long>(), sb["steps"].get<long>());
  EXPECT_GE(sb["wall_total_s"].get<double>(), sb["wall_s"].get<double>());
}

}  // namespace

TEST(Faults, KilledRunsContinueInPlaceToTheUninterruptedSeries) {
  {  // 125 spheres falling onto a floor, checkpoints by wall time only
    const fs::path dir = porelab_test::scratch_dir("continue_spheres");
    const fs::path sc = write(dir / "scene.toml", scene(30000, "faults", false));
    SCOPED_TRACE("falling spheres");
    const int continued = kill_and_continue(sc, dir, 4, 20261222);
    EXPECT_GE(continued, 1) << "no attempt was killed after its first checkpoint";
    expect_same_run(dir / "straight", dir / "continued");
    // a finished run is not continued over (nor replaced) without --overwrite
    const std::string before = porelab_test::read_file(dir / "continued" / "series.csv");
    const Outcome again = spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "continued").string(), "--continue", "--quiet"}), dir);
    EXPECT_EQ(again.code, 2);
    EXPECT_EQ(porelab_test::read_file(dir / "continued" / "series.csv"), before);
  }
  {  // a bonded triaxial lab test (its stages, servo walls and curve ride in the checkpoint)
    const fs::path dir = porelab_test::scratch_dir("continue_triaxial");
    const fs::path sc = write(dir / "scene.toml", porelab_test::read_file(fs::path(PORELAB_TEST_DATA_DIR) / "calibrate" / "twin_triaxial.toml"));
    SCOPED_TRACE("triaxial");
    EXPECT_GE(kill_and_continue(sc, dir, 3, 7), 1) << "no attempt was killed after its first checkpoint";
    expect_same_run(dir / "straight", dir / "continued");
  }
}

TEST(Faults, DamagedCheckpointsAndTablesAreRefusedNeverCrash) {
  const fs::path dir = porelab_test::scratch_dir("damage");
  const fs::path sc = write(dir / "scene.toml", scene(500));
  ASSERT_EQ(spawn(args({PORESCALE_EXE, "run", sc.string(), "--out", (dir / "out").string(), "--quiet"}), dir).code, 0);
  ASSERT_EQ(spawn(args({UPSCALE_EXE, "table", "ewing-bank", "--out", (dir / "table").string()}), dir).code, 0);
  const std::string checkpoint = porelab_test::read_file(dir / "out" / "checkpoint.h5");
  const std::string table = porelab_test::read_file(dir / "table" / "ewing_bank_closed_form.h5");
  write(dir / "field.toml", field_text(20, "table = \"damaged.h5\"", "1 yr", "1 month"));
  const std::string run = porelab_test::read_file(dir / "out" / "run.h5");
  std::string from_frame = scene(10);
  from_frame.replace(from_frame.find("source = \"lattice\""), std::string::npos,
                     "source = \"frame\"\nfile = \"damaged_run.h5\"\nframe = -1\n");
  const fs::path sf = write(dir / "from_frame.toml", from_frame);
  std::mt19937_64 rng(16);
  int refused_checkpoints = 0, refused_tables = 0, refused_frames = 0;
  for (int k = 0; k < 40; ++k) {
    std::string c = checkpoint, t = table;
    c[rng() % c.size()] ^= static_cast<char>(1u << (rng() % 8));
    t[rng() % t.size()] ^= static_cast<char>(1u << (rng() % 8));
    write(dir / "damaged_checkpoint.h5", c);
    write(dir / "damaged.h5", t);
    const Outcome rc = spawn(args({PORESCALE_EXE, "run", sc.string(), "--restart", (dir / "damaged_checkpoint.h5").string(), "--out",
                                   (dir / ("r" + std::to_string(k))).string(), "--steps", "10", "--quiet"}),
                             dir, SpawnOptions{.timeout_s = 20, .file_size_limit = -1, .env = {}, .kill_after_s = -1});
    EXPECT_FALSE(rc.timed_out) << "mutant " << k;
    EXPECT_EQ(rc.signal, 0) << "mutant " << k << ": " << rc.err;
    EXPECT_TRUE(rc.code == 0 || rc.code == 2) << rc.code << " " << rc.err;
    refused_checkpoints += rc.code == 2;
    const Outcome rt = spawn(args({RESERVOIR_EXE, "check", (dir / "field.toml").string()}), dir, SpawnOptions{.timeout_s = 20, .file_size_limit = -1, .env = {}, .kill_after_s = -1});
    EXPECT_FALSE(rt.timed_out) << "mutant " << k;
    EXPECT_EQ(rt.signal, 0) << "mutant " << k << ": " << rt.err;
    EXPECT_TRUE(rt.code == 0 || rt.code == 2) << rt.code << " " << rt.err;
    refused_tables += rt.code == 2;
    std::string r = run;
    r[rng() % r.size()] ^= static_cast<char>(1u << (rng() % 8));
    write(dir / "damaged_run.h5", r);
    const Outcome rf = spawn(args({PORESCALE_EXE, "check", sf.string()}), dir, SpawnOptions{.timeout_s = 20, .file_size_limit = -1, .env = {}, .kill_after_s = -1});
    EXPECT_FALSE(rf.timed_out) << "mutant " << k;
    EXPECT_EQ(rf.signal, 0) << "mutant " << k << ": " << rf.err;
    // 3: a flipped bit in a position that makes spheres overlap is found by the start-up check
    EXPECT_TRUE(rf.code == 0 || rf.code == 2 || rf.code == 3) << rf.code << " " << rf.err;
    refused_frames += rf.code == 2;
  }
  std::printf("refused: %d of 40 checkpoints, %d of 40 tables, %d of 40 run.h5 read by source = \"frame\"\n", refused_checkpoints,
              refused_tables, refused_frames);
  EXPECT_GT(refused_checkpoints, 20) << "most flipped bytes land in checked metadata or sealed data";
  EXPECT_GT(refused_tables, 20);
}

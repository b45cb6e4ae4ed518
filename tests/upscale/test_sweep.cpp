// `upscale run` on real sweeps of a tiny oedometer (tests/data/upscale/oedometer_tiny.toml, about
// 80 spheres, 1-3 s a point): table rows equal the mean of the replicates' summaries; a sweep
// killed (SIGKILL) after its first point resumes without rerunning it and ends with the tables of
// an uninterrupted sweep; bad sweep files exit 2 naming file, line and key and leave no output
// directory; a point whose consolidation cannot equilibrate exits 3 naming it, and the table of
// the other point equals that point's summary exactly; two MPI ranks give the serial tables.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "expect_uniaxial_rows.h"
#include "sweep/sweep_file.h"
#include "sweep/sweep_runner.h"
#include "table_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kData = PORELAB_TEST_DATA_DIR "/upscale";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("porelab_test_sweep_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

json read_json(const fs::path& p) { return json::parse(slurp(p)); }

struct Child {
  pid_t pid = -1;
  fs::path err;
};

// upscale ARGS with stdout and stderr into files beside `log`.
Child start(const std::vector<std::string>& args, const fs::path& log) {
  Child c;
  c.err = log.string() + ".err";
  c.pid = ::fork();
  if (c.pid == 0) {
    const std::string out = log.string() + ".out";
    if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(c.err.c_str(), "w", stderr)) ::_exit(127);
    std::vector<char*> argv{const_cast<char*>(UPSCALE_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(UPSCALE_EXE, argv.data());
    ::_exit(127);
  }
  return c;
}

int wait_for(const Child& c) {
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_upscale(const std::vector<std::string>& args, const fs::path& log, std::string* err = nullptr) {
  const Child c = start(args, log);
  const int rc = wait_for(c);
  if (err) *err = slurp(c.err);
  return rc;
}

// Columns and every attribute but the creation date of DIR/<name>.csv, and the HDF5 columns.
void expect_same_table(const fs::path& a_dir, const fs::path& b_dir, const std::string& name) {
  SCOPED_TRACE(name);
  upscale::TableData a = upscale::read_table(a_dir / (name + ".csv")), b = upscale::read_table(b_dir / (name + ".csv"));
  a.attributes.erase("created");
  b.attributes.erase("created");
  EXPECT_EQ(a.attributes, b.attributes);
  EXPECT_EQ(a.column_order, b.column_order);
  EXPECT_EQ(a.columns, b.columns);
  const upscale::TableData ah = upscale::read_table(a_dir / "tables.h5", name), bh = upscale::read_table(b_dir / "tables.h5", name);
  EXPECT_EQ(ah.columns, bh.columns);
  EXPECT_EQ(ah.columns, a.columns);
}

struct FileId {
  ino_t inode;
  timespec mtime;
};
FileId file_id(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return {st.st_ino, st.st_mtim};
}

}  // namespace

// Two replicates, run in-process: each row is the mean (and sample std) of the two summaries.
TEST(Sweep, ReplicateTableRowsAreTheMeansOfTheSummaries) {
  const fs::path out = fresh_dir("replicates");
  upscale::sweep::Sweep sweep = upscale::sweep::read_sweep(kData / "oedometer_replicates.toml");
  ASSERT_EQ(sweep.points.size(), 2u);
  EXPECT_EQ(sweep.points[0].seed, 12);
  EXPECT_EQ(sweep.points[1].seed, 13);
  upscale::sweep::check_points_load(sweep);
  upscale::sweep::RunnerOptions o;
  o.out = out;
  o.threads = 1;
  const upscale::sweep::SweepOutcome r = upscale::sweep::SweepRunner(sweep, o).run();
  ASSERT_TRUE(r.failed.empty()) << r.failed[0];
  ASSERT_FALSE(r.interrupted);
  ASSERT_TRUE(r.table_errors.empty()) << r.table_errors[0];
  EXPECT_EQ(r.tables, (std::vector<std::string>{"uniaxial_strain", "uniaxial_strain_unloading"}));

  const json s0 = read_json(out / "points/0000/summary.json")["test"], s1 = read_json(out / "points/0001/summary.json")["test"];
  const upscale::TableData t = upscale::read_table(out / "uniaxial_strain.csv");
  const upscale::TableData h = upscale::read_table(out / "tables.h5", "uniaxial_strain");
  EXPECT_EQ(h.columns, t.columns);  // 17 significant digits: the CSV reads back exactly
  const size_t rows = s0["load_points"].size();
  ASSERT_GE(rows, 3u);  // seated + two load steps
  ASSERT_EQ(t.column("porosity").size(), rows);
  const std::vector<std::pair<std::string, std::string>> columns = {{"porosity", "porosity_eq62_1"}, {"strain_zz", "eps_zz_1"},
                                                                    {"permeability_m2", "permeability_m2"}, {"k_over_k0", "k_over_k0_1"},
                                                                    {"k0_ratio", "K0_1"}, {"grain_size_m", "D_a_m"}};
  for (size_t row = 0; row < rows; ++row) {
    const json &a = s0["load_points"][row], &b = s1["load_points"][row];
    EXPECT_EQ(t.column("effective_stress_Pa")[row], a["sigma_nominal_Pa"].get<double>());
    for (const auto& [column, key] : columns) {
      const double x = a[key].get<double>(), y = b[key].get<double>();
      const double mean = (x + y) / 2.0;
      EXPECT_EQ(t.column(column)[row], mean) << column << " row " << row;
      EXPECT_DOUBLE_EQ(t.column(column + "_std")[row], std::sqrt((x - mean) * (x - mean) + (y - mean) * (y - mean))) << column;
    }
    const double broken = (a["broken_tensile_1"].get<double>() + a["broken_shear_1"].get<double>() + b["broken_tensile_1"].get<double>() +
                           b["broken_shear_1"].get<double>()) / 2.0;
    EXPECT_EQ(t.column("broken_bonds")[row], broken);
    EXPECT_EQ(t.column("pv_multiplier")[row], t.column("porosity")[row] / t.column("porosity")[0]);
  }
  EXPECT_EQ(t.attributes.at("replicates"), "2");
  EXPECT_EQ(t.attributes.at("point_sha256"), sweep.points[0].scene_sha256 + "," + sweep.points[1].scene_sha256);
  const upscale::TableData u = upscale::read_table(out / "uniaxial_strain_unloading.csv");
  EXPECT_EQ(u.column("effective_stress_Pa").size(), s0["unload_points"].size());

  const json m = read_json(out / "manifest.json");
  EXPECT_EQ(m["sweep_text"].get<std::string>(), sweep.text);
  for (const char* k : {"sweep_path", "porelab_version", "commit", "started", "points"}) EXPECT_TRUE(m.contains(k)) << k;
  ASSERT_EQ(m["points"].size(), 2u);
  for (const auto& p : m["points"]) {
    EXPECT_EQ(p["status"], "completed");
    for (const char* k : {"index", "values", "replicate", "seed", "scene_text", "scene_sha256", "message", "wall_s"}) EXPECT_TRUE(p.contains(k)) << k;
  }
  fs::remove_all(out);
}

// Killed after its first point, the sweep resumes: the finished point is not run again, and the
// tables equal those of a sweep that was never interrupted.
TEST(Sweep, ResumeAfterKillKeepsFinishedPointsAndGivesTheSameTables) {
  const fs::path ref = fresh_dir("reference"), out = fresh_dir("killed");
  const std::string sweep = (kData / "oedometer_replicates.toml").string();
  ASSERT_EQ(run_upscale({"run", sweep, "--out", ref.string(), "--threads", "1"}, ref.string() + ".log"), 0);

  const Child c = start({"run", sweep, "--out", out.string(), "--threads", "1"}, out.string() + ".log");
  bool first_done = false;
  for (int k = 0; k < 6000 && !first_done; ++k) {  // up to 60 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      first_done = read_json(out / "manifest.json")["points"][0]["status"] == "completed";
    } catch (const std::exception&) {
    }
  }
  ASSERT_TRUE(first_done) << "the first point never completed";
  ::kill(c.pid, SIGKILL);
  wait_for(c);
  const json killed = read_json(out / "manifest.json");
  ASSERT_NE(killed["points"][1]["status"], "completed") << "the sweep ended before it was killed; no resume to test";
  EXPECT_FALSE(fs::exists(out / "tables.h5"));
  const FileId before = file_id(out / "points/0000/summary.json");

  std::string err;
  ASSERT_EQ(run_upscale({"run", sweep, "--out", out.string(), "--threads", "1"}, out.string() + ".resume.log", &err), 0) << err;
  const FileId after = file_id(out / "points/0000/summary.json");
  EXPECT_EQ(before.inode, after.inode) << "the finished point was run again";
  EXPECT_EQ(before.mtime.tv_sec, after.mtime.tv_sec);
  EXPECT_EQ(before.mtime.tv_nsec, after.mtime.tv_nsec);
  const json m = read_json(out / "manifest.json");
  EXPECT_EQ(m["points"][1]["status"], "completed");
  EXPECT_EQ(m["resumed"].size(), 1u);
  for (const char* t : {"uniaxial_strain", "uniaxial_strain_unloading"}) expect_same_table(ref, out, t);

  // Another sweep into the same directory is refused without --overwrite.
  const fs::path other = fresh_dir("other.toml");
  std::ofstream(other) << "[sweep]\nscene = \"" << (kData / "oedometer_tiny.toml").string() << "\"\n[axes]\n\"test.unload_to\" = [\"4 MPa\"]\n";
  EXPECT_EQ(run_upscale({"run", other.string(), "--out", out.string()}, out.string() + ".other.log", &err), 2);
  EXPECT_NE(err.find("another sweep"), std::string::npos) << err;
  fs::remove_all(ref.parent_path());
}

// An edited sweep: a value inserted before the one already run moves the finished point to index
// 1 (the same files, not run again) and runs only the new one; the tables are those of a fresh
// sweep of the edited file.  A finished point caught between its moves (points/.moving/<hash>) is
// found there.  A sweep that would drop a finished point is refused.
TEST(Sweep, AnEditedSweepKeepsItsFinishedPointsUnderTheirNewIndex) {
  const fs::path base = fresh_dir("edited");
  fs::create_directories(base);
  auto sweep_file = [&](const std::string& name, const std::string& values) {
    const fs::path f = base / name;
    std::ofstream(f) << "[sweep]\nname = \"edited\"\nscene = \"" << (kData / "oedometer_tiny.toml").string()
                     << "\"\n[set]\n\"output.frames\" = 1\n[axes]\n\"test.unload_to\" = [" << values << "]\n";
    return f.string();
  };
  const std::string one = sweep_file("one.toml", "\"5 MPa\""), two = sweep_file("two.toml", "\"2 MPa\", \"5 MPa\""),
                    other = sweep_file("other.toml", "\"2 MPa\"");
  const fs::path out = base / "out", ref = base / "ref", caught = base / "caught";
  std::string err;
  ASSERT_EQ(run_upscale({"run", one, "--out", out.string(), "--threads", "1"}, base / "one.log", &err), 0) << err;
  const FileId before = file_id(out / "points/0000/summary.json");
  ASSERT_EQ(run_upscale({"run", two, "--out", out.string(), "--threads", "1"}, base / "two.log", &err), 0) << err;
  const FileId after = file_id(out / "points/0001/summary.json");
  EXPECT_EQ(before.inode, after.inode) << "the finished point was run again";
  EXPECT_EQ(before.mtime.tv_nsec, after.mtime.tv_nsec);
  const json m = read_json(out / "manifest.json");
  ASSERT_EQ(m["extended"].size(), 1u);
  EXPECT_EQ(m["extended"][0]["kept"], 1);
  EXPECT_EQ(m["points"][0]["status"], "completed");
  EXPECT_EQ(m["points"][1]["values"]["test.unload_to"], "5 MPa");
  EXPECT_FALSE(fs::exists(out / "points" / ".moving"));
  ASSERT_EQ(run_upscale({"run", two, "--out", ref.string(), "--threads", "1"}, base / "ref.log", &err), 0) << err;
  for (const char* t : {"uniaxial_strain_test.unload_to_2_MPa", "uniaxial_strain_test.unload_to_5_MPa"}) expect_same_table(ref, out, t);

  // killed between the moves: the finished point waits in points/.moving/<hash>
  ASSERT_EQ(run_upscale({"run", one, "--out", caught.string(), "--threads", "1"}, base / "caught.log", &err), 0) << err;
  const std::string hash = read_json(caught / "manifest.json")["points"][0]["scene_sha256"];
  fs::create_directories(caught / "points" / ".moving");
  fs::rename(caught / "points/0000", caught / "points/.moving" / hash);
  const FileId waiting = file_id(caught / "points/.moving" / hash / "summary.json");
  ASSERT_EQ(run_upscale({"run", two, "--out", caught.string(), "--threads", "1"}, base / "caught2.log", &err), 0) << err;
  EXPECT_EQ(file_id(caught / "points/0001/summary.json").inode, waiting.inode);
  EXPECT_EQ(read_json(caught / "manifest.json")["extended"][0]["kept"], 1);

  // dropping the 5 MPa point would lose it
  EXPECT_EQ(run_upscale({"run", other, "--out", out.string()}, base / "other.log", &err), 2);
  EXPECT_NE(err.find("1 of its completed points are not points of this sweep"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(out / "points/0001/summary.json"));
  fs::remove_all(base.parent_path());
}

// Bad sweep files: exit 2, the message names the file, the line and the key, and --out is not created.
// mpirun -n 2: rank 0 and rank 1 each run one of the two replicates; the tables are those of the
// serial sweep, column for column and attribute for attribute (but the creation date).
TEST(Sweep, TwoMpiRanksGiveTheSerialTables) {
#ifndef PORELAB_MPIEXEC
  GTEST_SKIP() << "this build has no MPI (CMake found no MPI C library): upscale run over MPI ranks is not built";
#else
  const fs::path serial = fresh_dir("serial"), ranks = fresh_dir("mpi");
  const std::string sweep = (kData / "oedometer_replicates.toml").string();
  ASSERT_EQ(run_upscale({"run", sweep, "--out", serial.string(), "--threads", "1"}, serial.string() + ".log"), 0);
  // as root OpenMPI wants to be told; two ranks on however many cores the machine has
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string cmd = std::string(PORELAB_MPIEXEC) + " -n 2 --oversubscribe " + UPSCALE_EXE + " run " + sweep + " --out " +
                          ranks.string() + " --threads 1 > " + ranks.string() + ".log 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << slurp(ranks.string() + ".log");
  const json m = read_json(ranks / "manifest.json");
  std::set<int> ran_on;
  for (const auto& p : m["points"]) {
    EXPECT_EQ(p["status"], "completed");
    ran_on.insert(p["rank"].get<int>());
  }
  EXPECT_EQ(ran_on, (std::set<int>{0, 1})) << "each rank runs one of the two points";
  expect_same_table(serial, ranks, "uniaxial_strain");
  expect_same_table(serial, ranks, "uniaxial_strain_unloading");
#endif
}

TEST(Sweep, BadSweepFilesExitTwoNamingFileLineAndKey) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  const std::string scene = (kData / "oedometer_tiny.toml").string();
  const std::string triaxial = (kData.parent_path() / "plot" / "triaxial_small.toml").string();
  struct Case {
    std::string name, body, line, key, why;
  };
  const std::vector<Case> cases = {
      {"unknown_key", "[sweep]\nscene = \"" + scene + "\"\ncolour = \"red\"\n", ":3:", "colour", "unknown key"},
      {"wrong_unit", "[sweep]\nscene = \"" + scene + "\"\n[axes]\n\"test.max_stress\" = [\"10 MPa\", \"12 m\"]\n", ":4:", "test.max_stress",
       "dimension m"},
      {"empty_axis", "[sweep]\nscene = \"" + scene + "\"\n[axes]\n\"test.max_stress\" = []\n", ":4:", "test.max_stress", "empty"},
      {"missing_scene", "[sweep]\nscene = \"no_such_scene.toml\"\n", ":2:", "scene", "cannot open"},
      {"table_kind", "[sweep]\nscene = \"" + scene + "\"\ntables = [\"triaxial_strength\"]\n", ":3:", "tables", "needs a base test of kind 'triaxial'"},
      {"duplicate_values", "[sweep]\nscene = \"" + scene + "\"\n[axes]\n\"test.max_stress\" = [\"10 MPa\", 1e7]\n", ":4:", "test.max_stress",
       "same point"},
      {"non_monotone", "[sweep]\nscene = \"" + scene + "\"\n[axes]\n\"test.max_stress\" = [\"10 MPa\", \"20 MPa\", \"15 MPa\"]\n", ":4:",
       "test.max_stress", "strictly increasing or strictly decreasing"},
      {"unknown_scene_key", "[sweep]\nscene = \"" + scene + "\"\n[axes]\n\"nosuch.key\" = [1]\n", ":4:", "nosuch.key", "no [nosuch] section"},
      {"weakening_without_dissolution", "[sweep]\nscene = \"" + triaxial + "\"\ntables = [\"dissolution_weakening\"]\n[axes]\n\"test.confining_stress\" = [\"1 MPa\", \"2 MPa\"]\n",
       ":3:", "tables", "needs an [axes] entry on \"bonds.lambda\""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path file = dir / (c.name + ".toml"), out = dir / ("out_" + c.name);
    std::ofstream(file) << c.body;
    std::string err;
    EXPECT_EQ(run_upscale({"run", file.string(), "--out", out.string()}, dir / c.name, &err), 2) << err;
    EXPECT_NE(err.find("upscale: error: " + file.string() + c.line), std::string::npos) << err;
    EXPECT_NE(err.find(c.key), std::string::npos) << err;
    EXPECT_NE(err.find(c.why), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out)) << "a bad sweep created its output directory";
  }
  fs::remove_all(dir.parent_path());
}

// A point whose consolidation cannot equilibrate in 400 steps fails: exit 3 naming it, and the
// other point's table is built; with one replicate its rows are that run's summary values exactly.
TEST(Sweep, FailedPointExitsThreeAndTheTableComesFromTheRest) {
  const fs::path out = fresh_dir("failed");
  std::string err;
  ASSERT_EQ(run_upscale({"run", (kData / "oedometer_fails.toml").string(), "--out", out.string(), "--threads", "1"}, out.string() + ".log", &err),
            3)
      << err;
  EXPECT_NE(err.find("point 0001"), std::string::npos) << err;
  EXPECT_NE(err.find("did not reach equilibrium"), std::string::npos) << err;
  const json m = read_json(out / "manifest.json");
  EXPECT_EQ(m["points"][0]["status"], "completed");
  EXPECT_EQ(m["points"][1]["status"], "failed");
  EXPECT_NE(m["points"][1]["message"].get<std::string>().find("equilibrium"), std::string::npos);

  const std::string name = "uniaxial_strain_test.equilibrium_max_steps_100000";
  ASSERT_TRUE(fs::exists(out / (name + ".csv"))) << err;
  EXPECT_FALSE(fs::exists(out / "uniaxial_strain_test.equilibrium_max_steps_400.csv"));
  const upscale::TableData t = upscale::read_table(out / "tables.h5", name);
  const upscale::TableData csv = upscale::read_table(out / (name + ".csv"));
  EXPECT_EQ(csv.attributes.at("sweep_values"), "test.equilibrium_max_steps = 100000");
  EXPECT_EQ(csv.attributes.at("replicates"), "1");
  const json lp = read_json(out / "points/0000/summary.json")["test"]["load_points"];
  expect_rows_equal_load_points(t, lp);
  fs::remove_all(out.parent_path());
}

// The reservoir reads a sweep's table directly ([rock] table = DIR/tables.h5, table_name) and runs
// on it; a table of another kind, or a field whose stresses leave the table's axis, is refused
// before anything runs, the message naming the table.
TEST(Sweep, ReservoirRunsOnTheSweepTableAndRefusesAnotherKindOrRange) {
  const fs::path out = fresh_dir("reservoir");
  ASSERT_EQ(run_upscale({"run", (kData / "oedometer_replicates.toml").string(), "--out", (out / "sweep").string(), "--threads", "1"}, out.string() + "_sweep"), 0);
  auto field = [&](const std::string& table, const std::string& name, const std::string& effective) {
    return "title = \"on a sweep table\"\n[grid]\ngeometry = \"radial\"\ncells = 30\nwell_radius = \"0.1 m\"\nouter_radius = \"200 m\"\n"
           "thickness = \"10 m\"\n[fluid]\nviscosity = \"1 cP\"\ncompressibility = \"1.5e-9 1/Pa\"\ndensity = \"800 kg/m^3\"\n"
           "[rock]\ntable = \"" + table + "\"\n" + (name.empty() ? "" : "table_name = \"" + name + "\"\n") +
           "biot = 1.0\n[initial]\npressure = \"10 MPa\"\nvertical_effective_stress = \"" + effective + "\"\n"
           "[well]\ncontrol = \"rate\"\nrate = \"50 m^3/d\"\nbhp_limit = \"6 MPa\"\n[outer_boundary]\ntype = \"closed\"\n"
           "[schedule]\nend = \"1 yr\"\noutput_interval = \"1 month\"\n";
  };
  auto reservoir = [&](const std::string& text, const std::string& name, std::string& err) {
    const fs::path f = out / (name + ".toml");
    std::ofstream(f) << text;
    const std::string cmd = std::string(RESERVOIR_EXE) + " run " + f.string() + " --out " + (out / name).string() + " > " +
                            (out / (name + ".out")).string() + " 2> " + (out / (name + ".err")).string();
    const int status = std::system(cmd.c_str());
    err = slurp(out / (name + ".err"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const std::string h5 = (out / "sweep" / "tables.h5").string();
  std::string err;
  ASSERT_EQ(reservoir(field(h5, "uniaxial_strain", "5 MPa"), "ok", err), 0) << err;
  const json s = read_json(out / "ok" / "summary.json");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_GT(s["cumulative_m3"].get<double>(), 0.0);
  EXPECT_LT(s["final_k_over_k0_well"].get<double>(), 1.0);  // the table's permeability falls with stress

  // another kind: the table's CSV with its kind changed
  std::string csv = slurp(out / "sweep" / "uniaxial_strain.csv");
  csv.replace(csv.find("# kind = uniaxial_strain"), std::string("# kind = uniaxial_strain").size(), "# kind = triaxial_strength");
  std::ofstream(out / "other_kind.csv") << csv;
  EXPECT_EQ(reservoir(field((out / "other_kind.csv").string(), "", "5 MPa"), "kind", err), 2) << err;
  EXPECT_NE(err.find("kind 'triaxial_strength', expected uniaxial_strain"), std::string::npos) << err;
  EXPECT_NE(err.find("other_kind.csv"), std::string::npos) << err;

  // the initial effective stress outside the table's axis [0.5, 10] MPa
  EXPECT_EQ(reservoir(field(h5, "uniaxial_strain", "20 MPa"), "range", err), 2) << err;
  EXPECT_NE(err.find("tables.h5"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / "range" / "forecast.csv"));
  fs::remove_all(out.parent_path());
}

// `upscale export` writes a sweep table as a ROCKTAB include whose multipliers are 1 at the given
// initial effective stress; read back, it gives the table's porosity at each row's pressure.
TEST(Sweep, ExportWritesARocktabOfTheSweepTable) {
  const fs::path out = fresh_dir("export");
  ASSERT_EQ(run_upscale({"run", (kData / "oedometer_replicates.toml").string(), "--out", (out / "sweep").string(), "--threads", "1"}, out.string() + "_sweep"), 0);
  const fs::path rocktab = out / "rocktab.inc";
  std::string err;
  ASSERT_EQ(run_upscale({"export", (out / "sweep" / "tables.h5").string(), "--table", "uniaxial_strain", "--rocktab", rocktab.string(),
                         "--overburden", "15 MPa", "--biot", "1", "--initial-effective-stress", "5 MPa"},
                        out.string() + "_export", &err),
            0)
      << err;
  const upscale::TableData t = upscale::read_table(out / "sweep" / "tables.h5", "uniaxial_strain");
  const std::vector<double>& s = t.column("effective_stress_Pa");
  ASSERT_EQ(s[1], 5e6);  // the seated row, then 5 and 10 MPa
  const double phi_ref = t.column("porosity")[1], k_ref = t.column("permeability_m2")[1];
  const upscale::TableData back = upscale::read_rocktab(rocktab, 15e6, 1.0, phi_ref, k_ref);
  ASSERT_EQ(back.column("effective_stress_Pa").size(), s.size());
  for (size_t r = 0; r < s.size(); ++r) {
    EXPECT_NEAR(back.column("effective_stress_Pa")[r], s[r], 1e-3 * 1e5) << r;  // ROCKTAB pressures in bar, 10 digits
    EXPECT_NEAR(back.column("porosity")[r] / t.column("porosity")[r], 1.0, 1e-9) << r;
    EXPECT_NEAR(back.column("permeability_m2")[r] / t.column("permeability_m2")[r], 1.0, 1e-9) << r;
  }
  fs::remove_all(out.parent_path());
}

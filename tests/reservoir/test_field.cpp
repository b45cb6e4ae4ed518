// Field files and the forecast run (field.h, forecast.h): the Ewing Bank example reads as the
// seed states it (sigma_v = 26 MPa + 50 MPa); bad input is an error naming file, line, key and
// constraint; a run writes every output with units in its column names; a failing run still
// leaves valid CSV/HDF5 and a summary saying what failed; the stress-transfer example flags the
// threshold crossing.
#include <gtest/gtest.h>

#include "scratch.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "closed_form_table.h"
#include "field.h"
#include "forecast.h"
#include "porelab/h5.h"
#include "table_io.h"

using namespace reservoir;

namespace {
const std::string fields = std::string(PORELAB_DATA_DIR) + "/fields/";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  return k == std::string::npos ? s : s.replace(k, from.size(), to);
}
std::string error_of(const std::string& text) {
  try {
    load_field_text(text, fields + "test.toml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}
std::filesystem::path scratch(const std::string& name) {
  const auto d = porelab_test::scratch_dir(name);
  std::filesystem::remove_all(d);  // run_forecast creates it
  return d;
}
}  // namespace

TEST(Field, EwingBankExampleReads) {
  const Field f = load_field(fields + "ewing_bank.toml");
  ASSERT_TRUE(f.depletion);
  EXPECT_DOUBLE_EQ(f.depletion->vertical_stress_Pa, 76e6);
  EXPECT_DOUBLE_EQ(f.depletion->rock.initial_effective_stress(), 26e6);
  EXPECT_NEAR(f.depletion->well.rate_m3_per_s, 2000.0 / 86400, 1e-15);
  EXPECT_EQ(f.output_times().size(), 360u);
  // the DEM table of the chapter-6 oedometer sweep, three packings
  ASSERT_TRUE(f.rock_table->attributes.count("provenance"));
  EXPECT_NE(f.rock_table->attributes.at("provenance").find("porescale sweep"), std::string::npos) << f.rock_table->attributes.at("provenance");
  EXPECT_NE(f.rock_table->attributes.at("provenance").find("3 replicates"), std::string::npos);
  EXPECT_TRUE(f.subsidence);
}

TEST(Field, ErrorsNameFileLineKeyAndConstraint) {
  // the field on the closed-form table (80 MPa of axis)
  const std::string good = replace(read(fields + "ewing_bank.toml"),
                                   "table = \"../tables/uniaxial_strain_agglomerates/tables.h5\"\ntable_name = \"uniaxial_strain\"",
                                   "table = \"../tables/ewing_bank_closed_form.csv\"");
  const std::string cells_line = std::to_string(1 + std::count(good.begin(), good.begin() + static_cast<long>(good.find("cells = 200")), '\n'));
  std::string e = error_of(replace(good, "viscosity = \"1 cP\"", "viscosty = \"1 cP\""));
  EXPECT_NE(e.find("test.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("missing required key 'viscosity'"), std::string::npos) << e;
  e = error_of(replace(good, "viscosity = \"1 cP\"", "viscosity = \"1 cP\"\nviscosty = 2"));
  EXPECT_NE(e.find("unknown key 'viscosty'"), std::string::npos) << e;
  e = error_of(replace(good, "viscosity = \"1 cP\"", "viscosity = \"1 MPa\""));
  EXPECT_NE(e.find("[fluid] key 'viscosity'"), std::string::npos) << e;
  EXPECT_NE(e.find("Pa s"), std::string::npos) << e;
  e = error_of(replace(good, "cells = 200", "cells = 1"));
  EXPECT_NE(e.find("test.toml:" + cells_line + ":"), std::string::npos) << e;  // the line of the key
  EXPECT_NE(e.find("must be in [2, 1000000]"), std::string::npos) << e;
  e = error_of(replace(good, "bhp_limit = \"25 MPa\"", "bhp_limit = \"-5 MPa\""));
  EXPECT_NE(e.find("bhp_limit"), std::string::npos) << e;
  e = error_of(replace(good, "bhp_limit = \"25 MPa\"", "bhp_limit = \"1 MPa\""));  // sigma' = 75 MPa: inside the table
  EXPECT_EQ(e, "no error");
  e = error_of(replace(good, "vertical_effective_stress = \"26 MPa\"", "vertical_effective_stress = \"26 MPa\"\nvertical_stress = \"76 MPa\""));
  EXPECT_NE(e.find("exactly one of"), std::string::npos) << e;
  e = error_of(replace(good, "table = \"../tables/ewing_bank_closed_form.csv\"", "table = \"missing.csv\""));
  EXPECT_NE(e.find("[rock] key 'table'"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  // The table stops at 80 MPa: a 50 MPa initial effective stress and a BHP limit of 10 MPa need 116 MPa.
  e = error_of(replace(good, "vertical_effective_stress = \"26 MPa\"", "vertical_effective_stress = \"76 MPa\""));
  EXPECT_NE(e.find("outside the rock table's range"), std::string::npos) << e;
}

TEST(Forecast, WritesEveryOutputWithUnits) {
  std::string text = read(fields + "ewing_bank.toml");
  text = replace(replace(text, "cells = 200", "cells = 30"), "end = \"30 yr\"", "end = \"2 yr\"");
  const Field f = load_field_text(text, fields + "short.toml");
  const auto dir = scratch("ok");
  const nlohmann::json s = run_forecast(f, dir, true);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_LT(s["mass_balance_relative_error"].get<double>(), 1e-8);
  for (const char* name : {"forecast.csv", "profiles.csv", "forecast.h5", "summary.json", "rocktab.inc"})
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
  EXPECT_FALSE(std::filesystem::exists(dir / "forecast.svg"));  // figures come from `porelab plot`
  std::ifstream csv(dir / "forecast.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* col : {"time_s", "rate_m3_per_s", "bhp_Pa", "cumulative_kg", "compaction_mean_m", "subsidence_m", "k_over_k0_well_1"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 25);  // t = 0 and 24 months
  const auto h5 = porelab::h5::File::open(dir / "forecast.h5");
  EXPECT_EQ(h5.group("series").dataset("bhp_Pa").string_attribute("unit"), "Pa");
  std::vector<hsize_t> dims;
  for (const char* q : {"pressure_Pa", "max_effective_stress_Pa", "unloading_branch", "compaction_m"}) {
    h5.group("profiles").read<double>(q, &dims);
    EXPECT_EQ(dims, (std::vector<hsize_t>{25, 30})) << q;  // every cell at every output
  }
  // profiles.csv at the field's profile_interval (1 yr): t = 0, 1 and 2 yr, every cell
  std::ifstream prof(dir / "profiles.csv");
  std::getline(prof, header);
  std::set<std::string> times;
  rows = 0;
  for (std::string line; std::getline(prof, line); ++rows) times.insert(line.substr(0, line.find(',')));
  EXPECT_EQ(rows, 3 * 30);
  EXPECT_EQ(times, (std::set<std::string>{"0", "31557600", "63115200"}));
  // the interval must be a whole number of outputs
  EXPECT_THROW(load_field_text(replace(text, "profile_interval = \"1 yr\"", "profile_interval = \"45 d\""), fields + "bad.toml"),
               porelab::Error);
  std::filesystem::remove_all(dir);
}

TEST(Forecast, FailingRunLeavesValidOutputAndSaysWhy) {
  std::string text = read(fields + "ewing_bank.toml");
  text = replace(replace(text, "cells = 200", "cells = 20"), "rtol = 1e-6", "rtol = 1e-6\nmax_steps = 3");
  const Field f = load_field_text(text, fields + "failing.toml");
  const auto dir = scratch("fail");
  EXPECT_THROW(run_forecast(f, dir, true), SolverError);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("CV_TOO_MUCH_WORK"), std::string::npos) << s["error"];
  EXPECT_GT(s["cvode"]["steps"].get<long>(), 0);
  const auto h5 = porelab::h5::File::open(dir / "forecast.h5");
  EXPECT_GE(h5.group("series").read<double>("time_s").size(), 1u);  // at least the initial state
  std::filesystem::remove_all(dir);
}

TEST(Forecast, StressTransferExampleFlagsReactivation) {
  const Field f = load_field(fields + "decatur_stress_transfer.toml");
  const auto dir = scratch("stress");
  const nlohmann::json s = run_forecast(f, dir, true);
  const auto& st = s["stress_transfer"];
  EXPECT_LT(st["force_relative_change"].get<double>(), 1e-14);
  EXPECT_TRUE(st["reactivation_flagged"].get<bool>());
  EXPECT_TRUE(st["layers"]["bedrock"]["threshold_crossed"].get<bool>());
  EXPECT_FALSE(st["layers"]["reservoir"]["threshold_crossed"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(dir / "stress_transfer.csv"));
  std::filesystem::remove_all(dir);
}

TEST(Field, RockFromRocktabInclude) {
  // The Ewing Bank table exported as ROCKTAB, then read back as the field's rock.
  const Field original = load_field(fields + "ewing_bank.toml");
  const auto dir = scratch("rocktab");
  std::filesystem::create_directories(dir);
  const upscale::TableData& t = *original.rock_table;
  upscale::write_rocktab(t, 76e6, 1.0, 26e6, dir / "ewing.inc");
  const double phi_ref = t.column("porosity")[0] / t.column("pv_multiplier")[0];
  const double k_ref = t.column("permeability_m2")[0] / t.column("trans_multiplier")[0];
  const std::string text = replace(read(fields + "ewing_bank.toml"), "table = \"../tables/uniaxial_strain_agglomerates/tables.h5\"\ntable_name = \"uniaxial_strain\"",
                                   "rocktab = \"" + (dir / "ewing.inc").string() + "\"\nporosity = " + std::to_string(phi_ref) +
                                       "\npermeability = \"" + std::to_string(k_ref / 9.869233e-16) + " mD\"");
  const Field f = load_field_text(text, fields + "rocktab.toml");
  EXPECT_NEAR(f.depletion->rock.initial_porosity(), original.depletion->rock.initial_porosity(), 1e-6);
  EXPECT_NEAR(f.depletion->rock.initial_permeability(), original.depletion->rock.initial_permeability(),
              1e-5 * original.depletion->rock.initial_permeability());
  std::filesystem::remove_all(dir);
}

TEST(Field, StressTransferFromTwoTableFiles) {
  // youngs_Pa from a dissolution_weakening file, sigma_xx_over_initial from a stressed_dissolution
  // file (docs/tables.md): the same column state as the inline table of the Decatur example.
  const auto dir = scratch("two_tables");
  std::filesystem::create_directories(dir);
  {
    std::ofstream a(dir / "weak.csv");
    a << "# kind = dissolution_weakening\nlambda,youngs_Pa\n0.4,8e9\n0.5,11e9\n0.6,14e9\n0.7,17e9\n0.8,20e9\n";
    std::ofstream b(dir / "stressed.csv");
    b << "# kind = stressed_dissolution\nlambda,sigma_xx_over_initial\n0.4,0.55\n0.5,0.68\n0.6,0.80\n0.7,0.90\n0.8,1.0\n";
  }
  const std::string inline_text = read(fields + "decatur_stress_transfer.toml");
  const auto a = inline_text.find("[stress_transfer.weakening]"), b = inline_text.find("[[stress_transfer.layers]]");
  std::string files_text = inline_text.substr(0, a) + inline_text.substr(b);
  files_text = replace(files_text, "threshold = \"0.1 MPa\"", "threshold = \"0.1 MPa\"\ntable = \"" + (dir / "weak.csv").string() +
                                                                  "\"\nstress_table = \"" + (dir / "stressed.csv").string() + "\"");
  const Field f1 = load_field(fields + "decatur_stress_transfer.toml"), f2 = load_field_text(files_text, fields + "two.toml");
  const auto& c1 = *f1.stress_transfer;
  const auto& c2 = *f2.stress_transfer;
  const ColumnState s1 = StressTransfer(c1.layers, c1.table, 0.8, 0.6).at(0.45);
  const ColumnState s2 = StressTransfer(c2.layers, c2.table, 0.8, 0.6).at(0.45);
  for (size_t j = 0; j < s1.sigma_h_Pa.size(); ++j) EXPECT_DOUBLE_EQ(s1.sigma_h_Pa[j], s2.sigma_h_Pa[j]) << j;
  // the two-axis dissolution_weakening table of `upscale run` (lambda x sigma3_Pa): the rows at the
  // confinement table_sigma3 give the same state; without it the field says which key is missing
  {
    std::ofstream a(dir / "weak2.csv");
    a << "# kind = dissolution_weakening\n# axes = lambda,sigma3_Pa\nlambda,sigma3_Pa,youngs_Pa\n";
    for (const auto& [lambda, e] : std::vector<std::pair<double, double>>{{0.4, 8e9}, {0.5, 11e9}, {0.6, 14e9}, {0.7, 17e9}, {0.8, 20e9}})
      a << lambda << ",1e6," << e << "\n" << lambda << ",5e6," << 1.2 * e << "\n";
  }
  const std::string two_axis = replace(files_text, (dir / "weak.csv").string(), (dir / "weak2.csv").string());
  const Field f3 = load_field_text(replace(two_axis, "threshold = \"0.1 MPa\"", "threshold = \"0.1 MPa\"\ntable_sigma3 = \"1 MPa\""),
                                   fields + "three.toml");
  const ColumnState s3 = StressTransfer(f3.stress_transfer->layers, f3.stress_transfer->table, 0.8, 0.6).at(0.45);
  for (size_t j = 0; j < s1.sigma_h_Pa.size(); ++j) EXPECT_DOUBLE_EQ(s1.sigma_h_Pa[j], s3.sigma_h_Pa[j]) << j;
  const std::string e = error_of(two_axis);
  EXPECT_NE(e.find("table_sigma3"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

// A table whose axis starts exactly at the initial effective stress (a ROCKTAB that ends at the
// initial pressure): `check` accepts it, and the run completes although CVODE's trial states step a
// rounding error below the first node (the ends' tolerance, upscale/table.h).
TEST(Forecast, RunsOnATableThatStartsAtTheInitialState) {
  upscale::TableData t = upscale::ewing_bank_closed_form_table();
  const std::vector<double> s = t.columns["effective_stress_Pa"];
  upscale::TableData cut = t;
  for (auto& [name, column] : cut.columns) {
    std::vector<double> kept;
    // the row at exactly 26 MPa, linear between the 25 and 27.5 MPa rows, then the rows above
    for (size_t r = 0; r + 1 < s.size(); ++r)
      if (s[r] == 25e6) kept.push_back(name == "effective_stress_Pa" ? 26e6 : column[r] + 0.4 * (column[r + 1] - column[r]));
    for (size_t r = 0; r < s.size(); ++r)
      if (s[r] > 26e6) kept.push_back(column[r]);
    column = kept;
  }
  const auto dir = scratch("edge");
  std::filesystem::create_directories(dir);
  upscale::write_table_csv(cut, dir / "edge.csv");
  const std::string text = replace(read(fields + "opm_linear_1d.toml"), "table = \"../tables/ewing_bank_closed_form.csv\"",
                                   "table = \"" + (dir / "edge.csv").string() + "\"");
  const Field f = load_field_text(text, fields + "edge.toml");
  EXPECT_EQ(f.depletion->rock.min_stress(), 26e6);
  const nlohmann::json r = run_forecast(f, dir / "out", true);
  EXPECT_EQ(r["status"], "ok");
  EXPECT_GT(r["cumulative_m3"].get<double>(), 4e5);
}

// Produce, shut in, inject: a schedule of three periods.  During the shut-in the well is closed
// and the pressure evens out; the injection (rate < 0) switches to its 55 MPa maximum BHP; mass
// balances to rounding throughout.
TEST(Forecast, ProduceShutInInjectSchedule) {
  std::string text = read(fields + "opm_linear_1d.toml");
  text = replace(text, "control = \"rate\"\nrate = \"200 m^3/d\"\nbhp_limit = \"30 MPa\"\n", "");
  text = replace(text, "[outer_boundary]",
                 "[[well.period]]\nend = \"2 yr\"\ncontrol = \"rate\"\nrate = \"200 m^3/d\"\nbhp_limit = \"30 MPa\"\n"
                 "[[well.period]]\nend = \"3 yr\"\ncontrol = \"shut\"\n"
                 "[[well.period]]\ncontrol = \"rate\"\nrate = \"-400 m^3/d\"\nbhp_max = \"55 MPa\"\n\n[outer_boundary]");
  text = replace(text, "end = \"10 yr\"", "end = \"6 yr\"");
  // The rock table has no unloading branch, and the schedule unloads: the field must say how.
  try {
    load_field_text(text, fields + "schedule.toml");
    ADD_FAILURE() << "a schedule that unloads on a rock without an unloading branch was accepted";
  } catch (const porelab::Error& e) {
    EXPECT_NE(std::string(e.what()).find("[rock] key 'unloading'"), std::string::npos) << e.what();
  }
  const std::string memory = replace(text, "biot = 1.0\n", "biot = 1.0\nunloading = \"elastic\"\nunloading_modulus = \"2 GPa\"\n");
  text = replace(text, "biot = 1.0\n", "biot = 1.0\nunloading = \"reversible\"\n");
  const Field f = load_field_text(text, fields + "schedule.toml");
  ASSERT_EQ(f.depletion->well.schedule.size(), 3u);
  const auto dir = scratch("schedule");
  const nlohmann::json r = run_forecast(f, dir, true);
  // The same schedule on an elastic unloading branch: identical while every cell loads, then the
  // compaction does not come back; each cell's is e_L(s_max) - (s_max - s)/M by hand.
  const Field fm = load_field_text(memory, fields + "schedule_memory.toml");
  const auto dir_m = scratch("schedule_memory");
  const nlohmann::json rm = run_forecast(fm, dir_m, true);
  ASSERT_EQ(rm["status"], "ok");
  EXPECT_LT(rm["mass_balance_relative_error"].get<double>(), 1e-8);
  EXPECT_GT(rm["final_compaction_mean_m"].get<double>(), r["final_compaction_mean_m"].get<double>() + 0.05);
  EXPECT_LT(r["final_compaction_mean_m"].get<double>(), 0.0);  // reversible: it swells back past the start
  {
    std::ifstream prof(dir_m / "profiles.csv");
    std::string head, row;
    std::getline(prof, head);
    const Rock& rock = fm.depletion->rock;
    const double m = 2e9, h = fm.depletion->grid.thickness;
    int checked = 0, unloaded = 0;
    while (std::getline(prof, row)) {
      std::stringstream ss(row);
      std::vector<double> v;
      for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
      // time_s, cell_1, position_m, pressure_Pa, effective_stress_Pa, max_effective_stress_Pa, unloading_branch_1,
      // porosity_1, k_over_k0_1, compaction_m
      const double s = v[4], smax = v[5];
      const bool unloading = v[6] == 1;
      if (!unloading) {
        ASSERT_GE(smax, s);
      }
      const double e = unloading ? rock.compaction_strain(smax) - (smax - s) / m : rock.compaction_strain(s);
      EXPECT_NEAR(v[9], h * e, 1e-9 * h) << row;
      unloaded += unloading && s < smax - 1e5;
      ++checked;
    }
    EXPECT_GT(unloaded, 100);
    EXPECT_GT(checked, 7000);
  }
  ASSERT_EQ(r["status"], "ok");
  EXPECT_LT(r["mass_balance_relative_error"].get<double>(), 1e-8);
  // rows every month: 1.5 yr producing, 2.5 yr shut, 5 yr injecting on the pressure limit
  std::ifstream in(dir / "forecast.csv");
  std::string header, line;
  std::getline(in, header);
  auto column = [&](const std::string& name) {
    std::stringstream h(header);
    std::string c;
    for (int k = 0; std::getline(h, c, ','); ++k)
      if (c == name) return k;
    ADD_FAILURE() << name;
    return -1;
  };
  const int t_col = column("time_yr"), q_col = column("rate_m3_per_s"), bhp_col = column("bhp_Pa"), pw_col = column("well_cell_pressure_Pa"),
            pm_col = column("mean_pressure_Pa");
  std::map<int, std::vector<double>> at;  // by month
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c.empty() || c == "nan" ? NAN : std::stod(c));
    at[static_cast<int>(std::lround(v[static_cast<size_t>(t_col)] * 12))] = v;
  }
  const double day = 86400;
  EXPECT_NEAR(at[18][static_cast<size_t>(q_col)] * day, 200, 1e-9);
  EXPECT_EQ(at[30][static_cast<size_t>(q_col)], 0.0);
  // shut in: the well cell's pressure has come back to within 1% of the mean
  EXPECT_NEAR(at[35][static_cast<size_t>(pw_col)] / at[35][static_cast<size_t>(pm_col)], 1.0, 0.01);
  EXPECT_GT(at[35][static_cast<size_t>(pw_col)], at[24][static_cast<size_t>(pw_col)]);
  // injecting: rate < 0, on the 55 MPa limit by the end, the mean pressure above the initial
  EXPECT_LT(at[72][static_cast<size_t>(q_col)], 0.0);
  EXPECT_NEAR(at[72][static_cast<size_t>(bhp_col)], 55e6, 1.0);
  EXPECT_GT(at[72][static_cast<size_t>(pm_col)], at[36][static_cast<size_t>(pm_col)]);
  ASSERT_FALSE(r["pressure_limit_switches_s"].empty());
  EXPECT_GT(r["pressure_limit_switches_s"].back().get<double>(), 3 * 365.25 * day);
}

// data/fields/ewing_bank_schedule.toml: produce, shut in, inject on the DEM table with its
// unloading branch, against the same schedule reversible.  Identical while every cell loads (to 15
// years); then the crushing stays: at 30 years the memory run keeps most of its compaction and
// permeability loss, the reversible one gives them back.
TEST(Forecast, EwingBankScheduleKeepsItsCompaction) {
  const std::string text = read(fields + "ewing_bank_schedule.toml");
  const Field memory = load_field_text(text, fields + "ewing_bank_schedule.toml");
  ASSERT_EQ(memory.depletion->rock.unloading(), Rock::Unloading::table);
  const Field reversible = load_field_text(replace(text, "biot = 1.0\n", "biot = 1.0\nunloading = \"reversible\"\n"),
                                           fields + "ewing_bank_schedule.toml");
  const auto dm = scratch("ews_memory"), dr = scratch("ews_reversible");
  const nlohmann::json m = run_forecast(memory, dm, true);
  const nlohmann::json r = run_forecast(reversible, dr, true);
  for (const auto* s : {&m, &r}) {
    ASSERT_EQ((*s)["status"], "ok");
    EXPECT_LT((*s)["mass_balance_relative_error"].get<double>(), 1e-8);
  }
  auto at = [](const std::filesystem::path& dir, int month, const std::string& name) {
    std::ifstream in(dir / "forecast.csv");
    std::string header, line;
    std::getline(in, header);
    std::stringstream h(header);
    int col = -1;
    std::string c;
    for (int k = 0; std::getline(h, c, ','); ++k)
      if (c == name) col = k;
    for (int row = 0; std::getline(in, line); ++row)
      if (row == month) {
        std::stringstream ss(line);
        for (int k = 0; std::getline(ss, c, ','); ++k)
          if (k == col) return std::stod(c);
      }
    ADD_FAILURE() << name << " at month " << month;
    return std::nan("");
  };
  EXPECT_NEAR(at(dm, 15 * 12, "compaction_mean_m"), at(dr, 15 * 12, "compaction_mean_m"), 1e-4);
  EXPECT_GT(at(dm, 360, "compaction_mean_m"), 1.0);
  EXPECT_LT(at(dr, 360, "compaction_mean_m"), 0.4);
  EXPECT_LT(at(dm, 360, "k_over_k0_well_1"), 0.7);
  EXPECT_GT(at(dr, 360, "k_over_k0_well_1"), 0.9);
}

// data/fields/decatur_co2_injection.toml: injection with transport, exposure-driven dissolution and
// the coupled column.  Fluid and tracer balance to 1e-8; the front where the injected volume fills
// the pore space (plug flow, r_f = sqrt(V / (pi phi h) + r_w^2)) within 5%; lambda at the well near its
// final 0.4; the column's total force conserved; dCFS from each cause apart and together.
TEST(Forecast, DecaturCo2InjectionCoupled) {
  const Field f = load_field(fields + "decatur_co2_injection.toml");
  ASSERT_TRUE(f.dissolution && f.stress_transfer && f.stress_transfer->coupled);
  const nlohmann::json s = run_forecast(f, scratch("decatur_co2"), true);
  ASSERT_EQ(s["status"], "ok");
  EXPECT_LT(s["mass_balance_relative_error"].get<double>(), 1e-8);
  EXPECT_LT(s["tracer_balance_relative_error"].get<double>(), 1e-8);
  const double v = -s["cumulative_m3"].get<double>();  // volume at the reference density
  const double plug = std::sqrt(v / (std::acos(-1.0) * 0.2 * 150) + 0.01);
  EXPECT_NEAR(s["final_front_position_m"].get<double>() / plug, 1.0, 0.05);
  EXPECT_LT(s["final_lambda_well"].get<double>(), 0.45);
  const auto& st = s["stress_transfer"];
  EXPECT_LT(st["force_relative_change"].get<double>(), 1e-12);
  for (const char* layer : {"caprock", "reservoir", "basement"}) {
    const auto& l = st["layers"][layer];
    for (const char* k : {"max_dcfs_Pa", "max_dcfs_pressure_Pa", "max_dcfs_dissolution_Pa"}) EXPECT_TRUE(l.contains(k)) << layer << k;
  }
  // dissolution sheds the reservoir's load onto the stiffer basement
  EXPECT_GT(st["layers"]["basement"]["max_dcfs_dissolution_Pa"].get<double>(), 1e6);
}

// Every example field in data/fields/ runs and balances its fluid (and, with transport, its
// injected brine) to 1e-8 relative.
TEST(Forecast, EveryExampleBalancesMass) {
  int with_depletion = 0;
  for (const auto& entry : std::filesystem::directory_iterator(fields)) {
    if (entry.path().extension() != ".toml") continue;
    const Field f = load_field(entry.path().string());
    const nlohmann::json s = run_forecast(f, scratch("every_example"), true, /*overwrite=*/true);
    ASSERT_EQ(s["status"], "ok") << entry.path();
    if (!f.depletion) continue;
    ++with_depletion;
    EXPECT_LT(s["mass_balance_relative_error"].get<double>(), 1e-8) << entry.path();
    if (f.depletion->transport) {
      EXPECT_LT(s["tracer_balance_relative_error"].get<double>(), 1e-8) << entry.path();
    }
  }
  EXPECT_GE(with_depletion, 5);
}

// Bonds from scenes (scene/scene_bonds.h), their outputs and checkpoints, and the cement bookkeeping
// (bond/cement.h).
//
// 1. Cementation at start of a simple-cubic lattice with 1% gaps: exactly the 3 n^2 (n-1)
//    nearest-neighbour pairs are bonded (diagonals at 41% gap are not); bonds per particle
//    2 x bonds / particles; a [[bonds.set]] region (layer) gets its own modulus.
// 2. Bad input names file, line, key and constraint (lambda out of (0, 1], unknown key).
// 3. Checkpoint round trip (LAMMPS restart style): a bonded block crushed by a wall, run
//    1200 steps, checkpointed, restored into a fresh simulation from the same scene and run 1200
//    more gives the same state, bonds and break records bit for bit as 2400 steps straight.
// 4. Seed Eq. 4.3 against a value computed by hand: lambda = 0.8, N_c/N_p = 23178/7928 (the
//    seed's triaxial sample): sqrt(1 - 0.64) = 0.6; numerator 1.92 - 1.152 - 0.064 = 0.704;
//    denominator 6 (4/3 + 2.923562/6) = 10.923562; V_c = 0.704 / 10.923562 x 2.923562 = 0.188417;
//    porosity 39% without cement -> 1 - 0.61 / 0.811583 = 0.248382 with (the seed: 24%).  Tolerance 1e-6.
// 5. Removal: exactly round(V_diss N) of the candidates, the same set for the same seed and
//    another for another seed; through a scene, the removed grains' bonds are gone and the summary
//    counts them.
// 6. A lambda schedule lowers lambda of the bonds in its region linearly in time (checked at
//    the midpoint, 1e-12) and the summary reports the dissolved cement volume.
// 7. run_scene writes the break records to run.h5 (bond_breaks, same count as summary.json and the
//    series' cumulative columns) and the intact bonds per frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bond/bond_model.h"
#include "bond/cement.h"
#include "bond/dissolution.h"
#include "io/checkpoint.h"
#include "core/types.h"
#include "porelab/h5.h"
#include "run/runner.h"
#include "scene/scene.h"
#include "scratch.h"

using namespace porescale;

namespace {

// n^3 simple-cubic grains of R = 0.1 mm with 2 um gaps, bonded at start.
std::string lattice_scene(const std::string& bonds_extra, int n = 6, const std::string& extra = "") {
  const double spacing = 0.202e-3, top = spacing * (n - 1);
  std::ostringstream s;
  s << "[run]\nsteps = 100\nseed = 4\n\n[contact]\nlaw = \"linear\"\n\n"
    << "[[material]]\nname = \"sand\"\ndensity = \"2650 kg/m^3\"\nyoungs = \"4 GPa\"\n\n"
    << "[particles]\nsource = \"lattice\"\nlattice = \"simple_cubic\"\nradius = \"0.1 mm\"\nspacing = \"0.202 mm\"\n"
    << "min = [\"-0.1 mm\", \"-0.1 mm\", \"-0.1 mm\"]\nmax = [" << top + 0.1e-3 << ", " << top + 0.1e-3 << ", " << top + 0.1e-3 << "]\n\n"
    << extra << "[bonds]\nwhen = \"start\"\ngap = \"5 um\"\nyoungs = \"4 GPa\"\nlambda = 0.8\ntensile_strength = \"20 MPa\"\n"
    << "shear_strength = \"80 MPa\"\n" << bonds_extra;
  return s.str();
}

std::string error_of(const std::string& text) {
  Simulation sim;
  try {
    load_scene_text(text, "cement.toml", sim);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(BondScene, CementsNearestNeighboursAtStart) {
  const int n = 6;
  Simulation sim;
  load_scene_text(lattice_scene("[[bonds.set]]\nname = \"top\"\nyoungs = \"8 GPa\"\nregion = {axis = \"z\", from = \"0.9 mm\", to = \"2 mm\"}\n", n),
                  "cement.toml", sim);
  ASSERT_NE(sim.bond_model(), nullptr);
  const BondModel& b = *sim.bond_model();
  EXPECT_EQ(b.size(), static_cast<size_t>(3 * n * n * (n - 1)));
  EXPECT_DOUBLE_EQ(b.bonds_per_particle(sim.particles().size()), 2.0 * 3 * n * n * (n - 1) / (n * n * n));
  size_t top = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    const double z = 0.5 * (sim.particles().position[b.i()[k]].z() + sim.particles().position[b.j()[k]].z());
    EXPECT_EQ(b.values()[k].youngs, z >= 0.9e-3 ? 8e9 : 4e9);
    EXPECT_DOUBLE_EQ(b.values()[k].lambda, 0.8);
    top += z >= 0.9e-3;
  }
  EXPECT_GT(top, 0u);
  std::printf("cemented %zu bonds on %zu grains (%.3f per grain), %zu in the top layer set\n", b.size(), sim.particles().size(),
              b.bonds_per_particle(sim.particles().size()), top);
}

TEST(BondScene, MomentContributionReachesEveryBondAndItsSet) {
  // moment_contribution sets both factors; a set overrides one of them
  Simulation sim;
  load_scene_text(lattice_scene("moment_contribution = 0.2\n[[bonds.set]]\nname = \"top\"\nbending_contribution = 0.0\n"
                                "region = {axis = \"z\", from = \"0.9 mm\", to = \"2 mm\"}\n"),
                  "cement.toml", sim);
  const BondModel& b = *sim.bond_model();
  size_t top = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    const double z = 0.5 * (sim.particles().position[b.i()[k]].z() + sim.particles().position[b.j()[k]].z());
    const double beta_b = z >= 0.9e-3 ? 0.0 : 0.2, beta_t = 0.2;
    top += z >= 0.9e-3;
    const BondConstants& c = b.constants()[k];
    EXPECT_EQ(b.values()[k].bending_contribution, beta_b);
    EXPECT_EQ(b.values()[k].twist_contribution, beta_t);
    EXPECT_NEAR(c.bending_stress, beta_b * c.radius / c.inertia, 1e-12 * c.radius / c.inertia);
    EXPECT_NEAR(c.twist_stress, beta_t * c.radius / (2 * c.inertia), 1e-12 * c.radius / c.inertia);
    EXPECT_EQ(c.k_b, 4e9 * c.inertia / b.length()[k]);  // stiffness unaffected
  }
  EXPECT_GT(top, 0u);
}

TEST(BondScene, BadInputNamesFileLineKey) {
  const std::string lambda = error_of(lattice_scene("").replace(lattice_scene("").find("lambda = 0.8"), 12, "lambda = 1.5"));
  EXPECT_NE(lambda.find("cement.toml"), std::string::npos) << lambda;
  EXPECT_NE(lambda.find("lambda"), std::string::npos) << lambda;
  EXPECT_NE(lambda.find("(0, 1]"), std::string::npos) << lambda;
  EXPECT_NE(lambda.find(":"), std::string::npos) << lambda;
  const std::string unknown = error_of(lattice_scene("youngs_modulus = \"3 GPa\"\n"));
  EXPECT_NE(unknown.find("youngs_modulus"), std::string::npos) << unknown;
  const std::string unit = error_of(lattice_scene("damping = \"3 m\"\n"));
  EXPECT_NE(unit.find("damping"), std::string::npos) << unit;
  const std::string beta = error_of(lattice_scene("moment_contribution = 1.5\n"));
  EXPECT_NE(beta.find("moment_contribution"), std::string::npos) << beta;
  EXPECT_NE(beta.find("[0, 1]"), std::string::npos) << beta;
  const std::string beta_t = error_of(lattice_scene("twist_contribution = -0.1\n"));
  EXPECT_NE(beta_t.find("twist_contribution"), std::string::npos) << beta_t;
  const std::string missing = error_of(lattice_scene("").replace(lattice_scene("").find("tensile_strength"), 28, ""));
  EXPECT_NE(missing.find("tensile_strength"), std::string::npos) << missing;
  std::printf("lambda: %s\nunknown: %s\n", lambda.c_str(), unknown.c_str());
}

namespace {

const char* kCrush =
    "[[wall]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0, 0, \"-0.1 mm\"]\nnormal = [0, 0, 1]\n\n"
    "[[wall]]\nname = \"lid\"\ntype = \"plane\"\npoint = [0, 0, \"1.11 mm\"]\nnormal = [0, 0, -1]\nvelocity = [\"3 m/s\", 0, \"-1 m/s\"]\n\n";
const char* kWeakBonds = "damping = 0.1\nstrength_scatter = \"weibull\"\nweibull_modulus = 3\n";

std::string weak_crush_scene() {
  std::string s = lattice_scene(kWeakBonds, 6, kCrush);
  s.replace(s.find("tensile_strength = \"20 MPa\""), 27, "tensile_strength = \"2 MPa\"");
  s.replace(s.find("shear_strength = \"80 MPa\""), 25, "shear_strength = \"4 MPa\"");
  return s;
}

std::vector<double> state_of(const Simulation& sim) {
  std::vector<double> v;
  const ParticleStore& P = sim.particles();
  std::vector<size_t> by_id(P.size());
  for (size_t k = 0; k < P.size(); ++k) by_id[P.id[k]] = k;
  for (size_t k : by_id) {
    v.insert(v.end(), P.position[k].data(), P.position[k].data() + 3);
    v.insert(v.end(), P.velocity[k].data(), P.velocity[k].data() + 3);
    v.insert(v.end(), P.angular_velocity[k].data(), P.angular_velocity[k].data() + 3);
    v.insert(v.end(), P.orientation[k].coeffs().data(), P.orientation[k].coeffs().data() + 4);
  }
  for (const auto& b : sim.bond_model()->breaks()) v.insert(v.end(), {b.time, b.sigma, b.tau, double(b.id_i), double(b.id_j)});
  v.push_back(static_cast<double>(sim.bond_model()->size()));
  return v;
}

}  // namespace

TEST(BondScene, CheckpointRoundTripIsBitIdentical) {
  const std::string text = weak_crush_scene();
  Simulation straight;
  load_scene_text(text, "crush.toml", straight);
  straight.initialize();
  straight.run(2400);
  Simulation first;
  load_scene_text(text, "crush.toml", first);
  first.initialize();
  first.run(1200);
  const auto file = porelab_test::scratch_file("bond_checkpoint.h5");
  write_checkpoint(file, first);
  Simulation second;
  load_scene_text(text, "crush.toml", second);
  read_checkpoint(file, second);
  EXPECT_EQ(second.bond_model()->size(), first.bond_model()->size());
  second.run(1200);
  const auto a = state_of(straight), b = state_of(second);
  std::printf("crush: %zu bonds broke by step 1200, %zu by 2400 (%zu intact)\n", first.bond_model()->breaks().size(),
              straight.bond_model()->breaks().size(), straight.bond_model()->size());
  EXPECT_GT(first.bond_model()->breaks().size(), 0u) << "bonds must break before the checkpoint";
  EXPECT_GT(straight.bond_model()->breaks().size(), first.bond_model()->breaks().size()) << "and after it";
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) differ += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  EXPECT_EQ(differ, 0u);
}

TEST(Cement, Eq43MatchesHandComputedValue) {
  const double ratio = 23178.0 / 7928.0;
  const double vc = cement_volume_fraction(0.8, ratio);
  const double hand = 0.704 / (6.0 * (4.0 / 3.0 + ratio / 6.0)) * ratio;
  std::printf("Eq. 4.3: V_c = %.6f (hand %.6f); porosity 0.39 -> %.6f with cement\n", vc, hand, porosity_with_cement(0.39, vc));
  EXPECT_NEAR(vc, hand, 1e-12);
  EXPECT_NEAR(vc, 0.188417, 1e-6);
  EXPECT_NEAR(porosity_with_cement(0.39, vc), 0.248382, 1e-6);
  EXPECT_DOUBLE_EQ(cement_volume_fraction(1e-9, ratio) + 1.0, 1.0);  // no cement without bond size
}

TEST(Cement, RemovesExactlyRoundedFractionSeeded) {
  std::vector<int64_t> ids(1000);
  for (size_t k = 0; k < ids.size(); ++k) ids[k] = static_cast<int64_t>((k * 7919) % 1000);  // shuffled storage
  std::vector<uint8_t> candidates(1000, 1);
  for (size_t k = 0; k < 1000; k += 3) candidates[k] = 0;  // 666 candidates
  auto count = [](const std::vector<uint8_t>& r) { return std::count(r.begin(), r.end(), 1); };
  const auto a = choose_removed(ids, candidates, 0.137, 42), b = choose_removed(ids, candidates, 0.137, 42),
             c = choose_removed(ids, candidates, 0.137, 43);
  EXPECT_EQ(count(a), std::lround(0.137 * 666));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (size_t k = 0; k < 1000; ++k) {
    if (a[k]) {
      EXPECT_TRUE(candidates[k]) << k;
    }
  }
}

TEST(Cement, SceneRemovalDeletesGrainsAndTheirBonds) {
  Simulation sim;
  load_scene_text(lattice_scene("remove_fraction = 0.1\nremove_region = {axis = \"z\", from = \"-1 mm\", to = \"0.5 mm\"}\n"), "cement.toml", sim);
  const BondModel& b = *sim.bond_model();
  // 6 x 6 lattice, layers z = 0, 0.202, 0.404 mm in the region: 108 candidates
  EXPECT_EQ(b.report.removed_particles, std::lround(0.1 * 108));
  EXPECT_EQ(sim.particles().size(), 216u - b.report.removed_particles);
  EXPECT_GT(b.report.removed_bonds, 0);
  EXPECT_EQ(static_cast<long>(b.size()) + b.report.removed_bonds, 3 * 36 * 5);
  std::set<int64_t> alive(sim.particles().id.begin(), sim.particles().id.end());
  for (size_t k = 0; k < b.size(); ++k) EXPECT_TRUE(alive.count(b.id_i()[k]) && alive.count(b.id_j()[k]));
  Simulation again;
  load_scene_text(lattice_scene("remove_fraction = 0.1\nremove_region = {axis = \"z\", from = \"-1 mm\", to = \"0.5 mm\"}\n"), "cement.toml", again);
  EXPECT_EQ(again.particles().id, sim.particles().id) << "same seed, same removed set";
}

TEST(Cement, LambdaScheduleDissolvesCement) {
  Simulation sim;
  load_scene_text(lattice_scene("[[bonds.lambda_schedule]]\ntimes = [\"0 s\", \"10 us\"]\nlambdas = [0.8, 0.4]\n"
                                "region = {axis = \"z\", from = \"-1 mm\", to = \"0.3 mm\"}\n"),
                  "cement.toml", sim);
  sim.initialize();
  while (sim.time() < 5e-6) sim.step();
  sim.step();  // the hook applies lambda(t) at the start of a step
  const double t = sim.time() - sim.dt();
  const BondModel& b = *sim.bond_model();
  size_t changed = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    const double z = 0.5 * (sim.particles().position[b.i()[k]].z() + sim.particles().position[b.j()[k]].z());
    const double expected = z <= 0.3e-3 ? 0.8 - 0.4 * t / 10e-6 : 0.8;
    EXPECT_NEAR(b.values()[k].lambda, expected, 1e-12);
    changed += z <= 0.3e-3;
  }
  EXPECT_GT(changed, 0u);
  EXPECT_LT(b.lambda_mean(), 0.8);
}

TEST(BondScene, RunWritesBreakRecords) {
  std::string text = weak_crush_scene();
  text.replace(text.find("steps = 100"), 11, "steps = 2000");
  Simulation sim;
  Scene scene = load_scene_text(text, "crush.toml", sim);
  RunOptions o;
  o.out = porelab_test::scratch_dir("bond_run");
  o.progress = false;
  o.install_signal_handlers = false;
  run_scene(scene, sim, o);
  nlohmann::json j;
  std::ifstream(o.out / "summary.json") >> j;
  const long broken = j["bonds"]["broken"];
  EXPECT_GT(broken, 0);
  EXPECT_EQ(broken, static_cast<long>(j["bonds"]["broken_tensile"]) + static_cast<long>(j["bonds"]["broken_shear"]) +
                        static_cast<long>(j["bonds"]["broken_both"]));
  EXPECT_GT(j["bonds"]["porosity_with_cement_1"].get<double>(), 0.0);
  EXPECT_GE(j["bonds"]["fragments"]["count"].get<long>(), 2) << "a crushed block is in pieces";
  EXPECT_LT(j["bonds"]["porosity_with_cement_1"].get<double>(), j["bonds"]["porosity_without_cement_1"].get<double>());
  const porelab::h5::File f = porelab::h5::File::open(o.out / "run.h5", porelab::h5::File::Mode::read);
  EXPECT_EQ(f.group("bond_breaks").read<double>("time").size(), static_cast<size_t>(broken));
  EXPECT_EQ(f.group("bond_breaks").dataset("sigma").string_attribute("unit"), "Pa");
  const auto tensile = f.group("series").read<double>("bonds_broken_tensile_1");
  EXPECT_EQ(static_cast<long>(tensile.back()), static_cast<long>(j["bonds"]["broken_tensile"]));
  const auto frames = f.group("frames").children();
  ASSERT_FALSE(frames.empty());
  EXPECT_TRUE(f.group("frames").group(frames.front()).exists("bonds"));
  const porelab::h5::Group last = f.group("frames").group(frames.back()).group("bonds");
  const auto label = last.read<int64_t>("fragment");
  EXPECT_EQ(label.size(), sim.particles().size());
  EXPECT_EQ(*std::max_element(label.begin(), label.end()) + 1, j["bonds"]["fragments"]["count"].get<long>());
  // the frame's fragment size distribution is the summary's (same final state)
  EXPECT_EQ(last.dataset("fragment_volume_percent_passing").string_attribute("unit"), "%");
  EXPECT_EQ(last.dataset("fragment_size_classes").string_attribute("unit"), "m");
  EXPECT_EQ(last.read<double>("fragment_size_classes"), j["bonds"]["fragments"]["size_classes_m"].get<std::vector<double>>());
  const auto passing = last.read<double>("fragment_volume_percent_passing");
  ASSERT_FALSE(passing.empty());
  EXPECT_EQ(passing.back(), 100.0);
  EXPECT_TRUE(std::is_sorted(passing.begin(), passing.end()));
  EXPECT_EQ(last.int_attribute("fragments"), j["bonds"]["fragments"]["count"].get<long>());
  EXPECT_EQ(static_cast<long>(f.group("series").read<double>("fragments_1").back()), j["bonds"]["fragments"]["count"].get<long>());
  std::printf("run: %ld bonds broke (%ld tensile), porosity %.3f without cement, %.3f with\n", broken,
              static_cast<long>(j["bonds"]["broken_tensile"]), j["bonds"]["porosity_without_cement_1"].get<double>(),
              j["bonds"]["porosity_with_cement_1"].get<double>());
}

// Particle groups and named particle-file columns, tested through scenes alone (TOML text and
// particle files written here, loaded with load_scene_text and run by stepping or by run_scene):
//
// 1. Oblique impacts in the sticking regime (the cases of test_oblique_impact.cpp, set up only
//    by a scene): linear law, e = 1, k_T/k_N = 2/7, so w_t t_c = pi and the tangential
//    restitution beta = 1 (Maw, Barber & Fawcett 1976; Walton 1993).  Rigid-body impact theory:
//      pair (equal spheres, relative tangential contact velocity u):
//        v_rel,t' = u - (1 + beta) (2/7) u = 3u/7,  R w_i' = R w_j' = (1 + beta) (5/14) u = 5u/7
//      sphere on a wall:  v_t' = 3u/7,  R w' = (1 + beta) (5/7) u = 10u/7
//    The pair gets its velocities from the particle file's velocity columns (header with units);
//    the wall case from a group's initial velocity.  Tolerance 2% (as test_oblique_impact), the
//    undamped normal rebound within 1%, and the pair conserves linear and angular momentum to
//    rounding (1e-12 of the initial momentum scale).
//    And the damped Hertz-Mindlin impacts of test_contact_friction.cpp (e = 0.5, mu = 0.5, 15 deg,
//    0.2 m/s, R = 1 mm, E = 1 GPa, nu = 0.3), set up the same two ways, against LIGGGHTS 3.8's rebound
//    on the identical impacts (tests/data/impact/liggghts_reference.csv, rows wall,15,0.5,0.5 and
//    pair,15,0.5,0.5): within 2% in spin and tangential velocity, 1% in the normal rebound.
// 2. A bonded cantilever: N = 20 BPM bonds (bond/bond_law.h) in a straight chain of 21 spheres
//    (R = 1 mm, centre spacing L = 2.2 mm, so no contacts), the first sphere clamped
//    (fixed = "xyzr"), a constant force P on the last (group force), Cundall local damping 0.7
//    to static equilibrium, gravity off.  A bond is a beam element: bending stiffness
//    k_b = E_b J_b / L with J_b = pi R_b^4 / 4 (Eq. 2.58), shear stiffness k_s = G_b A_b / L,
//    G_b = ratio E_b (Eq. 2.54), both acting at the joint in the middle of the gap.  Statics of
//    the chain: every bond carries the shear force P, so its shear spring opens by P / k_s, and
//    the moment at bond k's joint (k = 1..N, at (k - 1/2) L from the clamp) is
//    M_k = P (N - k + 1/2) L, which turns the bond by M_k / k_b.  Hence the exact discrete
//    deflection (theta_0 = 0):
//      theta_k = theta_{k-1} + M_k / k_b,   y_N = sum_k [(theta_{k-1} + theta_k) L / 2 + P / k_s].
//    The midpoint moment integrates the curvature of a linear M(x) exactly, so the node rotations
//    are the continuous beam's; the trapezoid sum of theta gives
//      y_N = P L_t^3 / (3 E I) - P L_t L^2 / (12 E I) + P L_t / (G A)     (L_t = N L, I = J_b),
//    i.e. Euler-Bernoulli plus the shear (Timoshenko) term and a (L/L_t)^2/4 = 0.06% lattice
//    term; with R_b = R, G = E the shear term is 3 R_b^2 E / (4 G L_t^2) = 0.04% of the bending
//    one.  Checked: the measured tip deflection (the tip group's displacement in summary.json)
//    within 3% of Euler-Bernoulli + shear, within 0.1% of the exact discrete chain, and the
//    clamp's force (the load it carries) equal to -P within 0.1% (200,000 steps of local damping
//    settle it to ~1e-5: measured 3.6144e-6 m against 3.61446e-6 m discrete, 3.61672e-6 m E-B + shear).  P gives y_N / L_t ~ 1e-4, so
//    the geometric nonlinearity of the bond law is far below the tolerance.
// 3. Clamps, prescribed velocities and per-particle loads: a free sphere under a group force F
//    has v = F t / m exactly (velocity Verlet with a constant force); a clamped component keeps
//    its coordinate bit for bit; a prescribed component moves at exactly the given velocity.
// 4. A scene with groups (clamp, partial clamp, prescribed velocity, force and torque) run straight
//    for N steps equals N1 steps + a restart for N - N1 (run_scene, --restart), bit for bit, and
//    the series carries the group columns.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include "scratch.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "engine/simulation.h"
#include "core/types.h"
#include "porelab/h5.h"
#include "run/runner.h"
#include "scene/scene.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

using porelab_test::scratch_dir;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

constexpr double kRadius = 1e-3, kNormalSpeed = 0.2, kTangentialSpeed = 0.01;

// Linear law, e = 1, k_T/k_N = 2/7 (beta = 1), dt = t_c / 100 (safety 0.01), as test_oblique_impact.
std::string impact_head(const std::string& particle_file) {
  return R"([run]
name = "oblique impact"
steps = 100000
safety = 0.01

[contact]
law = "linear"

[[material]]
name = "glass"
density = "2500 kg/m^3"
youngs = "100 MPa"
friction = 0.5
restitution = 1.0
stiffness_ratio = 0.2857142857142857

[particles]
source = "file"
file = ")" + particle_file + "\"\n";
}

// Steps until the contact that starts first has ended.
template <class Touching>
long step_through_contact(Simulation& sim, Touching touching) {
  bool touched = false;
  long contact_steps = 0;
  for (long s = 0; s < 100000; ++s) {
    sim.step();
    if (touching()) {
      touched = true;
      ++contact_steps;
    } else if (touched) {
      break;
    }
  }
  EXPECT_TRUE(touched);
  return contact_steps;
}

}  // namespace

TEST(SceneGroups, PairObliqueImpactFromFileVelocities) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("pair_impact");
  // velocities 0.5 (v_n, v_t) and -0.5 (v_n, v_t); positions in mm, radius in um, speeds in mm/s
  write_text(dir / "pair.csv",
             "# two glass spheres meeting obliquely\n"
             "x[mm], y[mm], z[mm], radius[um], vx[m/s], vy[mm/s], vz[m/s], group\n"
             "-1.0001, 0, 0, 1000, 0.1, 5, 0, left\n"
             "1.0001, 0, 0, 1000, -0.1, -5, 0, right\n");
  Simulation sim;
  const Scene scene = load_scene_text(impact_head("pair.csv"), (dir / "pair.toml").string(), sim);
  initialize_scene(scene, sim);
  const auto& P = sim.particles();
  ASSERT_EQ(P.size(), 2u);
  EXPECT_DOUBLE_EQ(P.radius[0], kRadius);
  EXPECT_DOUBLE_EQ(P.velocity[0].y(), 0.5 * kTangentialSpeed);
  const Vec3 momentum0 = sim.linear_momentum(), angular0 = sim.angular_momentum();
  const double scale = P.mass[0] * kNormalSpeed;
  const long steps = step_through_contact(sim, [&] { return sim.touching_pairs() > 0; });
  const long i = sim.index_of(0), j = sim.index_of(1);
  const Vec3 v_rel = P.velocity[i] - P.velocity[j];
  const double u = kTangentialSpeed;
  const double tangential = v_rel.y(), spin_i = -kRadius * P.angular_velocity[i].z(), spin_j = -kRadius * P.angular_velocity[j].z();
  std::printf("pair impact through a scene: %ld contact steps, v_rel,t' = %.6g (theory %.6g, error %.2e), R w' = %.6g, %.6g (theory %.6g, "
              "error %.2e), normal rebound %.6f\n",
              steps, tangential, 3 * u / 7, tangential / (3 * u / 7) - 1, spin_i, spin_j, 5 * u / 7, spin_i / (5 * u / 7) - 1,
              -v_rel.x() / kNormalSpeed);
  EXPECT_NEAR(tangential / (3 * u / 7), 1.0, 0.02);
  EXPECT_NEAR(spin_i / (5 * u / 7), 1.0, 0.02);
  EXPECT_NEAR(spin_j / (5 * u / 7), 1.0, 0.02);
  EXPECT_NEAR(-v_rel.x() / kNormalSpeed, 1.0, 0.01);
  EXPECT_LT((sim.linear_momentum() - momentum0).norm(), 1e-12 * scale);
  EXPECT_LT((sim.angular_momentum() - angular0).norm(), 1e-12 * scale * kRadius);
}

TEST(SceneGroups, WallObliqueImpactFromGroupVelocity) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("wall_impact");
  write_text(dir / "one.txt", "x y z radius\n0 0 1.0001e-3 1e-3\n");  // the plain 4-column form
  const std::string text = impact_head("one.txt") + R"(
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]

[[group]]
name = "ball"
all = true
velocity = ["10 mm/s", 0, "-0.2 m/s"]
)";
  Simulation sim;
  const Scene scene = load_scene_text(text, (dir / "wall.toml").string(), sim);
  initialize_scene(scene, sim);
  const Wall& wall = *sim.walls()[0];
  const long steps = step_through_contact(sim, [&] { return wall.contacts > 0; });
  const auto& P = sim.particles();
  const double u = kTangentialSpeed;
  const double tangential = P.velocity[0].x(), spin = kRadius * P.angular_velocity[0].y();
  std::printf("wall impact through a scene: %ld contact steps, v_t' = %.6g (theory %.6g, error %.2e), R w' = %.6g (theory %.6g, error %.2e), "
              "normal rebound %.6f\n",
              steps, tangential, 3 * u / 7, tangential / (3 * u / 7) - 1, spin, 10 * u / 7, spin / (10 * u / 7) - 1,
              P.velocity[0].z() / kNormalSpeed);
  EXPECT_NEAR(tangential / (3 * u / 7), 1.0, 0.02);
  EXPECT_NEAR(spin / (10 * u / 7), 1.0, 0.02);
  EXPECT_NEAR(P.velocity[0].z() / kNormalSpeed, 1.0, 0.01);
}

namespace {

// Hertz-Mindlin, e = 0.5, mu = 0.5, dt = 0.02 of the Rayleigh time (as test_contact_friction).
std::string damped_head(const std::string& particle_file) {
  return R"([run]
name = "damped oblique impact"
steps = 100000
safety = 0.02

[contact]
law = "hertz_mindlin"

[[material]]
name = "glass"
density = "2500 kg/m^3"
youngs = "1 GPa"
poisson = 0.3
friction = 0.5
restitution = 0.5

[particles]
source = "file"
file = ")" + particle_file + "\"\n";
}

}  // namespace

TEST(SceneGroups, DampedWallImpactMatchesLiggghts) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("damped_wall");
  write_text(dir / "one.txt", "x y z radius\n0 0 1.0001e-3 1e-3\n");
  const double th = 15.0 * M_PI / 180.0;
  const std::string text = damped_head("one.txt") + fmt::format(R"(
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]

[[group]]
name = "ball"
all = true
velocity = [{:.17g}, 0, {:.17g}]
)", 0.2 * std::sin(th), -0.2 * std::cos(th));
  Simulation sim;
  const Scene scene = load_scene_text(text, (dir / "wall.toml").string(), sim);
  initialize_scene(scene, sim);
  const Wall& wall = *sim.walls()[0];
  step_through_contact(sim, [&] { return wall.contacts > 0; });
  const auto& P = sim.particles();
  // LIGGGHTS 3.8: vx1 = 0.03744506773, vz1 = 0.09658948223, wy1 = 35.77652243 rad/s
  const double spin = kRadius * P.angular_velocity[0].y();
  std::printf("damped wall impact through a scene: R w' %.6g (LIGGGHTS %.6g), v_t' %.6g (%.6g), v_n' %.6g (%.6g)\n", spin,
              kRadius * 35.77652243, P.velocity[0].x(), 0.03744506773, P.velocity[0].z(), 0.09658948223);
  EXPECT_NEAR(spin / (kRadius * 35.77652243), 1.0, 0.02);
  EXPECT_NEAR(P.velocity[0].x() / 0.03744506773, 1.0, 0.02);
  EXPECT_NEAR(P.velocity[0].z() / 0.09658948223, 1.0, 0.01);
}

TEST(SceneGroups, DampedPairImpactMatchesLiggghts) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("damped_pair");
  const double th = 15.0 * M_PI / 180.0, vn = 0.1 * std::cos(th), vt = 0.1 * std::sin(th);
  write_text(dir / "pair.csv", fmt::format("x[mm], y[mm], z[mm], radius[mm], vx[m/s], vy[m/s], vz[m/s]\n"
                                           "-1.00005, 0, 0, 1, {:.17g}, {:.17g}, 0\n"
                                           "1.00005, 0, 0, 1, {:.17g}, {:.17g}, 0\n",
                                           vn, vt, -vn, -vt));
  Simulation sim;
  const Scene scene = load_scene_text(damped_head("pair.csv"), (dir / "pair.toml").string(), sim);
  initialize_scene(scene, sim);
  step_through_contact(sim, [&] { return sim.touching_pairs() > 0; });
  const auto& P = sim.particles();
  const long i = sim.index_of(0), j = sim.index_of(1);
  // LIGGGHTS 3.8: sphere 1 vx = -0.04828028833, vy = 0.01876781345, wz = -17.89886344 rad/s (sphere 2 opposite, same wz)
  const double spin_i = -kRadius * P.angular_velocity[i].z(), spin_j = -kRadius * P.angular_velocity[j].z();
  const Vec3 v_rel = P.velocity[i] - P.velocity[j];
  std::printf("damped pair impact through a scene: R w' %.6g, %.6g (LIGGGHTS %.6g), v_rel,t' %.6g (%.6g), v_rel,n' %.6g (%.6g)\n", spin_i,
              spin_j, kRadius * 17.89886344, v_rel.y(), 2 * 0.01876781345, -v_rel.x(), 2 * 0.04828028833);
  EXPECT_NEAR(spin_i / (kRadius * 17.89886344), 1.0, 0.02);
  EXPECT_NEAR(spin_j / (kRadius * 17.89886344), 1.0, 0.02);
  EXPECT_NEAR(v_rel.y() / (2 * 0.01876781345), 1.0, 0.02);
  EXPECT_NEAR(-v_rel.x() / (2 * 0.04828028833), 1.0, 0.01);
}

namespace {

constexpr int kBonds = 20;
constexpr double kSpacing = 2.2e-3, kBondYoungs = 1e9, kBondRatio = 1.0, kTipForce = 1e-4;

}  // namespace

TEST(SceneGroups, BondedCantileverMatchesEulerBernoulli) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("cantilever");
  // the example scene of data/ (its chain file: k * 2.2 mm along x, radius 1 mm, groups clamp / beam / tip)
  const std::string path = std::string(PORELAB_DATA_DIR) + "/scenes/cantilever_groups.toml";
  Simulation sim;
  Scene scene = load_scene(path, sim);
  RunOptions options;
  options.out = dir / "out";
  options.progress = false;
  options.install_signal_handlers = false;
  const RunResult res = run_scene(scene, sim, options);
  ASSERT_EQ(res.status, "completed");
  std::ifstream in(dir / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  ASSERT_TRUE(s.contains("groups"));
  const double deflection = -s["groups"]["tip"]["displacement_m"][1].get<double>();
  const double clamp_force = s["groups"]["clamp"]["force_N"][1].get<double>();
  EXPECT_EQ(s["bonds"]["intact"].get<long>(), kBonds);

  // the beam: BPM bond constants (bond/bond_law.h)
  const double rb = kRadius, area = std::numbers::pi * rb * rb, inertia = 0.25 * std::numbers::pi * rb * rb * rb * rb;
  const double k_b = kBondYoungs * inertia / kSpacing, k_s = kBondRatio * kBondYoungs * area / kSpacing;
  const double length = kBonds * kSpacing, EI = kBondYoungs * inertia, GA = kBondRatio * kBondYoungs * area;
  const double P = kTipForce;
  const double euler_bernoulli = P * length * length * length / (3 * EI), shear = P * length / GA;
  double theta = 0, discrete = 0;
  for (int k = 1; k <= kBonds; ++k) {
    const double next = theta + P * (kBonds - k + 0.5) * kSpacing / k_b;
    discrete += 0.5 * (theta + next) * kSpacing + P / k_s;
    theta = next;
  }
  std::printf("cantilever, %d bonds, P = %g N: tip deflection %.6e m; Euler-Bernoulli %.6e (+ shear %.3e) m, error %.3e; exact discrete "
              "chain %.6e m, error %.3e; clamp force %.6e N (expected %.6e)\n",
              kBonds, P, deflection, euler_bernoulli, shear, deflection / (euler_bernoulli + shear) - 1, discrete,
              deflection / discrete - 1, clamp_force, -P);
  EXPECT_NEAR(deflection / (euler_bernoulli + shear), 1.0, 0.03);
  EXPECT_NEAR(deflection / discrete, 1.0, 0.001);
  EXPECT_NEAR(clamp_force / -P, 1.0, 0.001);
  // the clamp held its particle exactly where it was
  const auto& Pst = sim.particles();
  const long c = sim.index_of(0);
  EXPECT_EQ(Pst.position[c], Vec3(0, 0, 0));
  EXPECT_EQ(Pst.orientation[c].coeffs(), Quat::Identity().coeffs());
}

TEST(SceneGroups, ClampsPrescribedVelocitiesAndLoads) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("dofs");
  // four spheres far apart (no contacts): a free one under a force, one clamped in z and in
  // rotation while a torque acts, one with a prescribed x velocity and a force, one fixed in the file
  write_text(dir / "four.csv",
             "x[mm],y[mm],z[mm],d[mm],fixed,wx[rad/s],wy[rad/s],wz[rad/s],group\n"
             "0,0,0,2,-,0,0,0,free\n"
             "10,0,0,2,-,0,0,0,slider\n"
             "20,0,0,2,-,0,0,0,driven\n"
             "30,0,0,2,xyzr,5,0,0,anchor\n");
  const std::string text = impact_head("four.csv") + R"(
[[group]]
name = "free"
file_group = "free"
force = ["1 mN", 0, "-2 mN"]

[[group]]
name = "slider"
ids = [1, 1]
fixed = "zr"
velocity = ["0.1 m/s", 0, 0]
force = [0, 0, "5 mN"]
torque = ["1 uN m", 0, 0]

[[group]]
name = "driven"
region = { type = "sphere", centre = ["20 mm", 0, 0], radius = "1.5 mm" }
prescribed_velocity = { x = "-0.05 m/s" }
force = ["7 mN", "1 mN", 0]
)";
  Simulation sim;
  const Scene scene = load_scene_text(text, (dir / "dofs.toml").string(), sim);
  initialize_scene(scene, sim);
  const auto& P = sim.particles();
  const double dt = sim.dt();
  const long steps = 500;
  sim.run(steps);
  const double t = sim.time();
  const long free = sim.index_of(0), slider = sim.index_of(1), driven = sim.index_of(2), anchor = sim.index_of(3);
  // constant force from rest: v = F t / m (rounding of 2 x 500 kicks only)
  EXPECT_NEAR(P.velocity[free].x(), 1e-3 * t / P.mass[free], 1e-10 * 1e-3 * t / P.mass[free]);
  EXPECT_NEAR(P.velocity[free].z(), -2e-3 * t / P.mass[free], 1e-10 * 2e-3 * t / P.mass[free]);
  EXPECT_EQ(P.position[slider].z(), 0.0);                          // clamped coordinate, bit for bit
  EXPECT_EQ(P.angular_velocity[slider], Vec3::Zero());             // clamped rotation despite the torque
  EXPECT_EQ(P.orientation[slider].coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(P.velocity[slider].x(), 0.1);                          // free x: no force along it
  EXPECT_NEAR(P.position[slider].x(), 10e-3 + 0.1 * t, 1e-14);
  EXPECT_EQ(P.velocity[driven].x(), -0.05);                        // prescribed, despite the 7 mN along x
  EXPECT_NEAR(P.position[driven].x(), 20e-3 - 0.05 * t, 1e-14);
  EXPECT_NEAR(P.velocity[driven].y(), 1e-3 * t / P.mass[driven], 1e-10 * 1e-3 * t / P.mass[driven]);  // y is free
  EXPECT_EQ(P.position[anchor], Vec3(30e-3, 0, 0));
  EXPECT_EQ(P.velocity[anchor], Vec3::Zero());
  EXPECT_EQ(P.angular_velocity[anchor], Vec3::Zero());  // the file gave 5 rad/s, but it is clamped in r
  EXPECT_EQ(sim.steps(), steps);
  EXPECT_GT(dt, 0.0);
  const auto modules = sim.modules();
  EXPECT_NE(std::find(modules.begin(), modules.end(), "groups"), modules.end());
}

namespace {

// 3 x 3 x 4 spheres settling on a floor: the bottom layer clamped, the top layer pushed down at a
// prescribed speed, one column pushed sideways by a force and twisted, one layer clamped in z only.
std::string restart_scene(long steps, int frames) {
  return R"([run]
name = "groups restart"
seed = 5
steps = )" + std::to_string(steps) + R"(
sort_interval = 2

[output]
frames = )" + std::to_string(frames) + R"(

[gravity]
acceleration = [0, 0, "-9.81 m/s^2"]

[damping]
local = 0.05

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
spacing = "2.0 mm"
jitter = "0.02 mm"
min = [0, 0, 0]
max = ["6 mm", "6 mm", "8 mm"]

[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]

[[group]]
name = "bottom"
region = { type = "box", min = [-1, -1, -1], max = [1, 1, "1.5 mm"] }
fixed = "xyzr"

[[group]]
name = "lid"
region = { type = "box", min = [-1, -1, "6.5 mm"], max = [1, 1, 1] }
prescribed_velocity = { z = "-0.01 m/s" }

[[group]]
name = "column"
region = { type = "cylinder", base = ["1 mm", "1 mm", "1.5 mm"], radius = "0.5 mm", height = "5 mm" }
force = ["2 mN", 0, 0]
torque = [0, 0, "1 uN m"]

[[group]]
name = "layer"
region = { type = "box", min = [-1, -1, "2.5 mm"], max = [1, 1, "3.5 mm"] }
fixed = "z"
)";
}

struct RunState {
  std::map<int64_t, std::vector<double>> by_id;
  std::vector<double> last_row;
  std::vector<std::string> columns;
};

RunState run_groups(const fs::path& dir, long steps, int frames, const fs::path& restart = {}, long extra = -1) {
  omp_set_num_threads(1);
  const std::string path = (dir / "groups.toml").string();
  write_text(path, restart_scene(steps, frames));
  Simulation sim;
  Scene scene = load_scene(path, sim);
  RunOptions o;
  o.out = dir / "out";
  o.progress = false;
  o.install_signal_handlers = false;
  o.restart = restart;
  o.extra_steps = extra;
  const RunResult r = run_scene(scene, sim, o);
  EXPECT_EQ(r.status, "completed");
  RunState s;
  const auto& P = sim.particles();
  for (size_t p = 0; p < P.size(); ++p) {
    std::vector<double>& v = s.by_id[P.id[p]];
    for (int c = 0; c < 3; ++c) v.insert(v.end(), {P.position[p][c], P.velocity[p][c], P.angular_velocity[p][c], P.force[p][c]});
  }
  const porelab::h5::File f = porelab::h5::File::open(dir / "out" / "run.h5");
  const porelab::h5::Group series = f.group("series");
  s.columns = series.children();
  for (const auto& c : s.columns) s.last_row.push_back(series.read<double>(c).back());
  return s;
}

}  // namespace

TEST(SceneGroups, RestartWithGroupsIsBitIdentical) {
  const fs::path a = scratch_dir("groups_straight"), b = scratch_dir("groups_first"), c = scratch_dir("groups_restarted");
  const RunState straight = run_groups(a, 1200, 2);
  run_groups(b, 500, 1);
  const RunState restarted = run_groups(c, 1200, 2, b / "out" / "run.h5", 700);
  ASSERT_EQ(straight.by_id.size(), 36u);
  ASSERT_EQ(straight.by_id.size(), restarted.by_id.size());
  long differing = 0;
  for (const auto& [id, v] : straight.by_id) differing += v != restarted.by_id.at(id);
  EXPECT_EQ(differing, 0) << "particles differ after a restart";
  ASSERT_EQ(straight.columns, restarted.columns);
  for (const char* col : {"group_bottom_force_z_N", "group_lid_displacement_z_m", "group_column_force_x_N", "group_layer_displacement_x_m"})
    EXPECT_NE(std::find(straight.columns.begin(), straight.columns.end(), col), straight.columns.end()) << col;
  for (size_t k = 0; k < straight.columns.size(); ++k) {
    EXPECT_EQ(straight.last_row[k], restarted.last_row[k]) << straight.columns[k];
  }
  // the lid moved down at exactly its prescribed speed: 1200 steps
  const auto lid = std::find(straight.columns.begin(), straight.columns.end(), "group_lid_displacement_z_m") - straight.columns.begin();
  const auto time = std::find(straight.columns.begin(), straight.columns.end(), "time_s") - straight.columns.begin();
  EXPECT_NEAR(straight.last_row[lid], -0.01 * straight.last_row[time], 1e-12);
}

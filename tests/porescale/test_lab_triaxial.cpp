// The registered triaxial test (lab/triaxial.h) on a small bonded cylinder (~400 spheres,
// D 0.6 mm x H 0.6 mm, diameters 50-100 um, Table 5.1 micro-parameters, sigma_3 = 0.69 MPa,
// 4 x 3 membrane segments of ~15 surface spheres each; axial strain rate 200 1/s, 10x the
// validation scenes', still quasi-static at this size):
//   - the consolidation ends within 1% of sigma_3 on every wall (its reported end criterion);
//   - during shear, up to the peak, the membrane's stress stays within 1% of sigma_3 at 95% of the
//     curve points (mean deviation below 0.5%), each segment's (mean over each curve interval)
//     within 15% (a segment carries ~15 contacts); crack bursts are brief dynamic excursions; past the peak the sample bulges: the
//     segments move out by different amounts (a flexible boundary, not a rigid cylinder);
//   - the analysis gives a peak, a post-peak drop, E and nu > 0 (their values are checked against
//     analytic ones on the FCC lattice, test_lab_lattice.cpp);
//   - same scene -> same summary; 1 and 2 threads -> the same curve, bit for bit; a restart from a
//     mid-shear checkpoint continues bit-identically;
//   - a UCS (sigma_3 = 0) runs without membrane; bad [test] keys are errors naming the key.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lab/triaxial.h"
#include "run/runner.h"
#include "scene/scene.h"
#include "scratch.h"

using namespace porescale;

namespace {

const char* kScene = R"(
[run]
name = "small triaxial"
seed = 7
threads = 1

[output]
frames = 2

[damping]
local = 0.7

[contact]
law = "linear"

[[material]]
name = "entrada"
density = "2650 kg/m^3"
youngs = "4 GPa"
friction = 0.5
stiffness_ratio = 1.0

[particles]
source = "random"
region = "cylinder"
base = [0, 0, 0]
radius = "0.3 mm"
height = "0.6 mm"
diameter_min = "50 um"
diameter_max = "100 um"
porosity = 0.42

[bonds]
when = "start"
gap_fraction = 0.05
youngs = "4 GPa"
stiffness_ratio = 1.0
lambda = 0.8
tensile_strength = "20 MPa"
shear_strength = "80 MPa"

[test]
kind = "triaxial"
confining_stress = "0.69 MPa"
membrane_segments = [4, 3]
axial_strain_rate = "200 1/s"
max_axial_strain = 0.02
end_drop = 0.3
)";

struct Outcome {
  nlohmann::json summary;
  std::vector<lab::TriaxialPoint> curve;
  std::vector<double> radii;
  long fused = 0;  // steps run as one parallel region
};

Outcome run(const std::string& text, const std::string& name, int threads = 1, const std::filesystem::path& restart = {}) {
  Simulation sim;
  Scene scene = load_scene_text(text, "small_triaxial.toml", sim);
  sim.settings().threads = threads;
  RunOptions o;
  o.out = porelab_test::scratch_dir(name);
  o.progress = false;
  o.install_signal_handlers = false;
  o.restart = restart;
  run_scene(scene, sim, o);
  Outcome out;
  std::ifstream in(o.out / "summary.json");
  out.summary = nlohmann::json::parse(in)["test"];
  const auto* t = dynamic_cast<const lab::TriaxialTest*>(scene.test.get());
  out.curve = t->curve();
  for (const auto& w : sim.walls())
    if (auto* c = dynamic_cast<const CylinderWall*>(w.get())) out.radii.push_back(c->radius());
  out.fused = sim.fused_steps();
  return out;
}

bool same_curve(const std::vector<lab::TriaxialPoint>& a, const std::vector<lab::TriaxialPoint>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (a[k].axial_strain != b[k].axial_strain || a[k].deviatoric != b[k].deviatoric || a[k].radial_strain != b[k].radial_strain ||
        a[k].tensile != b[k].tensile || a[k].step != b[k].step)
      return false;
  return true;
}

}  // namespace

TEST(LabTriaxial, HoldsConfinementBulgesAndAnalyses) {
  const Outcome r = run(kScene, "triax");
  const auto& s = r.summary;
  ASSERT_TRUE(s["complete"].get<bool>()) << s.dump(1);
  // consolidation end criterion
  const auto& consolidate = s["stages"][0];
  EXPECT_EQ(consolidate["name"], "consolidate");
  EXPECT_LT(consolidate["end"]["stress_deviation"].get<double>(), 0.01);
  // sigma_3 held up to the peak: mean and 95th percentile of the deviation over the curve points
  // (crack bursts are dynamic events the servo follows within a few hundred steps)
  const double peak_strain = s["strain_at_peak"];
  std::vector<double> dev, seg;
  for (const auto& q : r.curve) {
    if (q.axial_strain > peak_strain) break;
    if (q.step == r.curve.front().step) continue;
    dev.push_back(std::abs(q.sigma3 / 0.69e6 - 1.0));
    seg.push_back(q.segment_deviation);
  }
  std::sort(dev.begin(), dev.end());
  std::sort(seg.begin(), seg.end());
  double mean = 0.0;
  for (double d : dev) mean += d / static_cast<double>(dev.size());
  const double p95 = dev[static_cast<size_t>(0.95 * static_cast<double>(dev.size() - 1))];
  const double seg95 = seg[static_cast<size_t>(0.95 * static_cast<double>(seg.size() - 1))];
  std::printf("pre-peak sigma_3 deviation: mean %.3g%%, p95 %.3g%%, max %.3g%%; segments p95 %.3g%%; peak %.4g MPa at %.3g%%, E %.4g GPa, "
              "nu %.3g, BI_p %.3g, %zu curve points\n",
              100 * mean, 100 * p95, 100 * dev.back(), 100 * seg95, 1e-6 * s["peak_Pa"].get<double>(), 100 * peak_strain,
              1e-9 * s["youngs_Pa"].get<double>(), s["poisson"].get<double>(), s["BI_p"].get<double>(), r.curve.size());
  EXPECT_LT(mean, 0.005);
  EXPECT_LT(p95, 0.01);
  // the summary reports the same pre-peak statistics
  EXPECT_NEAR(s["sigma3_deviation_pre_peak"]["p95"].get<double>(), p95, 1e-12);
  EXPECT_NEAR(s["sigma3_deviation_pre_peak"]["mean"].get<double>(), mean, 1e-12);
  EXPECT_LT(seg95, 0.15);  // a segment carries ~15 contacts: one contact more or less is ~7%
  // analysis
  EXPECT_GT(s["peak_Pa"].get<double>(), 1e6);
  EXPECT_TRUE(s["post_peak"].get<bool>());
  EXPECT_GT(s["youngs_Pa"].get<double>(), 1e8);
  EXPECT_GT(s["poisson"].get<double>(), 0.0);
  EXPECT_LT(s["poisson"].get<double>(), 0.5);
  EXPECT_GT(s["cracks_at_end"]["tensile"].get<long>() + s["cracks_at_end"]["shear"].get<long>(), 0);
  // the membrane bulged, unevenly
  ASSERT_EQ(r.radii.size(), 12u);
  const double lo = *std::min_element(r.radii.begin(), r.radii.end()), hi = *std::max_element(r.radii.begin(), r.radii.end());
  std::printf("segment radii %.4g..%.4g um (nominal 300 um)\n", 1e6 * lo, 1e6 * hi);
  EXPECT_GT(hi - lo, 2e-6) << "segments should move independently";
  EXPECT_LT(r.curve.back().radial_strain, 0.0) << "the sample expands radially";
}

TEST(LabTriaxial, ReproducibleThreadIndependentAndRestartable) {
  std::string text = kScene;
  text = override_scene_text(text, "test.max_axial_strain", "0.003");
  const Outcome a = run(text, "a", 1), b = run(text, "b", 1), c = run(text, "c", 2);
  EXPECT_EQ(a.summary.dump(), b.summary.dump()) << "same scene, same summary";
  EXPECT_TRUE(same_curve(a.curve, c.curve)) << "1 and 2 threads differ";
  // the test's controls (servo targets, membrane spans) leave the steps fused
  EXPECT_EQ(a.fused, 0);
  EXPECT_GT(c.fused, c.curve.back().step / 2) << "a lab test's steps run as one parallel region";
  // a checkpoint mid-shear, then continue
  const std::string part = override_scene_text(text, "output.checkpoint_every", "1500");
  std::string stopped = override_scene_text(part, "run.steps", "4500");
  run(stopped, "first", 1);
  const Outcome d = run(part, "second", 1, porelab_test::scratch_root() / "first" / "run.h5");
  EXPECT_TRUE(same_curve(a.curve, d.curve)) << "restart differs";
}

// Loading `text` fails with an Error whose message holds every one of `words`.
static void expect_scene_error(const std::string& text, std::initializer_list<std::string> words) {
  Simulation sim;
  try {
    load_scene_text(text, "bad.toml", sim);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    for (const auto& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(LabTriaxial, UnconfinedAndErrors) {
  std::string text = override_scene_text(kScene, "test.confining_stress", "0");
  text = override_scene_text(text, "test.max_axial_strain", "0.003");
  const Outcome u = run(text, "ucs");
  EXPECT_TRUE(u.radii.empty()) << "a UCS has no membrane";
  EXPECT_GT(u.curve.back().deviatoric, 1e6);
  expect_scene_error(override_scene_text(kScene, "test.axial_strain_rate", "-1"), {"axial_strain_rate"});
  expect_scene_error(override_scene_text(kScene, "test.membrane_segment", "[3, 3]"), {"membrane_segment"});
}

// Lubricated cell by default; platen_material / lateral_material make the platens or the membrane
// rough (their own [[material]]), and a name that is no material is an error naming the key.
TEST(LabTriaxial, CellMaterials) {
  const auto friction_of = [](const Simulation& sim, const std::string& prefix) {
    double f = -1;
    for (const auto& w : sim.walls())
      if (w->name.rfind(prefix, 0) == 0) f = sim.materials()[w->material].friction;
    return f;
  };
  const std::string rough = "[[material]]\nname = \"rough\"\ndensity = \"2650 kg/m^3\"\nyoungs = \"4 GPa\"\nfriction = 0.5\n\n";
  std::string text = kScene;
  text.insert(text.find("[particles]"), rough);
  text = override_scene_text(text, "particles.material", "\"entrada\"");
  Simulation lubricated;
  load_scene_text(text, "cell.toml", lubricated);
  EXPECT_EQ(friction_of(lubricated, "platen_"), 0.0);
  EXPECT_EQ(friction_of(lubricated, "membrane_"), 0.0);
  Simulation platens;
  load_scene_text(override_scene_text(text, "test.platen_material", "\"rough\""), "cell.toml", platens);
  EXPECT_EQ(friction_of(platens, "platen_"), 0.5);
  EXPECT_EQ(friction_of(platens, "membrane_"), 0.0);
  Simulation membrane;
  load_scene_text(override_scene_text(text, "test.lateral_material", "\"rough\""), "cell.toml", membrane);
  EXPECT_EQ(friction_of(membrane, "platen_"), 0.0);
  EXPECT_EQ(friction_of(membrane, "membrane_"), 0.5);
  expect_scene_error(override_scene_text(text, "test.platen_material", "\"steel\""), {"platen_material", "no [[material]] of this name"});
}

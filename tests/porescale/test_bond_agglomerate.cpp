// Crushable-grain agglomerates and fragment analysis (pack/agglomerate.h, seed chapter 6, App. A).
//
// 1. HCP agglomerate of diameter D: elementary spheres of diameter D/4, 46 of them (the seed's
//    count, section 6.2), no two overlapping, every centre within D/2; cemented over touching
//    pairs it has 173 bonds (the seed's count; lattice offset in agglomerate.h), 4 GPa bonds E_b per Table 6.1.
// 2. Core-shell agglomerates r* = 1, 2, 4 against Table A.2 (18/30, 26/35, 60/81 subgrains/bonds):
//    exact; no overlaps, outer diameter D, core-shell bonds 11 / 25 / 59,
//    every unbonded pair more than 0.05 r apart (so the counts hold for gap tolerances up to 5% r).
// 3. Fragments over intact bonds of a hand-made graph of 10 particles: components {0,1,2,3},
//    {4,5}, {6}, {7,8,9} -> sizes 4, 2, 1, 3; D_a (Eq. 6.4) = 4 / (1/4^(1/3) + 1/2^(1/3) + 1 + 1/3^(1/3)) d,
//    tolerance 1e-12; after a bond breaks the fragment splits.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "bond/fragments.h"
#include "pack/agglomerate.h"
#include "io/bond_report.h"
#include "scene/scene.h"
#include "scratch.h"

using namespace porescale;

namespace {

struct Built {
  MaterialTable mats;
  ParticleStore p;
  BondModel bonds;
  explicit Built(const PackingSpec& spec) {
    Material m;
    m.name = "quartz";
    mats.add(m);
    add_to_store(spec, p, mats);
    BondValues v;
    v.youngs = 4e9;
    v.shear_modulus = 4e9;
    v.lambda = 0.5;
    v.tensile_strength = 100e6;
    v.shear_strength = 150e6;
    bonds.cement(p, 1e-3 * p.radius[p.size() - 1], [&](uint32_t, uint32_t) { return v; });
  }
  double worst_overlap() const {
    double worst = 0;
    for (size_t a = 0; a < p.size(); ++a)
      for (size_t b = a + 1; b < p.size(); ++b)
        worst = std::max(worst, (p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm()) / p.radius[b]);
    return worst;
  }
};

}  // namespace

TEST(Agglomerate, HcpHasTheSeedsSphereCount) {
  const double D = 200e-6;
  Built g(hcp_agglomerate(Vec3(1e-3, 0, 0), D, 0));
  std::printf("HCP agglomerate D = %.0f um: %zu spheres (seed 46), %zu bonds (seed 173)\n", D * 1e6, g.p.size(), g.bonds.size());
  EXPECT_EQ(g.p.size(), 46u);
  EXPECT_EQ(g.bonds.size(), 173u);
  EXPECT_LT(g.worst_overlap(), 1e-9);
  for (size_t k = 0; k < g.p.size(); ++k) {
    EXPECT_DOUBLE_EQ(g.p.radius[k], D / 8);
    EXPECT_LE((g.p.position[k] - Vec3(1e-3, 0, 0)).norm(), D / 2 * (1 + 1e-12));
  }
  EXPECT_EQ(fragments(g.p.size(), g.bonds).count(), 1u) << "one grain";
}

TEST(Agglomerate, CoreShellReproducesTableA2) {
  const double D = 300e-6;
  // Table A.2 of the seed: subgrains 18 / 26 / 60, bonds 30 / 35 / 81 for r* = 1 / 2 / 4.  r* = 1
  // cannot have 17 subgrains touching an equal core (kissing number 12): 11 touch it, 6 sit
  // outside them (pack/agglomerate.h).
  const double ratios[] = {1.0, 2.0, 4.0};
  const size_t table_subgrains[] = {18, 26, 60}, table_bonds[] = {30, 35, 81};
  const long built_core_bonds[] = {11, 25, 59};
  for (int row = 0; row < 3; ++row) {
    const double ratio = ratios[row];
    Built g(core_shell_agglomerate(Vec3::Zero(), D, ratio, 0));
    long core_bonds = 0;
    for (size_t b = 0; b < g.bonds.size(); ++b) core_bonds += g.bonds.i()[b] == 0 || g.bonds.j()[b] == 0;
    double extent = 0;
    for (size_t k = 0; k < g.p.size(); ++k) extent = std::max(extent, g.p.position[k].norm() + g.p.radius[k]);
    // the smallest gap of an unbonded pair, in shell radii: cementation with any gap_fraction
    // below it gives the same bonds
    const double r = g.p.radius[1];
    double unbonded_gap = INFINITY;
    std::set<std::pair<uint32_t, uint32_t>> bonded;
    for (size_t b = 0; b < g.bonds.size(); ++b) bonded.insert({std::min(g.bonds.i()[b], g.bonds.j()[b]), std::max(g.bonds.i()[b], g.bonds.j()[b])});
    for (uint32_t a = 0; a < g.p.size(); ++a)
      for (uint32_t b = a + 1; b < g.p.size(); ++b)
        if (!bonded.count({a, b}))
          unbonded_gap = std::min(unbonded_gap, ((g.p.position[a] - g.p.position[b]).norm() - g.p.radius[a] - g.p.radius[b]) / r);
    std::printf("core-shell r* = %.0f: %zu subgrains, %zu bonds (%ld to the core), smallest unbonded gap %.3f r (Table A.2: %zu, %zu)\n",
                ratio, g.p.size(), g.bonds.size(), core_bonds, unbonded_gap, table_subgrains[row], table_bonds[row]);
    EXPECT_EQ(g.p.size(), table_subgrains[row]);
    EXPECT_EQ(g.bonds.size(), table_bonds[row]);
    EXPECT_EQ(core_bonds, built_core_bonds[row]);
    EXPECT_GT(unbonded_gap, 0.05) << "counts independent of the gap tolerance up to 5% of r";
    EXPECT_LT(g.worst_overlap(), 1e-9);
    EXPECT_NEAR(extent, D / 2, 1e-12);
    EXPECT_NEAR(g.p.radius[0] / g.p.radius[1], ratio, 1e-12);
    EXPECT_EQ(fragments(g.p.size(), g.bonds).count(), 1u) << "one grain";
  }
  // any other r*: as many shell subgrains as a Fibonacci spiral keeps apart, all touching the core
  Built g(core_shell_agglomerate(Vec3::Zero(), D, 3.0, 0));
  long core_bonds = 0;
  for (size_t b = 0; b < g.bonds.size(); ++b) core_bonds += g.bonds.i()[b] == 0 || g.bonds.j()[b] == 0;
  EXPECT_EQ(core_bonds, static_cast<long>(g.p.size()) - 1);
  EXPECT_LT(g.worst_overlap(), 1e-9);
}

TEST(Agglomerate, FragmentsAndHarmonicMeanSize) {
  MaterialTable mats;
  Material m;
  m.name = "quartz";
  mats.add(m);
  ParticleStore p;
  for (int k = 0; k < 10; ++k) p.add(Vec3(2e-4 * k, 0, 0), 1e-4, 0, mats);
  BondModel bonds;
  BondValues v;
  v.youngs = v.shear_modulus = 1e9;
  v.tensile_strength = v.shear_strength = 1e6;
  v.lambda = 0.5;
  for (auto [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}, {4, 5}, {7, 8}, {8, 9}}) bonds.add(p, a, b, v);
  bonds.build_layout(p.size());
  const FragmentAnalysis f = fragments(p.size(), bonds);
  ASSERT_EQ(f.count(), 4u);
  EXPECT_EQ(f.size, (std::vector<long>{4, 2, 1, 3}));
  EXPECT_EQ(f.label[9], 3u);
  const double d = 2e-4;
  const double hand = 4.0 / (1 / std::cbrt(4.0) + 1 / std::cbrt(2.0) + 1.0 + 1 / std::cbrt(3.0)) * d;
  EXPECT_NEAR(harmonic_mean_size(f.size, d), hand, 1e-12 * hand);
  std::printf("fragments 4, 2, 1, 3: D_a = %.6e m (hand %.6e m)\n", harmonic_mean_size(f.size, d), hand);
  // pull the bond 1-2 apart: it breaks and {0,1,2,3} splits into {0,1} and {2,3}
  for (int k = 2; k < 4; ++k) p.position[k].x() += 1e-4;
  bonds.pass(p);
  EXPECT_EQ(bonds.commit_breaks(p, 0.0), 1u);
  EXPECT_EQ(fragments(p.size(), bonds).count(), 5u);
}

// 5. Fragment size distribution (seed Fig. 6.6) by hand: three agglomerates of 46 spheres of
//    diameter d, one broken into pieces of 20, 20, 5 and 1 spheres -> 6 fragments, size classes
//    d (1, 5, 20, 46)^(1/3), cumulative volume passing 100 (1, 6, 46, 138) / 138 %, and
//    D_a = 6 / (2 / 46^(1/3) + 2 / 20^(1/3) + 1 / 5^(1/3) + 1) d (Eq. 6.4); relative 1e-12.
//    With 2 classes at most: bounds d and 46^(1/3) d, passing 100 / 138 % and 100 %.
TEST(Agglomerate, FragmentSizeDistributionByHand) {
  MaterialTable mats;
  Material m;
  m.name = "quartz";
  mats.add(m);
  const double d = 50e-6;
  ParticleStore p;
  for (int k = 0; k < 138; ++k) p.add(Vec3(d * k, 0, 0), 0.5 * d, 0, mats);
  BondModel bonds;
  BondValues v;
  v.youngs = v.shear_modulus = 1e9;
  v.tensile_strength = v.shear_strength = 1e6;
  v.lambda = 0.5;
  int first = 0;
  for (int pieces : {46, 46, 20, 20, 5, 1}) {  // each piece a bonded chain
    for (int k = first; k + 1 < first + pieces; ++k) bonds.add(p, k, k + 1, v);
    first += pieces;
  }
  bonds.build_layout(p.size());
  const FragmentAnalysis f = fragments(p.size(), bonds);
  const FragmentDistribution psd = fragment_distribution(fragment_diameters(f, p));
  ASSERT_EQ(psd.count, 6u);
  const double counts[] = {1, 5, 20, 46}, passing[] = {1, 6, 46, 138};
  ASSERT_EQ(psd.size_m.size(), 4u);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(psd.size_m[c], d * std::cbrt(counts[c]), 1e-12 * d);
    EXPECT_NEAR(psd.volume_percent_passing[c], 100.0 * passing[c] / 138, 1e-10);
  }
  const double da = 6.0 / (2 / std::cbrt(46.0) + 2 / std::cbrt(20.0) + 1 / std::cbrt(5.0) + 1.0) * d;
  EXPECT_NEAR(psd.harmonic_mean_m, da, 1e-12 * da);
  std::printf("fragments 46, 46, 20, 20, 5, 1 of d = 50 um: passing %.4f / %.4f / %.4f / %.1f %%, D_a = %.6e m (hand %.6e m)\n",
              psd.volume_percent_passing[0], psd.volume_percent_passing[1], psd.volume_percent_passing[2], psd.volume_percent_passing[3],
              psd.harmonic_mean_m, da);
  const FragmentDistribution coarse = fragment_distribution(fragment_diameters(f, p), 2);
  ASSERT_EQ(coarse.size_m.size(), 2u);
  EXPECT_NEAR(coarse.size_m[0], d, 1e-12 * d);
  EXPECT_NEAR(coarse.size_m[1], d * std::cbrt(46.0), 1e-12 * d);
  EXPECT_NEAR(coarse.volume_percent_passing[0], 100.0 / 138, 1e-10);
  EXPECT_EQ(coarse.volume_percent_passing[1], 100.0);
  EXPECT_EQ(fragment_distribution({}).count, 0u);
  EXPECT_TRUE(fragment_distribution({}).size_m.empty());
}

// 4. A scene of three grains (D = 100, 250, 400 um) turned into HCP agglomerates: 3 x 46 spheres,
//    3 x 173 intra-grain bonds and no bond between grains (3 fragments), tau_c linear in the grain
//    diameter between the given points (190 MPa at 100 um, 120 MPa at 400 um -> 155 MPa at 250 um),
//    and soft_fraction = 1/3 softens exactly one whole grain (E_b x 0.5).
TEST(Agglomerate, SceneReplacesGrainsByAgglomerates) {
  const auto file = porelab_test::scratch_file("three_grains.txt");
  {
    std::ofstream f(file);
    f << "x y z radius\n0 0 0 50e-6\n1e-3 0 0 125e-6\n2e-3 0 0 200e-6\n";
  }
  const std::string text = "[run]\nsteps = 10\n\n[contact]\nlaw = \"linear\"\n\n[[material]]\nname = \"quartz\"\ndensity = \"2650 kg/m^3\"\n"
                           "youngs = \"4 GPa\"\n\n[particles]\nsource = \"file\"\nfile = \"" + file.string() + "\"\n\n"
                           "[bonds]\nagglomerate = \"hcp\"\ngap_fraction = 0.01\nyoungs = \"4 GPa\"\nlambda = 0.5\n"
                           "tensile_strength = \"100 MPa\"\nshear_strength = \"150 MPa\"\n"
                           "shear_strength_diameters = [\"100 um\", \"400 um\"]\nshear_strengths = [\"190 MPa\", \"120 MPa\"]\n"
                           "soft_fraction = 0.3333\nsoft_factor = 0.5\n";
  Simulation sim;
  load_scene_text(text, "grains.toml", sim);
  const BondModel& b = *sim.bond_model();
  EXPECT_EQ(sim.particles().size(), 3u * 46);
  EXPECT_EQ(b.size(), 3u * 173);
  const FragmentAnalysis f = fragments(sim.particles().size(), b);
  EXPECT_EQ(f.count(), 3u);
  std::map<uint32_t, std::set<double>> tau, youngs;
  for (size_t k = 0; k < b.size(); ++k) {
    tau[f.label[b.i()[k]]].insert(b.values()[k].shear_strength / (b.values()[k].youngs / 4e9));
    youngs[f.label[b.i()[k]]].insert(b.values()[k].youngs);
  }
  const double expected[] = {190e6, 155e6, 120e6};
  int soft = 0;
  for (uint32_t g = 0; g < 3; ++g) {
    ASSERT_EQ(tau[g].size(), 1u);
    EXPECT_NEAR(*tau[g].begin(), expected[g], 1e-6);
    ASSERT_EQ(youngs[g].size(), 1u) << "a grain is soft or not as a whole";
    soft += *youngs[g].begin() == 2e9;
  }
  EXPECT_EQ(soft, 1);
  // summary.json "fragments": one class per grain, D = 46^(1/3) D_grain / 4, passing by D^3
  const nlohmann::json summary = bond_summary(sim)["fragments"];
  const auto classes = summary["size_classes_m"].get<std::vector<double>>();
  const auto passing = summary["volume_percent_passing"].get<std::vector<double>>();
  ASSERT_EQ(classes.size(), 3u);
  const double grain[] = {100e-6, 250e-6, 400e-6}, total = 1e6 + 250.0 * 250 * 250 + 64e6;
  double below = 0;
  for (int c = 0; c < 3; ++c) {
    below += std::pow(grain[c] * 1e6, 3);
    EXPECT_NEAR(classes[c], std::cbrt(46.0) * grain[c] / 4, 1e-9 * grain[c]);
    EXPECT_NEAR(passing[c], 100 * below / total, 1e-9);
  }
  EXPECT_EQ(summary["count"].get<long>(), 3);
  const auto v = harmonic_mean(fragment_diameters(f, sim.particles()));
  std::printf("three agglomerates: %zu spheres, %zu bonds, %zu fragments, D_a = %.4g m\n", sim.particles().size(), b.size(), f.count(), v);
}

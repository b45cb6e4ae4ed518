// Packing builders (pack/packing.h, pack/particle_file.h).
//  - Lattices against their geometry (Conway & Sloane, Sphere Packings, Lattices and Groups, ch. 1):
//    nearest-neighbour distance 2R when touching, coordination 6 (simple cubic) and 12 (FCC, HCP),
//    solid fraction pi/6 and pi/(3 sqrt 2) = 0.7405 over a whole number of lattice periods
//    (exact to 1e-12); site counts of simple cubic boxes.
//  - Random packings by radius expansion: ~2,000 spheres, diameter uniform in 50-100 um, in a box and
//    in a cylinder, reach porosity 0.40 +- 0.005 with the largest overlap < 1% of the radius; the
//    same seed gives a bit-identical packing (also on 1 and 2 OpenMP threads), another seed a
//    different one; an unreachable target fails with a clear Error.
//  - Particle files: CSV and whitespace round trip, and error messages naming file, line and fault.
#include <gtest/gtest.h>

#include "scratch.h"
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "pack/packing.h"
#include "pack/particle_file.h"
#include "core/groups.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

constexpr double pi = std::numbers::pi;
const double kDenseFraction = pi / (3.0 * std::sqrt(2.0));  // FCC and HCP, touching

// Neighbours of site k closer than `cutoff`.
std::vector<size_t> neighbours(const std::vector<Vec3>& x, size_t k, double cutoff) {
  std::vector<size_t> out;
  for (size_t j = 0; j < x.size(); ++j)
    if (j != k && (x[j] - x[k]).norm() < cutoff) out.push_back(j);
  return out;
}

// Sites more than `margin` from every face of the box [lo, hi].
std::vector<size_t> interior(const std::vector<Vec3>& x, const Vec3& lo, const Vec3& hi, double margin) {
  std::vector<size_t> out;
  for (size_t k = 0; k < x.size(); ++k)
    if (((x[k] - lo).array() > margin).all() && ((hi - x[k]).array() > margin).all()) out.push_back(k);
  return out;
}

// Solid fraction of the half-open box [lo, lo + period * m): sphere volumes of the sites inside.
double cell_fraction(const std::vector<Vec3>& x, double radius, const Vec3& lo, const Vec3& period, int m) {
  const Vec3 hi = lo + m * period;
  long count = 0;
  for (const Vec3& p : x)
    if ((p.array() >= lo.array()).all() && (p.array() < hi.array()).all()) ++count;
  return count * 4.0 / 3.0 * pi * radius * radius * radius / (m * period).prod();
}

void expect_lattice(LatticeType type, int coordination, double fraction, const Vec3& period) {
  const double r = 0.5e-3, d = 2 * r;
  const Vec3 lo = Vec3::Zero(), ext = Vec3::Constant(12 * d);
  const std::vector<Vec3> x = lattice_positions(type, lo, ext, r);
  ASSERT_GT(x.size(), 500u);
  double nearest = INFINITY;
  for (size_t k = 0; k < x.size(); ++k)
    for (size_t j = k + 1; j < x.size(); ++j) nearest = std::min(nearest, (x[k] - x[j]).norm());
  EXPECT_NEAR(nearest / d, 1.0, 1e-12);
  for (const Vec3& p : x) {  // every sphere inside the box
    EXPECT_TRUE(((p - lo).array() >= r * (1 - 1e-9)).all() && ((lo + ext - p).array() >= r * (1 - 1e-9)).all());
  }
  const std::vector<size_t> inner = interior(x, lo, lo + ext, 2.5 * d);
  ASSERT_GT(inner.size(), 20u);
  for (size_t k : inner) {
    const auto nb = neighbours(x, k, d * (1 + 1e-9));
    EXPECT_EQ(static_cast<int>(nb.size()), coordination) << "site " << k;
  }
  // a whole number of periods from an interior corner (offset so no site lies on a face)
  const Vec3 start = Vec3::Constant(2.0 * d + 0.137 * d);
  EXPECT_NEAR(cell_fraction(x, r, start, period, 3), fraction, 1e-12);
  // the whole box approaches the infinite lattice from below (boundary layers are looser; a
  // simple cubic box of whole diameters has none)
  const double box_fraction = x.size() * 4.0 / 3.0 * pi * r * r * r / ext.prod();
  EXPECT_LE(box_fraction, fraction * (1 + 1e-12));
  EXPECT_GT(box_fraction, 0.75 * fraction);
}

fs::path scratch_dir() { return porelab_test::scratch_root(); }

fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = scratch_dir() / name;
  std::ofstream(p) << text;
  return p;
}

// Error message of f(), or "" when it does not throw porescale::Error.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// ~2,000 spheres, d uniform in 50-100 um: mean sphere volume 2.454e-13 m^3, so a region of
// 8.18e-10 m^3 holds 2,000 at porosity 0.40.
const SizeDistribution kSeedSizes = SizeDistribution::uniform(50e-6, 100e-6);
constexpr double kSide = 0.935e-3;  // box side, m

RandomPackingOptions target_040(uint64_t seed) {
  RandomPackingOptions o;
  o.porosity = 0.40;
  o.seed = seed;
  return o;
}

const RandomPacking& box_packing() {
  static const RandomPacking p = random_packing(BoxRegion{Vec3::Zero(), Vec3::Constant(kSide)}, kSeedSizes, target_040(11));
  return p;
}

const CylinderRegion kCylinder{Vec3(1e-3, -2e-3, 0.5e-3), 0.5 * kSide, kSide / (pi / 4.0)};  // volume kSide^3

const RandomPacking& cylinder_packing() {
  static const RandomPacking p = random_packing(kCylinder, kSeedSizes, target_040(12));
  return p;
}

void expect_good_packing(const RandomPacking& p, const Region& region) {
  const PackingSpec& s = p.packing;
  EXPECT_GT(s.size(), 1800u);
  EXPECT_LT(s.size(), 2200u);
  EXPECT_EQ(p.report.count, static_cast<long>(s.size()));
  EXPECT_NEAR(p.report.porosity, 0.40, 0.005);
  EXPECT_NEAR(porosity(s, region), 0.40, 0.005);
  EXPECT_LT(max_overlap_fraction(s, region), 0.01);
  EXPECT_LE(p.report.max_overlap, 0.01);
  EXPECT_LT(p.report.initial_porosity, 1.0 - 0.9 * RandomPackingOptions{}.initial_solid_fraction);
  EXPECT_GT(p.report.stages, 10);
  EXPECT_GT(p.report.steps, 0);
  // every centre inside; the drawn diameters survive the expansion (common factor ~1)
  for (const Vec3& x : s.position) EXPECT_TRUE(region_contains(region, x));
  EXPECT_NEAR(p.report.radius_scale, 1.0, 2e-3);
  const auto [r_lo, r_hi] = std::minmax_element(s.radius.begin(), s.radius.end());
  EXPECT_GE(*r_lo, 25e-6 * p.report.radius_scale * (1 - 1e-12));
  EXPECT_LE(*r_hi, 50e-6 * p.report.radius_scale * (1 + 1e-12));
  EXPECT_LT(*r_lo, 26e-6);
  EXPECT_GT(*r_hi, 49e-6);
}

bool same_packing(const PackingSpec& a, const PackingSpec& b) {
  return a.position == b.position && a.radius == b.radius && a.material == b.material;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(SizeDistribution, MonoUniformAndListSampleTheirLaw) {
  std::mt19937_64 rng(3);
  EXPECT_EQ(SizeDistribution::mono(80e-6).sample(rng), 80e-6);

  const SizeDistribution u = SizeDistribution::uniform(50e-6, 100e-6);
  EXPECT_NEAR(u.mean_volume(), pi / 6 * (std::pow(100e-6, 4) - std::pow(50e-6, 4)) / (4 * 50e-6), 1e-25);
  const int n = 200000;
  double sum = 0, sum3 = 0, lo = 1, hi = 0;
  for (int k = 0; k < n; ++k) {
    const double d = u.sample(rng);
    sum += d;
    sum3 += pi / 6 * d * d * d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  // uniform: standard deviation (b - a)/sqrt(12); the sample mean within 4 standard errors
  EXPECT_NEAR(sum / n, 75e-6, 4 * 50e-6 / std::sqrt(12.0 * n));
  EXPECT_NEAR(sum3 / n / u.mean_volume(), 1.0, 0.01);
  EXPECT_GE(lo, 50e-6);
  EXPECT_LE(hi, 100e-6);

  const SizeDistribution l = SizeDistribution::discrete({60e-6, 90e-6}, {3, 1});  // normalised: 0.75, 0.25
  long small = 0;
  for (int k = 0; k < n; ++k) small += l.sample(rng) == 60e-6;
  EXPECT_NEAR(static_cast<double>(small) / n, 0.75, 4 * std::sqrt(0.75 * 0.25 / n));
  EXPECT_NEAR(l.mean_diameter(), 67.5e-6, 1e-18);

  EXPECT_NE(error_of([] { SizeDistribution::uniform(100e-6, 50e-6); }).find("d_min <= d_max"), std::string::npos);
  EXPECT_NE(error_of([] { SizeDistribution::mono(-1e-6); }).find("must be > 0"), std::string::npos);
  EXPECT_NE(error_of([] { SizeDistribution::discrete({1e-4}, {0.5, 0.5}); }).find("same number"), std::string::npos);
}

TEST(SizeDistribution, SameSeedSameDraws) {
  std::mt19937_64 a(42), b(42), c(43);
  const SizeDistribution u = SizeDistribution::uniform(50e-6, 100e-6);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double da = u.sample(a), dc = u.sample(c);
    EXPECT_EQ(da, u.sample(b));
    differs = differs || da != dc;
  }
  EXPECT_TRUE(differs);
}

// ---------------------------------------------------------------------------------------------
TEST(Lattice, SimpleCubicCountsSpacingAndFraction) {
  const double r = 1e-3, d = 2 * r;
  // a box of 5 x 4 x 3 sphere diameters holds exactly 5 x 4 x 3 touching spheres
  EXPECT_EQ(lattice_positions(LatticeType::simple_cubic, Vec3(1, 2, 3), Vec3(5 * d, 4 * d, 3 * d), r).size(), 60u);
  EXPECT_EQ(lattice_positions(LatticeType::simple_cubic, Vec3::Zero(), Vec3(5.9 * d, 4 * d, 3 * d), r).size(), 60u);
  // spacing 3R: rows of floor((L - 2R) / 3R) + 1 sites
  LatticeOptions wide;
  wide.spacing = 3 * r;
  const auto x = lattice_positions(LatticeType::simple_cubic, Vec3::Zero(), Vec3::Constant(10 * r), r, wide);
  EXPECT_EQ(x.size(), 27u);
  EXPECT_NEAR((x[1] - x[0]).norm(), 3 * r, 1e-15);
  expect_lattice(LatticeType::simple_cubic, 6, pi / 6, Vec3::Constant(d));
}

TEST(Lattice, FccNeighboursAndDensity) {
  const double d = 1e-3;
  expect_lattice(LatticeType::fcc, 12, kDenseFraction, Vec3::Constant(std::sqrt(2.0) * d));
}

TEST(Lattice, HcpNeighboursAndDensity) {
  const double d = 1e-3;
  expect_lattice(LatticeType::hcp, 12, kDenseFraction, Vec3(d, std::sqrt(3.0) * d, 2 * std::sqrt(2.0 / 3.0) * d));
  // ABAB stacking: the third layer sits right above the first
  const auto x = lattice_positions(LatticeType::hcp, Vec3::Zero(), Vec3(6 * d, 6 * d, 3 * d), 0.5 * d);
  const double layer = std::sqrt(2.0 / 3.0) * d;
  bool found = false;
  for (const Vec3& p : x)
    if (std::abs(p.z() - (0.5 * d + 2 * layer)) < 1e-12 && (p.head<2>() - x[0].head<2>()).norm() < 1e-12) found = true;
  EXPECT_TRUE(found);
}

TEST(Lattice, JitterIsSeededAndBounded) {
  const double r = 0.5e-3;
  LatticeOptions o;
  o.jitter = 0.05 * r;
  o.seed = 5;
  const auto base = lattice_positions(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(8 * r), r);
  const auto a = lattice_positions(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(8 * r), r, o);
  const auto b = lattice_positions(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(8 * r), r, o);
  o.seed = 6;
  const auto c = lattice_positions(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(8 * r), r, o);
  ASSERT_EQ(a.size(), base.size());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double largest = 0;
  for (size_t k = 0; k < a.size(); ++k) largest = std::max(largest, (a[k] - base[k]).cwiseAbs().maxCoeff());
  EXPECT_LE(largest, 0.05 * r);
  EXPECT_GT(largest, 0.02 * r);
}

TEST(Lattice, RejectsBadInput) {
  LatticeOptions o;
  o.spacing = 1e-3;
  EXPECT_NE(error_of([&] { lattice_positions(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(1e-2), 1e-3, o); }).find("spacing"),
            std::string::npos);
  EXPECT_NE(error_of([] { lattice_type_from_name("bcc"); }).find("known: simple_cubic"), std::string::npos);
  EXPECT_EQ(lattice_type_from_name("hcp"), LatticeType::hcp);
}

// ---------------------------------------------------------------------------------------------
TEST(RandomPacking, BoxReachesTargetPorosity) {
  const Region box = BoxRegion{Vec3::Zero(), Vec3::Constant(kSide)};
  const RandomPacking& p = box_packing();
  expect_good_packing(p, box);
  std::cout << "box: " << p.report.count << " spheres, porosity " << p.report.porosity << ", largest overlap "
            << p.report.max_overlap << ", " << p.report.stages << " stages, " << p.report.steps << " steps\n";
}

TEST(RandomPacking, CylinderReachesTargetPorosity) {
  const RandomPacking& p = cylinder_packing();
  expect_good_packing(p, kCylinder);
  std::cout << "cylinder: " << p.report.count << " spheres, porosity " << p.report.porosity << ", largest overlap "
            << p.report.max_overlap << ", " << p.report.stages << " stages, " << p.report.steps << " steps\n";
}

TEST(Packing, AddToStoreTakesMassFromDensity) {
  PackingSpec s = lattice_packing(LatticeType::fcc, Vec3::Zero(), Vec3::Constant(1e-3), 0.1e-3);
  for (size_t k = 0; k < s.size(); ++k) s.radius[k] *= 1.0 - 0.01 * static_cast<double>(k % 7);
  MaterialTable mats;
  Material sand;
  sand.name = "sand";
  sand.density = 2650;
  mats.add(sand);
  ParticleStore store;
  EXPECT_EQ(add_to_store(s, store, mats), 0u);
  ASSERT_EQ(store.size(), s.size());
  for (size_t k = 0; k < s.size(); ++k) {
    const double m = 2650 * 4.0 / 3.0 * pi * std::pow(s.radius[k], 3);
    EXPECT_NEAR(store.mass[k] / m, 1.0, 1e-14);
    EXPECT_NEAR(store.inv_inertia[k] * 0.4 * m * s.radius[k] * s.radius[k], 1.0, 1e-14);
  }
  PackingSpec bad = s;
  bad.material[3] = 2;
  EXPECT_NE(error_of([&] { add_to_store(bad, store, mats); }).find("material index 2"), std::string::npos);
}

TEST(RandomPacking, SameSeedIdenticalOtherSeedDifferent) {
  // ~250 spheres, several hundred steps of growth and relaxation
  const Region box = BoxRegion{Vec3::Zero(), Vec3::Constant(0.47e-3)};
  RandomPackingOptions o = target_040(21);
  o.porosity = 0.45;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const RandomPacking serial = random_packing(box, kSeedSizes, o);
  omp_set_num_threads(2);
  const RandomPacking a = random_packing(box, kSeedSizes, o);
  const RandomPacking b = random_packing(box, kSeedSizes, o);
  omp_set_num_threads(threads);
  o.seed = 22;
  const RandomPacking c = random_packing(box, kSeedSizes, o);
  EXPECT_GT(a.report.steps, 100);
  EXPECT_NEAR(a.report.porosity, 0.45, 1e-6);
  EXPECT_TRUE(same_packing(a.packing, b.packing));
  EXPECT_TRUE(same_packing(a.packing, serial.packing)) << "1 and 2 OpenMP threads differ";
  EXPECT_EQ(a.report.steps, serial.report.steps);
  EXPECT_FALSE(same_packing(a.packing, c.packing));
}

TEST(RandomPacking, FixedCountAndDiscreteSizes) {
  const Region cyl = CylinderRegion{Vec3::Zero(), 0.3e-3, 0.6e-3};
  RandomPackingOptions o = target_040(4);
  o.porosity = 0.5;
  o.count = 300;
  o.material = 1;
  const RandomPacking p = random_packing(cyl, SizeDistribution::discrete({60e-6, 80e-6}, {0.5, 0.5}), o);
  EXPECT_EQ(p.packing.size(), 300u);
  EXPECT_NEAR(p.report.porosity, 0.5, 1e-9);
  EXPECT_LT(max_overlap_fraction(p.packing, cyl), 0.01);
  for (int m : p.packing.material) EXPECT_EQ(m, 1);
  // all spheres scaled by the same factor: two sizes remain, in the ratio 3 : 4
  for (double r : p.packing.radius) {
    const double ratio = r / p.packing.radius[0];
    EXPECT_TRUE(std::abs(ratio - 1) < 1e-12 || std::abs(ratio - 4.0 / 3) < 1e-12 || std::abs(ratio - 0.75) < 1e-12) << ratio;
  }
}

TEST(RandomPacking, UnreachableTargetSaysSo) {
  // Equal spheres, frictionless, in a box 7 diameters wide: they jam far above porosity 0.30.
  const Region box = BoxRegion{Vec3::Zero(), Vec3::Constant(0.56e-3)};
  RandomPackingOptions o = target_040(8);
  o.porosity = 0.30;
  const std::string msg = error_of([&] { random_packing(box, SizeDistribution::mono(80e-6), o); });
  EXPECT_NE(msg.find("target porosity 0.3 unreachable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("jammed at porosity"), std::string::npos) << msg;
  std::cout << msg << "\n";
  // below the densest packing of equal spheres: refused before any work
  o.porosity = 0.2;
  EXPECT_NE(error_of([&] { random_packing(box, SizeDistribution::mono(80e-6), o); }).find("Kepler"), std::string::npos);
}

TEST(RandomPacking, ValidatesOptions) {
  const Region box = BoxRegion{Vec3::Zero(), Vec3::Constant(1e-3)};
  RandomPackingOptions o;
  o.porosity = 1.2;
  EXPECT_NE(error_of([&] { random_packing(box, kSeedSizes, o); }).find("RandomPackingOptions::porosity = 1.2"), std::string::npos);
  o = RandomPackingOptions{};
  o.contact_law = "jkr";
  EXPECT_NE(error_of([&] { random_packing(box, kSeedSizes, o); }).find("contact_law = 'jkr'"), std::string::npos);
  EXPECT_NE(error_of([&] { random_packing(BoxRegion{Vec3::Zero(), Vec3(1e-3, -1e-3, 1e-3)}, kSeedSizes, {}); }).find("hi.y"),
            std::string::npos);
  EXPECT_NE(error_of([&] { random_packing(CylinderRegion{Vec3::Zero(), 1e-3, 0.05e-3}, kSeedSizes, {}); }).find("does not fit"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
TEST(ParticleFile, CsvRoundTripKeepsEveryBit) {
  MaterialTable mats;
  Material a, b;
  a.name = "quartz";
  b.name = "feldspar";
  mats.add(a);
  mats.add(b);
  PackingSpec s = lattice_packing(LatticeType::hcp, Vec3(0.1, -0.2, 0.3), Vec3::Constant(1e-3), 0.1e-3,
                                  {.spacing = 0.0, .jitter = 1e-5, .seed = 9});
  for (size_t k = 0; k < s.size(); ++k) s.material[k] = static_cast<int>(k % 2);
  const fs::path path = scratch_dir() / "roundtrip.csv";
  write_particle_file(path.string(), s, &mats);
  const ParticleFile f = read_particle_file(path.string());
  ASSERT_TRUE(f.has_material());
  EXPECT_EQ(f.material[1], "feldspar");
  const PackingSpec back = to_packing(f, mats);
  EXPECT_TRUE(same_packing(s, back));
  // indices when no table is given
  write_particle_file(path.string(), s);
  EXPECT_TRUE(same_packing(s, to_packing(read_particle_file(path.string()), mats)));
}

TEST(ParticleFile, WhitespaceCommentsHeaderAndMaterials) {
  const fs::path p = write_text("spheres.txt",
                                "# sand column\n"
                                "x y z r\n"
                                "\n"
                                "0 0 0 1e-4   # first\n"
                                "  2e-4\t0  0   1.5e-4\n"
                                "+1e-3 -1e-3 2.5E-4 5e-5\n");
  const ParticleFile f = read_particle_file(p.string());
  ASSERT_EQ(f.size(), 3u);
  EXPECT_FALSE(f.has_material());
  EXPECT_EQ(f.position[2], Vec3(1e-3, -1e-3, 2.5e-4));
  EXPECT_EQ(f.radius[1], 1.5e-4);
  EXPECT_EQ(f.line[1], 5);
  MaterialTable mats;
  mats.add(Material{});
  const PackingSpec s = to_packing(f, mats);
  EXPECT_EQ(s.material, std::vector<int>(3, 0));

  const fs::path q = write_text("mixed.csv", "x,y,z,radius,material\n0,0,0,1e-4,1\n1,1,1,1e-4,glass\n2,2,2,1e-4,clay\n");
  MaterialTable two;
  Material sand, glass;
  sand.name = "sand";
  glass.name = "glass";
  two.add(sand);
  two.add(glass);
  const ParticleFile g = read_particle_file(q.string());
  const std::string msg = error_of([&] { to_packing(g, two); });
  EXPECT_NE(msg.find("line 4: material 'clay' unknown; known: sand, glass"), std::string::npos) << msg;
  Material clay;
  clay.name = "clay";
  two.add(clay);
  EXPECT_EQ(to_packing(g, two).material, (std::vector<int>{1, 1, 2}));
}

// The named form: columns in any order with units in brackets (pack/particle_file.h).
TEST(ParticleFile, NamedColumnsWithUnitsInAnyOrder) {
  const fs::path p = write_text("named.txt",
                                "# a header with units\n"
                                "group vx[mm/s] vy vz x[mm] y[mm] z[um] d[um] q0 q1 q2 q3 wx[rad/s] wy[1/s] wz fixed material\n"
                                "base 1 2 3 1.5 -2 250 100 1 0 0 0 10 0 0 xyzr 1\n"
                                "tip 0 0 -4 0 0 0 50 0 1 0 0 0 0 5 z glass\n");
  const ParticleFile f = read_particle_file(p.string());
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.header_line, 2);
  EXPECT_EQ(f.columns.front(), "group");
  EXPECT_DOUBLE_EQ(f.position[0].x(), 1.5e-3);
  EXPECT_DOUBLE_EQ(f.position[0].y(), -2e-3);
  EXPECT_DOUBLE_EQ(f.position[0].z(), 250e-6);
  EXPECT_DOUBLE_EQ(f.radius[0], 50e-6);  // half the diameter
  EXPECT_DOUBLE_EQ(f.radius[1], 25e-6);
  ASSERT_EQ(f.velocity.size(), 2u);
  EXPECT_DOUBLE_EQ(f.velocity[0].x(), 1e-3);
  EXPECT_EQ(f.velocity[0].y(), 2.0);  // no unit: SI
  EXPECT_EQ(f.velocity[1].z(), -4.0);
  EXPECT_EQ(f.angular_velocity[0].x(), 10.0);
  EXPECT_EQ(f.angular_velocity[1].z(), 5.0);
  EXPECT_EQ(f.orientation[0].w(), 1.0);
  EXPECT_EQ(f.orientation[1].x(), 1.0);  // q1 = qx
  EXPECT_EQ(f.fixed, (std::vector<uint8_t>{dof::kFixAll, dof::kFixZ}));
  EXPECT_EQ(f.group, (std::vector<std::string>{"base", "tip"}));
  EXPECT_EQ(f.material, (std::vector<std::string>{"1", "glass"}));
}

TEST(ParticleFile, ErrorsNameFileLineAndFault) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"0,0,0,1e-4\n0,0,0,-1e-4\n", "line 2: radius -1e-4 m must be > 0"},
      {"0,0,0,1e-4\n0,0,0\n", "line 2: 3 columns; expected 4 like the lines before"},
      {"# c\n0 0 0 1e-4 sand extra\n", "line 2: 6 columns; expected 4 or 5"},
      {"x,y,z,radius\n0,0,abc,1e-4\n", "line 2: column 3 (z): 'abc' is not a finite number"},
      {"0,0,0,1e-4\n0,,0,1e-4\n", "line 2: column 2 (y): '' is not a finite number"},
      {"0,0,0,nan\n", "line 1: column 4 (radius): 'nan' is not a finite number"},
      {"x,y,z,size\n", "line 1: header column 4 'size' is not a known column"},
      {"x,y,radius\n", "line 1: header has 2 of the 3 columns of the position"},
      {"x[mm],y,z,radius[kg]\n0,0,0,1\n", "line 1: header column 4 'radius[kg]': unit 'kg' is not a length unit"},
      {"x,y,z,r,material\n1,2,3,4e-4\n", "line 2: 4 columns; expected 5 like the header (line 1: x, y, z, r, material)"},
      {"x,y,z,r\n# nothing\n", "no particles"},
      {"1,2,3,4e-4,\n", "line 1: column 5 (material) is empty"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const fs::path p = write_text("bad" + std::to_string(k++) + ".csv", c.text);
    const std::string msg = error_of([&] { read_particle_file(p.string()); });
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos) << "got: " << msg << "\nwanted: " << c.expected;
  }
  EXPECT_NE(error_of([] { read_particle_file("/nonexistent/particles.csv"); }).find("'/nonexistent/particles.csv': cannot open"),
            std::string::npos);
  const fs::path p = write_text("index.csv", "0,0,0,1e-4,7\n");
  MaterialTable one;
  one.add(Material{});
  EXPECT_NE(error_of([&] { to_packing(read_particle_file(p.string()), one); }).find("line 1: material index 7 is out of range"),
            std::string::npos);
}

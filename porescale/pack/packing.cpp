#include "pack/packing.h"

#include "porelab/resources.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "engine/simulation.h"
#include "porelab/resources.h"
#include "wall/wall.h"

namespace porescale {

namespace {

constexpr double pi = std::numbers::pi;

double sphere_volume(double r) { return 4.0 / 3.0 * pi * r * r * r; }

// Uniform cell grid over a bounding box for overlap queries (insertion, overlap checks).
class CellGrid {
 public:
  CellGrid(const Vec3& lo, const Vec3& hi, double cell) : lo_(lo) {
    const Vec3 ext = hi - lo;
    cell_ = std::max(cell, 1e-300);
    // cap the cell count (a region much larger than the spheres): coarser cells, same answers
    for (;;) {
      n_[0] = std::max(1, static_cast<int>(ext.x() / cell_) + 1);
      n_[1] = std::max(1, static_cast<int>(ext.y() / cell_) + 1);
      n_[2] = std::max(1, static_cast<int>(ext.z() / cell_) + 1);
      if (static_cast<double>(n_[0]) * n_[1] * n_[2] <= 4e7) break;
      cell_ *= 1.5;
    }
    cells_.resize(static_cast<size_t>(n_[0]) * n_[1] * n_[2]);
  }
  void insert(uint32_t index, const Vec3& x) { cells_[flat(coord(x))].push_back(index); }
  // Calls f(index) for every stored index in the 27 cells around x.
  template <class F>
  void for_near(const Vec3& x, F&& f) const {
    const std::array<int, 3> c = coord(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> d{c[0] + dx, c[1] + dy, c[2] + dz};
          if (d[0] < 0 || d[1] < 0 || d[2] < 0 || d[0] >= n_[0] || d[1] >= n_[1] || d[2] >= n_[2]) continue;
          for (uint32_t k : cells_[flat(d)]) f(k);
        }
  }

 private:
  std::array<int, 3> coord(const Vec3& x) const {
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>(std::floor((x[a] - lo_[a]) / cell_)), 0, n_[a] - 1);
    return c;
  }
  size_t flat(const std::array<int, 3>& c) const { return (static_cast<size_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0]; }

  Vec3 lo_;
  double cell_;
  std::array<int, 3> n_{1, 1, 1};
  std::vector<std::vector<uint32_t>> cells_;
};

void bounding_box(const Region& region, Vec3& lo, Vec3& hi) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    lo = b->lo;
    hi = b->hi;
  } else {
    const auto& c = std::get<CylinderRegion>(region);
    lo = c.base - Vec3(c.radius, c.radius, 0.0);
    hi = c.base + Vec3(c.radius, c.radius, c.height);
  }
}

// How far the sphere (x, r) reaches through the region boundary, m (> 0: it overlaps the wall).
double boundary_overlap(const Region& region, const Vec3& x, double r) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    double worst = -INFINITY;
    for (int a = 0; a < 3; ++a) worst = std::max({worst, r - (x[a] - b->lo[a]), r - (b->hi[a] - x[a])});
    return worst;
  }
  const auto& c = std::get<CylinderRegion>(region);
  const double rho = std::hypot(x.x() - c.base.x(), x.y() - c.base.y());
  const double z = x.z() - c.base.z();
  return std::max({r - (c.radius - rho), r - z, r - (c.height - z)});
}

void validate_region(const Region& region) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    for (int a = 0; a < 3; ++a)
      if (!(b->hi[a] > b->lo[a]))
        throw Error(fmt::format("packing region: box hi.{0} = {1:.6g} m must exceed lo.{0} = {2:.6g} m", "xyz"[a], b->hi[a], b->lo[a]));
  } else {
    const auto& c = std::get<CylinderRegion>(region);
    if (!(c.radius > 0.0)) throw Error(fmt::format("packing region: cylinder radius = {:.6g} m must be > 0", c.radius));
    if (!(c.height > 0.0)) throw Error(fmt::format("packing region: cylinder height = {:.6g} m must be > 0", c.height));
  }
}

}  // namespace

size_t add_to_store(const PackingSpec& spec, ParticleStore& store, const MaterialTable& materials) {
  if (spec.radius.size() != spec.size() || spec.material.size() != spec.size())
    throw Error(fmt::format("packing: {} positions, {} radii and {} materials; the three lists must have the same length",
                            spec.size(), spec.radius.size(), spec.material.size()));
  for (size_t k = 0; k < spec.size(); ++k) {
    if (spec.material[k] < 0 || spec.material[k] >= materials.size())
      throw Error(fmt::format("packing: sphere {} has material index {}, but the table has {} materials", k, spec.material[k],
                              materials.size()));
    if (!(spec.radius[k] > 0.0)) throw Error(fmt::format("packing: sphere {} has radius {:.6g} m; must be > 0", k, spec.radius[k]));
  }
  const size_t first = store.size();
  for (size_t k = 0; k < spec.size(); ++k) store.add(spec.position[k], spec.radius[k], spec.material[k], materials);
  return first;
}

// ---------------------------------------------------------------------------------------------
// Size distributions

SizeDistribution SizeDistribution::mono(double diameter) {
  if (!(diameter > 0.0 && std::isfinite(diameter)))
    throw Error(fmt::format("size distribution mono: diameter = {:.6g} m must be > 0", diameter));
  SizeDistribution s;
  s.kind_ = Kind::mono;
  s.d_min_ = s.d_max_ = diameter;
  return s;
}

SizeDistribution SizeDistribution::uniform(double d_min, double d_max) {
  if (!(d_min > 0.0 && std::isfinite(d_max) && d_max >= d_min))
    throw Error(fmt::format("size distribution uniform: d_min = {:.6g} m, d_max = {:.6g} m; need 0 < d_min <= d_max", d_min, d_max));
  SizeDistribution s;
  s.kind_ = Kind::uniform;
  s.d_min_ = d_min;
  s.d_max_ = d_max;
  return s;
}

SizeDistribution SizeDistribution::discrete(std::vector<double> diameters, std::vector<double> number_fractions) {
  if (diameters.empty() || diameters.size() != number_fractions.size())
    throw Error(fmt::format("size distribution list: {} diameters and {} number fractions; need the same number, at least one",
                            diameters.size(), number_fractions.size()));
  double sum = 0.0;
  for (size_t k = 0; k < diameters.size(); ++k) {
    if (!(diameters[k] > 0.0 && std::isfinite(diameters[k])))
      throw Error(fmt::format("size distribution list: diameter {} = {:.6g} m must be > 0", k, diameters[k]));
    if (!(number_fractions[k] >= 0.0 && std::isfinite(number_fractions[k])))
      throw Error(fmt::format("size distribution list: number fraction {} = {:.6g} must be >= 0", k, number_fractions[k]));
    sum += number_fractions[k];
  }
  if (!(sum > 0.0)) throw Error("size distribution list: the number fractions sum to 0");
  SizeDistribution s;
  s.kind_ = Kind::discrete;
  s.diameters_ = std::move(diameters);
  s.fractions_ = std::move(number_fractions);
  double c = 0.0;
  for (double& f : s.fractions_) {
    f /= sum;
    c += f;
    s.cumulative_.push_back(c);
  }
  s.cumulative_.back() = 1.0;
  s.d_min_ = *std::min_element(s.diameters_.begin(), s.diameters_.end());
  s.d_max_ = *std::max_element(s.diameters_.begin(), s.diameters_.end());
  return s;
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
  switch (kind_) {
    case Kind::mono:
      return d_min_;
    case Kind::uniform:
      return d_min_ + uniform01(rng) * (d_max_ - d_min_);
    case Kind::discrete: {
      const double u = uniform01(rng);
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
      return diameters_[std::min<size_t>(static_cast<size_t>(it - cumulative_.begin()), diameters_.size() - 1)];
    }
  }
  return d_min_;
}

double SizeDistribution::min_diameter() const { return d_min_; }
double SizeDistribution::max_diameter() const { return d_max_; }

double SizeDistribution::mean_diameter() const {
  if (kind_ == Kind::discrete) return std::inner_product(diameters_.begin(), diameters_.end(), fractions_.begin(), 0.0);
  return 0.5 * (d_min_ + d_max_);
}

double SizeDistribution::mean_volume() const {
  switch (kind_) {
    case Kind::mono:
      return pi / 6.0 * d_min_ * d_min_ * d_min_;
    case Kind::uniform: {
      if (d_max_ == d_min_) return pi / 6.0 * d_min_ * d_min_ * d_min_;
      // E[d^3] = (d_max^4 - d_min^4) / (4 (d_max - d_min))
      const double m3 = (std::pow(d_max_, 4) - std::pow(d_min_, 4)) / (4.0 * (d_max_ - d_min_));
      return pi / 6.0 * m3;
    }
    case Kind::discrete: {
      double m3 = 0.0;
      for (size_t k = 0; k < diameters_.size(); ++k) m3 += fractions_[k] * diameters_[k] * diameters_[k] * diameters_[k];
      return pi / 6.0 * m3;
    }
  }
  return 0.0;
}

// ---------------------------------------------------------------------------------------------
// Lattices

LatticeType lattice_type_from_name(const std::string& name) {
  if (name == "simple_cubic" || name == "sc") return LatticeType::simple_cubic;
  if (name == "fcc") return LatticeType::fcc;
  if (name == "hcp") return LatticeType::hcp;
  throw Error(fmt::format("lattice '{}' unknown; known: simple_cubic (sc), fcc, hcp", name));
}

std::vector<Vec3> lattice_positions(LatticeType type, const Vec3& origin, const Vec3& extents, double radius,
                                    const LatticeOptions& options) {
  if (!(radius > 0.0 && std::isfinite(radius))) throw Error(fmt::format("lattice: radius = {:.6g} m must be > 0", radius));
  const double d = options.spacing > 0.0 ? options.spacing : 2.0 * radius;
  if (!(d >= 2.0 * radius * (1.0 - 1e-12)))
    throw Error(fmt::format("lattice: spacing = {:.6g} m must be >= 2 radius = {:.6g} m (spheres would overlap)", d, 2.0 * radius));
  if (!(options.jitter >= 0.0)) throw Error(fmt::format("lattice: jitter = {:.6g} m must be >= 0", options.jitter));
  for (int a = 0; a < 3; ++a)
    if (!(extents[a] > 0.0)) throw Error(fmt::format("lattice: extents.{} = {:.6g} m must be > 0", "xyz"[a], extents[a]));

  // Sites are accepted when the centre lies in [origin + R, origin + extents - R] (with a rounding
  // allowance, so a box of exactly n spacings holds n + 1 sites per row).
  const double eps = 1e-9 * d;
  const Vec3 lo = origin + Vec3::Constant(radius), hi = origin + extents - Vec3::Constant(radius);
  auto inside = [&](const Vec3& x) {
    for (int a = 0; a < 3; ++a)
      if (x[a] < lo[a] - eps || x[a] > hi[a] + eps) return false;
    return true;
  };
  std::vector<Vec3> sites;
  const Vec3 span = (hi - lo).cwiseMax(0.0);
  if ((hi - lo).minCoeff() < -eps) return sites;  // box thinner than one sphere
  {
    // sites, estimated before any counter is narrowed: (span / d + 2)^3 x the lattice's density
    double estimate = 1.5;  // fcc and hcp hold sqrt 2 spheres per d^3
    for (int a = 0; a < 3; ++a) estimate *= span[a] / d + 2.0;
    porelab::require_memory(estimate * porelab::kBytesPerParticle, "the lattice packing",
                            fmt::format("about {:.3g} spheres of radius {:.4g} m", estimate, radius));
  }
  switch (type) {
    case LatticeType::simple_cubic: {
      const int nx = static_cast<int>(std::floor(span.x() / d + 1e-9)), ny = static_cast<int>(std::floor(span.y() / d + 1e-9)),
                nz = static_cast<int>(std::floor(span.z() / d + 1e-9));
      for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
          for (int i = 0; i <= nx; ++i) sites.push_back(lo + d * Vec3(i, j, k));
      break;
    }
    case LatticeType::fcc: {
      const double a = std::sqrt(2.0) * d;
      const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
      const int nx = static_cast<int>(std::floor(span.x() / a + 1e-9)) + 1, ny = static_cast<int>(std::floor(span.y() / a + 1e-9)) + 1,
                nz = static_cast<int>(std::floor(span.z() / a + 1e-9)) + 1;
      // z layers of the cubic cell (0 and a/2) in order, so positions come layer by layer
      for (int k = 0; k <= nz; ++k)
        for (int half_z = 0; half_z < 2; ++half_z)
          for (int j = 0; j <= ny; ++j)
            for (int half_y = 0; half_y < 2; ++half_y)
              for (int i = 0; i <= nx; ++i)
                for (const Vec3& b : basis) {
                  if ((b.z() > 0) != (half_z == 1) || (b.y() > 0) != (half_y == 1)) continue;
                  const Vec3 x = lo + a * (Vec3(i, j, k) + b);
                  if (inside(x)) sites.push_back(x);
                }
      break;
    }
    case LatticeType::hcp: {
      const double row = std::sqrt(3.0) / 2.0 * d, layer = std::sqrt(2.0 / 3.0) * d;
      const int nz = static_cast<int>(std::floor(span.z() / layer + 1e-9));
      const int ny = static_cast<int>(std::floor(span.y() / row + 1e-9)) + 1;
      const int nx = static_cast<int>(std::floor(span.x() / d + 1e-9)) + 1;
      for (int k = 0; k <= nz; ++k) {
        // B layers sit over the centroids of the A triangles: shifted (d/2, d/(2 sqrt 3))
        const Vec3 shift = (k % 2) ? Vec3(0.5 * d, d / (2.0 * std::sqrt(3.0)), 0.0) : Vec3::Zero();
        for (int j = 0; j <= ny; ++j)
          for (int i = 0; i <= nx; ++i) {
            const Vec3 x = lo + shift + Vec3(i * d + ((j % 2) ? 0.5 * d : 0.0), j * row, k * layer);
            if (inside(x)) sites.push_back(x);
          }
      }
      break;
    }
  }
  if (options.jitter > 0.0) {
    std::mt19937_64 rng(options.seed);
    for (Vec3& x : sites)
      for (int a = 0; a < 3; ++a) x[a] += options.jitter * (2.0 * uniform01(rng) - 1.0);
  }
  return sites;
}

PackingSpec lattice_packing(LatticeType type, const Vec3& origin, const Vec3& extents, double radius, const LatticeOptions& options,
                            int material) {
  PackingSpec spec;
  spec.position = lattice_positions(type, origin, extents, radius, options);
  spec.radius.assign(spec.size(), radius);
  spec.material.assign(spec.size(), material);
  return spec;
}

// ---------------------------------------------------------------------------------------------
// Regions

double region_volume(const Region& region) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) return (b->hi - b->lo).prod();
  const auto& c = std::get<CylinderRegion>(region);
  return pi * c.radius * c.radius * c.height;
}

bool region_contains(const Region& region, const Vec3& x) { return boundary_overlap(region, x, 0.0) <= 0.0; }

double porosity(const PackingSpec& spec, const Region& region) {
  double solid = 0.0;
  for (size_t k = 0; k < spec.size(); ++k)
    if (region_contains(region, spec.position[k])) solid += sphere_volume(spec.radius[k]);
  return 1.0 - solid / region_volume(region);
}

double max_overlap_fraction(const PackingSpec& spec, const Region& region) {
  if (spec.size() == 0) return 0.0;
  Vec3 lo, hi;
  bounding_box(region, lo, hi);
  for (const Vec3& x : spec.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double r_max = *std::max_element(spec.radius.begin(), spec.radius.end());
  CellGrid grid(lo, hi, 2.0 * r_max);
  for (size_t k = 0; k < spec.size(); ++k) grid.insert(static_cast<uint32_t>(k), spec.position[k]);
  double worst = 0.0;
  for (size_t k = 0; k < spec.size(); ++k) {
    const Vec3& x = spec.position[k];
    const double r = spec.radius[k];
    worst = std::max(worst, boundary_overlap(region, x, r) / r);
    grid.for_near(x, [&](uint32_t j) {
      if (j <= k) return;
      const double ov = r + spec.radius[j] - (x - spec.position[j]).norm();
      if (ov > 0.0) worst = std::max(worst, ov / std::min(r, spec.radius[j]));
    });
  }
  return worst;
}

// ---------------------------------------------------------------------------------------------
// Random packing

Material default_packing_material() {
  Material m;
  m.name = "packing";
  m.density = 2650.0;
  m.youngs = 1e8;
  m.poisson = 0.25;
  m.friction = 0.0;
  m.restitution = 0.5;
  m.stiffness_ratio = 0.0;
  return m;
}

namespace {

void validate(const RandomPackingOptions& o) {
  auto bad = [](const char* field, double value, const char* constraint) {
    throw Error(fmt::format("Invalid random packing: RandomPackingOptions::{} = {:.6g}. Violated constraint: {}", field, value, constraint));
  };
  if (!(o.porosity > 0.0 && o.porosity < 1.0)) bad("porosity", o.porosity, "0 < porosity < 1");
  if (o.count < 0) bad("count", static_cast<double>(o.count), "count >= 0");
  if (!(o.initial_solid_fraction > 0.0 && o.initial_solid_fraction <= 0.35))
    bad("initial_solid_fraction", o.initial_solid_fraction, "0 < initial_solid_fraction <= 0.35 (random sequential insertion jams near 0.38)");
  if (o.insertion_attempts < 1) bad("insertion_attempts", static_cast<double>(o.insertion_attempts), "insertion_attempts >= 1");
  if (!(o.growth_per_stage > 0.0 && o.growth_per_stage <= 0.1)) bad("growth_per_stage", o.growth_per_stage, "0 < growth_per_stage <= 0.1");
  if (!(o.stage_overlap > 0.0 && o.stage_overlap < 0.05)) bad("stage_overlap", o.stage_overlap, "0 < stage_overlap < 0.05");
  if (!(o.overlap_tolerance > 0.0 && o.overlap_tolerance <= o.stage_overlap))
    bad("overlap_tolerance", o.overlap_tolerance, "0 < overlap_tolerance <= stage_overlap");
  if (!(o.kinetic_tolerance > 0.0)) bad("kinetic_tolerance", o.kinetic_tolerance, "kinetic_tolerance > 0");
  if (o.check_interval < 1) bad("check_interval", static_cast<double>(o.check_interval), "check_interval >= 1");
  if (o.max_stage_steps < o.check_interval)
    bad("max_stage_steps", static_cast<double>(o.max_stage_steps), "max_stage_steps >= check_interval");
  if (!(o.skin_fraction > 0.0 && o.skin_fraction <= 1.0)) bad("skin_fraction", o.skin_fraction, "0 < skin_fraction <= 1");
  if (!(o.safety > 0.0 && o.safety <= 0.5)) bad("safety", o.safety, "0 < safety <= 0.5");
  if (!(o.local_damping >= 0.0 && o.local_damping < 1.0)) bad("local_damping", o.local_damping, "0 <= local_damping < 1");
  if (o.material < 0) bad("material", o.material, "material >= 0");
  if (o.contact_law != "linear" && o.contact_law != "hertz_mindlin")
    throw Error(fmt::format("Invalid random packing: RandomPackingOptions::contact_law = '{}'. Violated constraint: one of linear, hertz_mindlin",
                            o.contact_law));
}

// Random sequential insertion of spheres of radii `radius` (inserted largest first) fully inside
// the region without overlap.
std::vector<Vec3> insert_spheres(const Region& region, const std::vector<double>& radius, long attempts, std::mt19937_64& rng) {
  const size_t n = radius.size();
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return radius[a] > radius[b]; });
  Vec3 lo, hi;
  bounding_box(region, lo, hi);
  const double r_max = radius[order.front()];
  CellGrid grid(lo, hi, 2.0 * r_max);
  std::vector<Vec3> x(n, Vec3::Zero());
  for (size_t placed = 0; placed < n; ++placed) {
    const uint32_t p = order[placed];
    const double r = radius[p];
    bool ok = false;
    for (long t = 0; t < attempts && !ok; ++t) {
      Vec3 c;
      if (const auto* b = std::get_if<BoxRegion>(&region)) {
        for (int a = 0; a < 3; ++a) c[a] = b->lo[a] + r + uniform01(rng) * (b->hi[a] - b->lo[a] - 2.0 * r);
      } else {
        const auto& cyl = std::get<CylinderRegion>(region);
        const double rho = (cyl.radius - r) * std::sqrt(uniform01(rng));
        const double theta = 2.0 * pi * uniform01(rng);
        const double z = r + uniform01(rng) * (cyl.height - 2.0 * r);
        c = cyl.base + Vec3(rho * std::cos(theta), rho * std::sin(theta), z);
      }
      ok = true;
      grid.for_near(c, [&](uint32_t j) {
        if (ok && (c - x[j]).squaredNorm() < (r + radius[j]) * (r + radius[j])) ok = false;
      });
      if (ok) x[p] = c;
    }
    if (!ok)
      throw Error(fmt::format("random packing: random sequential insertion found no free place for sphere {} of {} (radius {:.4g} m) in {} "
                              "attempts; lower initial_solid_fraction or raise insertion_attempts",
                              placed + 1, n, r, attempts));
    grid.insert(p, x[p]);
  }
  return x;
}

void add_region_walls(Simulation& sim, const Region& region, int mat) {
  auto plane = [&](const Vec3& point, const Vec3& normal, const char* name) {
    auto w = std::make_unique<PlaneWall>(point, normal);
    w->material = mat;
    w->name = name;
    sim.add_wall(std::move(w));
  };
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    plane(b->lo, Vec3::UnitX(), "x_lo");
    plane(b->hi, -Vec3::UnitX(), "x_hi");
    plane(b->lo, Vec3::UnitY(), "y_lo");
    plane(b->hi, -Vec3::UnitY(), "y_hi");
    plane(b->lo, Vec3::UnitZ(), "z_lo");
    plane(b->hi, -Vec3::UnitZ(), "z_hi");
  } else {
    const auto& c = std::get<CylinderRegion>(region);
    auto w = std::make_unique<CylinderWall>(c.base, Vec3::UnitZ(), c.radius, true);
    w->material = mat;
    w->name = "mantle";
    sim.add_wall(std::move(w));
    plane(c.base, Vec3::UnitZ(), "bottom");
    plane(c.base + Vec3(0, 0, c.height), -Vec3::UnitZ(), "top");
  }
}

// Steps over which a jammed stage's elastic energy must stay flat (within 0.1%).
constexpr long jam_window_steps = 1000;

struct StageResult {
  bool converged = false;
  bool jammed = false;
  long steps = 0;
  double max_overlap = 0.0;
  double kinetic_energy = 0.0;
};

// One radius-expansion stage: a fresh simulation at radii scale * base_radius, started at rest
// from `position` (updated in place, in the caller's order), run until its overlaps relax.
StageResult run_stage(const Region& region, const RandomPackingOptions& o, const std::vector<double>& base_radius, double scale,
                      bool final_stage, std::vector<Vec3>& position) {
  Simulation sim;
  Material m = o.packing_material;
  m.friction = 0.0;
  m.stiffness_ratio = 0.0;
  const int mat = sim.materials().add(m);
  sim.set_contact_law(o.contact_law);
  sim.settings().local_damping = o.local_damping;
  sim.settings().safety = o.safety;
  add_region_walls(sim, region, mat);
  const size_t n = base_radius.size();
  double r_mean = 0.0;
  for (size_t k = 0; k < n; ++k) {
    sim.particles().add(position[k], scale * base_radius[k], mat, sim.materials());
    r_mean += scale * base_radius[k];
  }
  r_mean /= static_cast<double>(n);
  sim.settings().skin = o.skin_fraction * r_mean;
  sim.initialize();

  const double tolerance = final_stage ? o.overlap_tolerance : o.stage_overlap;
  // Kinetic energy scale: elastic energy of one contact of mean-radius spheres at the tolerance.
  const double contact_energy =
      sim.contact_law().energy(mat, mat, tolerance * r_mean, 0.5 * r_mean, 2.0 * r_mean, Vec3::Zero(), Vec3::Zero());
  StageResult res;
  // Elastic energy at every check, to see whether it still falls.
  std::vector<double> elastic;
  const size_t window = static_cast<size_t>(std::max<long>(1, jam_window_steps / o.check_interval));
  while (res.steps < o.max_stage_steps) {
    sim.run(o.check_interval);
    res.steps += o.check_interval;
    res.max_overlap = sim.max_overlap_fraction();
    res.kinetic_energy = sim.translational_energy() + sim.rotational_energy();
    const double ke_per_particle = res.kinetic_energy / static_cast<double>(n);
    if (res.max_overlap <= tolerance && (!final_stage || ke_per_particle <= o.kinetic_tolerance * contact_energy)) {
      res.converged = true;
      break;
    }
    // Jammed: overlaps above the tolerance held in static equilibrium, i.e. the motion has died
    // out (only rattlers move) and the stored elastic energy no longer falls.
    elastic.push_back(sim.elastic_energy());
    if (res.max_overlap > tolerance && elastic.size() > window) {
      const double now = elastic.back(), before = elastic[elastic.size() - 1 - window];
      if (res.kinetic_energy < 1e-3 * now && now > (1.0 - 1e-3) * before) {
        res.jammed = true;
        break;
      }
    }
  }
  const ParticleStore& P = sim.particles();
  for (size_t k = 0; k < P.size(); ++k) position[static_cast<size_t>(P.id[k])] = P.position[k];
  return res;
}

}  // namespace

RandomPacking random_packing(const Region& region, const SizeDistribution& sizes, const RandomPackingOptions& o) {
  validate_region(region);
  validate(o);
  const double volume = region_volume(region);
  const double solid_target = (1.0 - o.porosity) * volume;
  if (sizes.kind() == SizeDistribution::Kind::mono && o.porosity < 1.0 - pi / (3.0 * std::sqrt(2.0)))
    throw Error(fmt::format("random packing: target porosity {:.4g} is below that of the densest packing of equal spheres, "
                            "1 - pi/(3 sqrt 2) = 0.2595 (Kepler); unreachable",
                            o.porosity));

  std::mt19937_64 rng(o.seed);
  std::vector<double> radius;  // drawn radii, before scaling
  double solid = 0.0;
  const double expected_count = o.count > 0 ? static_cast<double>(o.count) : solid_target / sizes.mean_volume();
  porelab::require_memory(expected_count * porelab::kBytesPerParticle, "the random packing", fmt::format("about {:.3g} spheres", expected_count));
  if (o.count > 0) {
    for (long k = 0; k < o.count; ++k) {
      radius.push_back(0.5 * sizes.sample(rng));
      solid += sphere_volume(radius.back());
    }
  } else {
    const double expected = solid_target / sizes.mean_volume();
    if (expected > 5e7)
      throw Error(fmt::format("random packing: the region needs about {:.3g} spheres (more than 5e7); give a smaller region or larger spheres",
                              expected));
    while (solid < solid_target) {
      radius.push_back(0.5 * sizes.sample(rng));
      solid += sphere_volume(radius.back());
    }
  }
  const size_t n = radius.size();
  const double scale_target = std::cbrt(solid_target / solid);
  const double phi0 = std::min(o.initial_solid_fraction, 1.0 - o.porosity);
  double scale = scale_target * std::cbrt(phi0 / (1.0 - o.porosity));

  std::vector<double> scaled(n);
  for (size_t k = 0; k < n; ++k) scaled[k] = scale * radius[k];
  // every sphere must fit the region at the target size
  {
    Vec3 lo, hi;
    bounding_box(region, lo, hi);
    const double d_max = 2.0 * scale_target * *std::max_element(radius.begin(), radius.end());
    if (d_max > (hi - lo).minCoeff())
      throw Error(fmt::format("random packing: the largest sphere (diameter {:.4g} m at the target porosity) does not fit the region "
                              "(smallest extent {:.4g} m)",
                              d_max, (hi - lo).minCoeff()));
  }
  std::vector<Vec3> position = insert_spheres(region, scaled, o.insertion_attempts, rng);

  RandomPacking out;
  PackingReport& rep = out.report;
  rep.target_porosity = o.porosity;
  rep.count = static_cast<long>(n);
  {
    PackingSpec s{position, scaled, std::vector<int>(n, o.material)};
    rep.initial_porosity = porosity(s, region);
  }
  const double growth = std::cbrt(1.0 + o.growth_per_stage);
  for (;;) {
    // the last growth step lands on the target (it is never less than half a step)
    scale = scale * growth * std::sqrt(growth) >= scale_target ? scale_target : scale * growth;
    const bool final_stage = scale == scale_target;
    const double porosity_now = 1.0 - solid * scale * scale * scale / volume;
    StageResult st;
    try {
      st = run_stage(region, o, radius, scale, final_stage, position);
    } catch (const InstabilityError& e) {
      throw Error(fmt::format("random packing: expansion stage {} at porosity {:.4g} went unstable ({}); lower growth_per_stage or safety",
                              rep.stages + 1, porosity_now, e.what()));
    }
    ++rep.stages;
    rep.steps += st.steps;
    rep.max_overlap = st.max_overlap;
    rep.kinetic_energy = st.kinetic_energy;
    const double tolerance = final_stage ? o.overlap_tolerance : o.stage_overlap;
    if (st.jammed)
      throw Error(fmt::format(
          "random packing: target porosity {:.4g} unreachable: the spheres jammed at porosity {:.4g} (stage {}, {} steps, largest overlap "
          "{:.3g} of the radius, tolerance {:.3g}, elastic energy no longer falling); frictionless random close packing of this size "
          "distribution in this region is looser than the target",
          o.porosity, porosity_now, rep.stages, st.steps, st.max_overlap, tolerance));
    if (!st.converged)
      throw Error(fmt::format(
          "random packing: target porosity {:.4g} not reached: at porosity {:.4g} (stage {}) the overlaps did not relax within "
          "max_stage_steps = {} (largest overlap {:.3g} of the radius, tolerance {:.3g}); the packing is close to jamming: raise "
          "max_stage_steps or aim looser",
          o.porosity, porosity_now, rep.stages, o.max_stage_steps, st.max_overlap, tolerance));
    if (final_stage) break;
  }
  rep.radius_scale = scale_target;
  out.packing.position = std::move(position);
  out.packing.radius.resize(n);
  for (size_t k = 0; k < n; ++k) out.packing.radius[k] = scale_target * radius[k];
  out.packing.material.assign(n, o.material);
  rep.porosity = porosity(out.packing, region);
  return out;
}

}  // namespace porescale

#include "scene/scene_particles.h"

#include <fmt/format.h>

#include <filesystem>

#include "build/packing.h"
#include "build/particle_file.h"

namespace porescale {
namespace {

std::string resolve(const std::string& base, const std::string& file) {
  if (file.empty() || std::filesystem::path(file).is_absolute() || base.empty()) return file;
  return (std::filesystem::path(base) / file).string();
}

int scene_material(const TomlTable& t, const Simulation& sim) {
  if (!t.has("material")) {
    if (sim.materials().size() == 1) return 0;
    t.fail("material", "required when the scene has more than one [[material]]");
  }
  const int m = sim.materials().find(t.string("material"));
  if (m < 0) t.fail("material", "no [[material]] of this name");
  return m;
}

BoxRegion read_box(const TomlTable& t) {
  BoxRegion b;
  b.lo = t.vector("min", dim::length);
  b.hi = t.vector("max", dim::length);
  t.require((b.hi - b.lo).minCoeff() > 0, "max", "every component must exceed the one of 'min'");
  return b;
}

SizeDistribution read_sizes(const TomlTable& t) {
  const bool mono = t.has("diameter"), uni = t.has("diameter_min") || t.has("diameter_max"), list = t.has("diameters");
  if (mono + uni + list != 1)
    t.fail("diameter", "give exactly one of 'diameter' (mono), 'diameter_min' + 'diameter_max' (uniform) or 'diameters' + 'fractions'");
  if (mono) {
    const double d = t.quantity("diameter", dim::length);
    t.require(d > 0, "diameter", "must be > 0");
    return SizeDistribution::mono(d);
  }
  if (uni) {
    const double a = t.quantity("diameter_min", dim::length), b = t.quantity("diameter_max", dim::length);
    t.require(a > 0, "diameter_min", "must be > 0");
    t.require(b >= a, "diameter_max", "must be >= diameter_min");
    return SizeDistribution::uniform(a, b);
  }
  const std::vector<double> d = t.quantities("diameters", dim::length);
  const std::vector<double> f = t.quantities("fractions", dim::none);
  t.require(f.size() == d.size(), "fractions", fmt::format("needs one number fraction per diameter ({})", d.size()));
  for (double x : d) t.require(x > 0, "diameters", "every diameter must be > 0");
  double sum = 0;
  for (double x : f) {
    t.require(x >= 0, "fractions", "every fraction must be >= 0");
    sum += x;
  }
  t.require(sum > 0, "fractions", "must not all be zero");
  return SizeDistribution::discrete(d, f);
}

}  // namespace

void add_scene_particles(const TomlTable& t, Simulation& sim, uint64_t seed, const std::string& base_dir) {
  const std::string source = t.string("source");
  const int material = scene_material(t, sim);
  const Vec3 velocity = t.vector("velocity", dim::velocity, Vec3::Zero());
  PackingSpec spec;
  if (source == "lattice") {
    const std::string name = t.string("lattice", "fcc");
    LatticeType type;
    try {
      type = lattice_type_from_name(name);
    } catch (const Error& e) {
      t.fail("lattice", e.what());
    }
    const double radius = t.quantity("radius", dim::length);
    t.require(radius > 0, "radius", "must be > 0");
    LatticeOptions o;
    o.spacing = t.quantity("spacing", dim::length, 0.0);
    t.require(o.spacing == 0 || o.spacing >= 2 * radius, "spacing", "must be >= 2 radius (nearest-neighbour distance)");
    o.jitter = t.quantity("jitter", dim::length, 0.0);
    t.require(o.jitter >= 0, "jitter", "must be >= 0");
    o.seed = seed;
    const BoxRegion box = read_box(t);
    spec = lattice_packing(type, box.lo, box.hi - box.lo, radius, o, material);
  } else if (source == "random") {
    const std::string region_kind = t.string("region");
    Region region;
    if (region_kind == "box") {
      region = read_box(t);
    } else if (region_kind == "cylinder") {
      CylinderRegion c;
      c.base = t.vector("base", dim::length);
      c.radius = t.quantity("radius", dim::length);
      t.require(c.radius > 0, "radius", "must be > 0");
      c.height = t.quantity("height", dim::length);
      t.require(c.height > 0, "height", "must be > 0");
      region = c;
    } else {
      t.fail("region", "must be \"box\" or \"cylinder\"");
    }
    const SizeDistribution sizes = read_sizes(t);
    RandomPackingOptions o;
    o.porosity = t.quantity("porosity", dim::none);
    t.require(o.porosity > 0 && o.porosity < 1, "porosity", "must be in (0, 1)");
    o.count = t.integer("count", 0);
    t.require(o.count >= 0, "count", "must be > 0 (or absent: from the region volume and porosity)");
    o.seed = seed;
    o.material = material;
    try {
      spec = random_packing(region, sizes, o).packing;
    } catch (const Error& e) {
      t.fail("porosity", e.what());
    }
  } else if (source == "file") {
    const std::string file = resolve(base_dir, t.string("file"));
    spec = to_packing(read_particle_file(file), sim.materials(), material);
  } else {
    t.fail("source", "must be \"lattice\", \"random\" or \"file\"");
  }
  t.finish();
  if (spec.size() == 0) throw Error(fmt::format("{}: the [particles] section produced no particles", t.where()));
  const size_t first = add_to_store(spec, sim.particles(), sim.materials());
  for (size_t k = first; k < sim.particles().size(); ++k) {
    sim.particles().velocity[k] = velocity;
    sim.particles().velocity_predicted[k] = velocity;
  }
}

}  // namespace porescale

#include "scene/scene_particles.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pack/packing.h"
#include "pack/particle_file.h"
#include "porelab/h5.h"

namespace porescale {
namespace {

std::string resolve(const std::string& base, const std::string& file) {
  if (file.empty() || std::filesystem::path(file).is_absolute() || base.empty()) return file;
  return (std::filesystem::path(base) / file).string();
}

int scene_material(const porelab::TomlTable& t, const Simulation& sim) {
  if (!t.has("material")) {
    if (sim.materials().size() == 1) return 0;
    t.fail("material", "required when the scene has more than one [[material]]");
  }
  const int m = sim.materials().find(t.string("material"));
  if (m < 0) t.fail("material", "no [[material]] of this name");
  return m;
}

BoxRegion read_box(const porelab::TomlTable& t) {
  BoxRegion b;
  b.lo = t.vector("min", porelab::dim::length);
  b.hi = t.vector("max", porelab::dim::length);
  t.require((b.hi - b.lo).minCoeff() > 0, "max", "every component must exceed the one of 'min'");
  return b;
}

SizeDistribution read_sizes(const porelab::TomlTable& t) {
  const bool mono = t.has("diameter"), uni = t.has("diameter_min") || t.has("diameter_max"), list = t.has("diameters");
  if (mono + uni + list != 1)
    t.fail("diameter", "give exactly one of 'diameter' (mono), 'diameter_min' + 'diameter_max' (uniform) or 'diameters' + 'fractions'");
  if (mono) {
    const double d = t.quantity("diameter", porelab::dim::length);
    t.require(d > 0, "diameter", "must be > 0");
    return SizeDistribution::mono(d);
  }
  if (uni) {
    const double a = t.quantity("diameter_min", porelab::dim::length), b = t.quantity("diameter_max", porelab::dim::length);
    t.require(a > 0, "diameter_min", "must be > 0");
    t.require(b >= a, "diameter_max", "must be >= diameter_min");
    return SizeDistribution::uniform(a, b);
  }
  const std::vector<double> d = t.quantities("diameters", porelab::dim::length);
  const std::vector<double> f = t.quantities("fractions", porelab::dim::none);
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

// The distribution with every diameter times `factor`.
SizeDistribution scaled(const SizeDistribution& s, double factor) {
  switch (s.kind()) {
    case SizeDistribution::Kind::mono:
      return SizeDistribution::mono(factor * s.min_diameter());
    case SizeDistribution::Kind::uniform:
      return SizeDistribution::uniform(factor * s.min_diameter(), factor * s.max_diameter());
    case SizeDistribution::Kind::discrete:
      break;
  }
  std::vector<double> d = s.diameters();
  for (auto& x : d) x *= factor;
  return SizeDistribution::discrete(d, s.fractions());
}

// Rows of an N x C dataset of frame `g`, checked against the frame's particle count.
std::vector<double> frame_rows(const porelab::h5::Group& g, const std::string& name, size_t n, size_t cols) {
  std::vector<hsize_t> d;
  std::vector<double> v = g.read<double>(name, &d);
  const bool ok = cols == 1 ? (d.size() == 1 && d[0] == n) : (d.size() == 2 && d[0] == n && d[1] == cols);
  if (!ok) throw Error(fmt::format("dataset '{}/{}' does not have {} x {} values", g.where(), name, n, cols));
  return v;
}

// One frame of an earlier run (io/output.h layout), as stored: material indices of that run.
struct FrameState {
  long count = 0;                         // frames in the file
  std::string name;                       // frames/<name> that was read
  std::vector<std::string> run_materials;  // the file's root `materials` list
  std::vector<int32_t> run_material;      // per particle, index into run_materials
  PackingSpec spec;                       // positions, radii; materials filled by read_frame
  std::vector<Vec3> velocity, angular_velocity;
  std::vector<Quat> orientation;
  std::vector<int64_t> id;
};

// Reads frame `frame` (negative: from the end) of `file`; false (with s.count set) when the file
// has no such frame.  Throws Error on an unreadable file or a layout that is not RunWriter's.
bool read_frame_file(const std::string& file, long frame, FrameState& s) {
  const porelab::h5::File f = porelab::h5::File::open(file);
  if (!f.exists("frames")) throw Error("no 'frames' group (not a porescale run.h5?)");
  const porelab::h5::Group frames = f.group("frames");
  const std::vector<std::string> names = frames.children();  // zero-padded: name order is frame order
  s.count = static_cast<long>(names.size());
  const long k = frame < 0 ? s.count + frame : frame;
  if (k < 0 || k >= s.count) return false;
  s.name = names[static_cast<size_t>(k)];
  const porelab::h5::Group g = frames.group(s.name);
  const std::vector<double> radius = g.read<double>("radius");
  const size_t n = radius.size();
  const std::vector<double> x = frame_rows(g, "position", n, 3), v = frame_rows(g, "velocity", n, 3),
                            w = frame_rows(g, "angular_velocity", n, 3), q = frame_rows(g, "orientation", n, 4);
  s.id = g.read<int64_t>("id");
  s.run_material = g.read<int32_t>("material");
  if (s.id.size() != n || s.run_material.size() != n)
    throw Error(fmt::format("frame {}: 'id' and 'material' must have one value per particle ({})", s.name, n));
  s.run_materials = f.read_strings("materials");
  for (size_t p = 0; p < n; ++p) {
    s.spec.position.emplace_back(x[3 * p], x[3 * p + 1], x[3 * p + 2]);
    s.spec.radius.push_back(radius[p]);
    s.velocity.emplace_back(v[3 * p], v[3 * p + 1], v[3 * p + 2]);
    s.angular_velocity.emplace_back(w[3 * p], w[3 * p + 1], w[3 * p + 2]);
    if (!(s.spec.position.back().allFinite() && std::isfinite(radius[p]) && radius[p] > 0 && s.velocity.back().allFinite() &&
          s.angular_velocity.back().allFinite()))
      throw Error(fmt::format("frame {}: particle {} has a non-finite position, radius or velocity, or a radius <= 0", s.name, s.id[p]));
    Quat o(q[4 * p], q[4 * p + 1], q[4 * p + 2], q[4 * p + 3]);
    const double norm = o.norm();
    if (!(std::abs(norm - 1.0) < 1e-6))
      throw Error(fmt::format("frame {}: orientation of particle {} is not a unit quaternion (norm {:.6g})", s.name, s.id[p], norm));
    if (std::abs(norm - 1.0) > 1e-12) o.normalize();  // a stored unit quaternion is kept bit for bit
    s.orientation.push_back(o);
  }
  return true;
}

// The frame's particles with their material indices mapped by name to this scene's materials;
// every failure names the scene key and the run file.
FrameState read_frame(const porelab::TomlTable& t, const std::string& file, long frame, const MaterialTable& materials) {
  FrameState s;
  bool found = false;
  try {
    found = read_frame_file(file, frame, s);
  } catch (const Error& e) {
    t.fail("file", fmt::format("cannot read a frame of '{}': {}", file, e.what()));
  }
  if (!found) {
    if (s.count == 0) t.fail("frame", fmt::format("'{}' holds no frames", file));
    t.fail("frame", fmt::format("'{}' has {} frames: expected 0 .. {}, or -{} .. -1 counting from the end", file, s.count, s.count - 1, s.count));
  }
  std::string known;
  for (const auto& m : materials.all()) known += (known.empty() ? "" : ", ") + m.name;
  std::vector<int> map(s.run_materials.size(), -1);
  for (size_t p = 0; p < s.run_material.size(); ++p) {
    const int32_t m = s.run_material[p];
    if (m < 0 || static_cast<size_t>(m) >= s.run_materials.size())
      t.fail("file", fmt::format("'{}' frame {}: particle {} has material index {}, but the file's 'materials' list has {} names", file,
                                 s.name, s.id[p], m, s.run_materials.size()));
    int& to = map[static_cast<size_t>(m)];
    if (to < 0) {
      to = materials.find(s.run_materials[static_cast<size_t>(m)]);
      if (to < 0)
        t.fail("file", fmt::format("'{}' frame {}: material '{}' of the earlier run is not a [[material]] of this scene (this scene has: {})",
                                   file, s.name, s.run_materials[static_cast<size_t>(m)], known));
    }
    s.spec.material.push_back(to);
  }
  return s;
}

}  // namespace

ParticleFileLabels add_scene_particles(const porelab::TomlTable& t, Simulation& sim, uint64_t seed, const std::string& base_dir) {
  ParticleFileLabels labels;
  const std::string source = t.string("source");
  if (source == "frame") {
    // materials and velocities come from the frame; a scene-wide override would silently lose them
    for (const char* key : {"material", "velocity"})
      if (t.has(key)) t.fail(key, "not allowed with source = \"frame\": the frame's values are used (materials mapped by name)");
    const std::string file = resolve(base_dir, t.string("file"));
    const long frame = t.integer("frame", -1);
    t.finish();
    FrameState s = read_frame(t, file, frame, sim.materials());
    if (s.spec.size() == 0) throw Error(fmt::format("{}: frame {} of '{}' holds no particles", t.where(), frame, file));
    ParticleStore& P = sim.particles();
    const bool keep_ids = P.size() == 0;
    const size_t first = add_to_store(s.spec, P, sim.materials());
    int64_t next_id = P.next_id();
    for (size_t k = 0; k < s.spec.size(); ++k) {
      const size_t p = first + k;
      P.velocity[p] = s.velocity[k];
      P.angular_velocity[p] = s.angular_velocity[k];
      P.orientation[p] = s.orientation[k];
      if (keep_ids) {
        P.id[p] = s.id[k];
        next_id = std::max(next_id, s.id[k] + 1);
      }
    }
    P.set_next_id(next_id);
    return labels;
  }
  const Vec3 velocity = t.vector("velocity", porelab::dim::velocity, Vec3::Zero());
  PackingSpec spec;
  ParticleFile particles;
  if (source == "lattice") {
    const std::string name = t.string("lattice", "fcc");
    LatticeType type;
    try {
      type = lattice_type_from_name(name);
    } catch (const Error& e) {
      t.fail("lattice", e.what());
    }
    const double radius = t.quantity("radius", porelab::dim::length);
    t.require(radius > 0, "radius", "must be > 0");
    LatticeOptions o;
    o.spacing = t.quantity("spacing", porelab::dim::length, 0.0);
    t.require(o.spacing == 0 || o.spacing >= 2 * radius, "spacing", "must be >= 2 radius (nearest-neighbour distance)");
    o.jitter = t.quantity("jitter", porelab::dim::length, 0.0);
    t.require(o.jitter >= 0, "jitter", "must be >= 0");
    o.seed = seed;
    const BoxRegion box = read_box(t);
    spec = lattice_packing(type, box.lo, box.hi - box.lo, radius, o, scene_material(t, sim));
  } else if (source == "random") {
    const std::string region_kind = t.string("region");
    Region region;
    if (region_kind == "box") {
      region = read_box(t);
    } else if (region_kind == "cylinder") {
      CylinderRegion c;
      c.base = t.vector("base", porelab::dim::length);
      c.radius = t.quantity("radius", porelab::dim::length);
      t.require(c.radius > 0, "radius", "must be > 0");
      c.height = t.quantity("height", porelab::dim::length);
      t.require(c.height > 0, "height", "must be > 0");
      region = c;
    } else {
      t.fail("region", "must be \"box\" or \"cylinder\"");
    }
    SizeDistribution sizes = read_sizes(t);
    // Agglomerates built on these spheres reach past them (an HCP agglomerate of lattice size D
    // reaches 1.25 D/2, pack/agglomerate.h): the packer places envelopes of envelope_scale x the
    // diameter, the spheres keep the given diameter (times the packer's common radius scale).
    const double envelope = t.quantity("envelope_scale", porelab::dim::none, 1.0);
    t.require(envelope >= 1.0 && envelope <= 4.0, "envelope_scale", "must be in [1, 4]");
    if (envelope != 1.0) sizes = scaled(sizes, envelope);
    RandomPackingOptions o;
    o.porosity = t.quantity("porosity", porelab::dim::none);
    t.require(o.porosity > 0 && o.porosity < 1, "porosity", "must be in (0, 1)");
    o.count = t.integer("count", 0);
    t.require(o.count >= 0, "count", "must be > 0 (or absent: from the region volume and porosity)");
    o.initial_solid_fraction = t.quantity("initial_solid_fraction", porelab::dim::none, o.initial_solid_fraction);
    t.require(o.initial_solid_fraction > 0 && o.initial_solid_fraction <= 0.35, "initial_solid_fraction",
              "must be in (0, 0.35] (random sequential insertion jams near 0.38)");
    o.seed = seed;
    o.material = scene_material(t, sim);
    try {
      spec = random_packing(region, sizes, o).packing;
    } catch (const Error& e) {
      t.fail("porosity", e.what());
    }
    for (auto& r : spec.radius) r /= envelope;
  } else if (source == "file") {
    const std::string file = resolve(base_dir, t.string("file"));
    try {
      particles = read_particle_file(file);
    } catch (const Error& e) {
      t.fail("file", e.what());
    }
    if (!particles.velocity.empty() && t.has("velocity"))
      t.fail("velocity", fmt::format("not allowed with a particle file that has velocity columns ('{}', line {})", file, particles.header_line));
    // a file with a material column names each sphere's material; `material` is then optional
    const int material = particles.has_material() && !t.has("material") ? 0 : scene_material(t, sim);
    try {
      spec = to_packing(particles, sim.materials(), material);
    } catch (const Error& e) {
      t.fail("file", e.what());
    }
  } else {
    t.fail("source", "must be \"lattice\", \"random\", \"file\" or \"frame\"");
  }
  t.finish();
  if (spec.size() == 0) throw Error(fmt::format("{}: the [particles] section produced no particles", t.where()));
  ParticleStore& P = sim.particles();
  const size_t first = add_to_store(spec, P, sim.materials());
  for (size_t k = first; k < P.size(); ++k) {
    P.velocity[k] = velocity;
  }
  if (source != "file") return labels;
  // the file's optional columns
  bool clamps = false;
  for (size_t k = 0; k < particles.size(); ++k) {
    const size_t p = first + k;
    if (!particles.velocity.empty()) P.velocity[p] = particles.velocity[k];
    if (!particles.angular_velocity.empty()) P.angular_velocity[p] = particles.angular_velocity[k];
    if (!particles.orientation.empty()) P.orientation[p] = particles.orientation[k];
    if (!particles.fixed.empty()) {
      P.fixed[p] |= particles.fixed[k];
      clamps = clamps || particles.fixed[k];
    }
  }
  if (clamps) P.zero_clamped_velocities();
  labels.file = particles.path;
  labels.has_group_column = particles.has_group();
  labels.group = particles.group;
  for (size_t k = 0; k < particles.size(); ++k) labels.id.push_back(P.id[first + k]);
  return labels;
}

}  // namespace porescale

#include "scene/scene.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "scene/scene_bonds.h"
#include "contact/contact_law.h"
#include "lab/lab_test.h"
#include "scene/scene_groups.h"
#include "scene/scene_particles.h"
#include "porelab/sha256.h"
#include "porelab/text_file.h"
#include "porelab/toml_reader.h"

namespace porescale {
namespace {

void read_run(const porelab::TomlTable& t, Scene& scene, Simulation& sim, bool has_test) {
  RunControl& r = scene.run;
  r.name = t.string("name", r.name);
  const long seed = t.integer("seed", 0);
  t.require(seed >= 0, "seed", "must be a non-negative integer");
  r.seed = static_cast<uint64_t>(seed);
  const bool has_steps = t.has("steps"), has_duration = t.has("duration");
  if (has_steps && has_duration) t.fail("duration", "give exactly one of 'steps' and 'duration'");
  if (!has_steps && !has_duration && !has_test) t.fail("steps", "give exactly one of 'steps' and 'duration' (optional only with a [test])");
  if (!has_steps && !has_duration) {
    r.steps = -1;  // the lab test ends the run
  } else if (has_steps) {
    r.steps = t.integer_in("steps", 0, kMaxSteps);
  } else {
    r.duration = t.quantity("duration", porelab::dim::time);
    t.require(r.duration > 0, "duration", "must be > 0");
  }
  EngineSettings& s = sim.settings();
  s.safety = t.quantity("safety", porelab::dim::none, s.safety);
  t.require(s.safety > 0 && s.safety <= 0.5, "safety", "must be in (0, 0.5] (fraction of the contact time scale)");
  s.dt = t.quantity("dt", porelab::dim::time, 0.0);
  t.require(s.dt >= 0, "dt", "must be > 0 (or absent for the automatic step)");
  s.skin = t.quantity("skin", porelab::dim::length, 0.0);
  t.require(s.skin >= 0, "skin", "must be > 0 (or absent: half the mean radius)");
  s.max_overlap_fraction = t.quantity("max_overlap", porelab::dim::none, s.max_overlap_fraction);
  t.require(s.max_overlap_fraction > 0 && s.max_overlap_fraction < 1, "max_overlap", "must be in (0, 1) (fraction of the radius)");
  r.threads = static_cast<int>(t.integer_in("threads", 0, 0, kMaxThreads, "0: all cores"));
  // Density (mass) scaling, as PFC's: masses and inertias x S, so the time step grows by sqrt(S);
  // only for quasi-static tests (the inertial number grows by sqrt(S) at the same loading rate;
  // `porescale accuracy --lab` shows what it costs).  Weight scales too.
  r.density_scale = t.quantity("density_scale", porelab::dim::none, 1.0);
  t.require(r.density_scale >= 1 && r.density_scale <= 1e12, "density_scale", "must be in [1, 1e12] (multiplies every material's density; 1: none)");
  s.sort_interval = static_cast<int>(t.integer_in("sort_interval", s.sort_interval, 0, 1'000'000'000, "neighbour builds between re-sorts; 0: never"));
  t.finish();
}

void read_output(const porelab::TomlTable& t, RunControl& r) {
  r.frames = t.integer_in("frames", r.frames, 0, 1'000'000);
  r.frame_every = t.integer_in("frame_every", 0, 0, kMaxSteps, "steps");
  r.series_every = t.integer_in("series_every", 0, 0, kMaxSteps, "steps");
  r.checkpoint_every = t.integer_in("checkpoint_every", 0, 0, kMaxSteps, "steps");
  t.finish();
}

void read_material(const porelab::TomlTable& t, Simulation& sim, double density_scale) {
  Material m;
  m.name = t.string("name");
  t.require(sim.materials().find(m.name) < 0, "name", "a material of this name already exists");
  m.density = t.quantity("density", porelab::dim::density);
  t.require(m.density > 0 && m.density <= 1e5, "density", "must be in (0, 1e5] kg/m^3");
  m.density *= density_scale;
  m.youngs = t.quantity("youngs", porelab::dim::pressure);
  t.require(m.youngs > 0 && m.youngs <= 1e13, "youngs", "must be in (0, 1e13] Pa (Young's modulus; the contact modulus E_c for the linear law)");
  m.poisson = t.quantity("poisson", porelab::dim::none, 0.25);
  t.require(m.poisson >= 0 && m.poisson < 0.5, "poisson", "must be in [0, 0.5)");
  m.friction = t.quantity("friction", porelab::dim::none, 0.5);
  t.require(m.friction >= 0 && m.friction <= 1e3, "friction", "must be in [0, 1000]");
  m.restitution = t.quantity("restitution", porelab::dim::none, 0.5);
  t.require(m.restitution > 0 && m.restitution <= 1, "restitution", "must be in (0, 1]");
  m.stiffness_ratio = t.quantity("stiffness_ratio", porelab::dim::none, 1.0);
  t.require(m.stiffness_ratio >= 0 && m.stiffness_ratio <= 1e3, "stiffness_ratio", "must be in [0, 1000] (k_T / k_N, linear law)");
  // the contact law's own coefficients ([contact] is read first)
  for (const MaterialKey& k : sim.contact_law().material_keys()) {
    const double v = t.quantity(k.key, porelab::dim::none, k.fallback);
    t.require(v >= k.lo && v <= k.hi, k.key, fmt::format("must be in [{:g}, {:g}] ({}; law '{}')", k.lo, k.hi, k.meaning, sim.contact_law().name()));
    m.model[k.key] = v;
  }
  t.finish();
  sim.materials().add(m);
}

int material_by_name(const porelab::TomlTable& t, const std::string& key, const Simulation& sim) {
  if (!t.has(key)) {
    if (sim.materials().size() == 1) return 0;
    t.fail(key, "required when the scene has more than one material");
  }
  const std::string name = t.string(key);
  const int m = sim.materials().find(name);
  if (m < 0) t.fail(key, "no [[material]] of this name");
  return m;
}

Vec3 unit_vector(const porelab::TomlTable& t, const std::string& key) {
  const Vec3 n = t.vector(key, porelab::dim::none);
  t.require(n.norm() > 0, key, "must be a non-zero direction");
  return n.normalized();
}

void read_wall(const porelab::TomlTable& t, Simulation& sim, size_t index) {
  const std::string type = t.string("type");
  std::unique_ptr<Wall> wall;
  if (type == "plane") {
    auto p = std::make_unique<PlaneWall>(t.vector("point", porelab::dim::length), unit_vector(t, "normal"));
    if (t.has("size")) {
      const std::vector<double> size = t.quantities("size", porelab::dim::length);
      t.require(size.size() == 2 && size[0] > 0 && size[1] > 0, "size", "expected two positive lengths [along axis, across]");
      const Vec3 axis = unit_vector(t, "axis");
      t.require(std::abs(axis.dot(p->normal())) < 0.999, "axis", "must not be parallel to the normal");
      p->set_rectangle(axis, 0.5 * size[0], 0.5 * size[1]);
    } else if (t.has("disk_radius")) {
      const double r = t.quantity("disk_radius", porelab::dim::length);
      t.require(r > 0, "disk_radius", "must be > 0");
      p->set_disk(r);
    }
    wall = std::move(p);
  } else if (type == "cylinder") {
    const double radius = t.quantity("radius", porelab::dim::length);
    t.require(radius > 0, "radius", "must be > 0");
    const double length = t.quantity("length", porelab::dim::length, 0.0);
    t.require(length >= 0, "length", "must be > 0 (or absent: infinite)");
    wall = std::make_unique<CylinderWall>(t.vector("point", porelab::dim::length), unit_vector(t, "axis"), radius,
                                          t.boolean("inside", true), 0.5 * length);
  } else {
    t.fail("type", "must be \"plane\" or \"cylinder\"");
  }
  t.document_default("name", "\"wall<N>\" (N: the wall's index in the scene)");
  wall->name = t.string("name", fmt::format("wall{}", index));
  for (const auto& w : sim.walls())
    if (w->name == wall->name) t.fail("name", "another wall has this name");
  wall->material = material_by_name(t, "material", sim);
  if (t.has("velocity")) {
    wall->velocity = t.vector("velocity", porelab::dim::velocity);
    wall->control = WallControl::velocity;
  }
  if (t.has("normal_velocity")) {
    wall->normal_velocity = t.quantity("normal_velocity", porelab::dim::velocity);
    wall->control = WallControl::velocity;
  }
  if (auto servo = t.optional_table("servo")) {
    t.require(wall->control == WallControl::fixed, "servo", "a servo wall cannot also have a prescribed velocity");
    ServoSettings& s = wall->servo;
    if (servo->has("stress") == servo->has("force"))
      servo->fail("stress", "give exactly one of 'stress' (Pa, stress control) and 'force' (N, force control)");
    if (servo->has("stress")) {
      s.target_stress = servo->quantity("stress", porelab::dim::pressure);
      servo->require(s.target_stress > 0, "stress", "must be > 0 (compressive)");
    } else {
      s.target_force = servo->quantity("force", porelab::dim::force);
      servo->require(s.target_force > 0, "force", "must be > 0 (compressive)");
    }
    s.max_velocity = servo->quantity("max_velocity", porelab::dim::velocity);
    servo->require(s.max_velocity > 0, "max_velocity", "must be > 0");
    s.gain_factor = servo->quantity("gain_factor", porelab::dim::none, s.gain_factor);
    s.integral_factor = servo->quantity("integral_factor", porelab::dim::none, s.integral_factor);
    servo->require(s.integral_factor >= 0 && s.integral_factor < 0.5, "integral_factor", "must be in [0, 0.5) (0: proportional servo)");
    servo->require(s.gain_factor > 0 && s.gain_factor <= 1, "gain_factor", "must be in (0, 1]");
    s.gain = servo->quantity("gain", s.target_force > 0 ? porelab::Dimension{{0, -1, 1, 0}} : porelab::Dimension{{2, -1, 1, 0}}, 0.0);
    servo->require(s.gain >= 0, "gain", "must be > 0 (m/(s Pa), or m/(s N) with 'force') or absent for the automatic gain");
    servo->finish();
    wall->control = WallControl::servo;
  }
  t.finish();
  sim.add_wall(std::move(wall));
}

}  // namespace

Scene load_scene(const std::string& path, Simulation& sim) { return load_scene_text(porelab::read_text_file(path, "scene file"), path, sim); }

Scene load_scene_text(const std::string& text, const std::string& path, Simulation& sim) {
  Scene scene;
  scene.path = path;
  scene.text = text;
  const toml::value root = porelab::parse_toml(text, path);
  const porelab::TomlTable top(root, path, "");
  read_run(top.table("run"), scene, sim, top.has("test"));
  if (auto out = top.optional_table("output")) read_output(*out, scene.run);
  if (auto g = top.optional_table("gravity")) {
    sim.settings().gravity = g->vector("acceleration", porelab::dim::acceleration);
    sim.settings().gravity_on = true;
    g->finish();
  }
  if (auto d = top.optional_table("damping")) {
    sim.settings().local_damping = d->quantity("local", porelab::dim::none);
    d->require(sim.settings().local_damping >= 0 && sim.settings().local_damping < 1, "local", "must be in [0, 1) (Cundall coefficient)");
    d->finish();
  }
  {
    const porelab::TomlTable c = top.table("contact");
    const std::string law = c.string("law");
    const std::vector<std::string> laws = ContactLawRegistry::instance().names();
    c.document_constraint("law", fmt::format("one of {}", fmt::join(laws, ", ")));
    try {
      sim.set_contact_law(law);
    } catch (const Error& e) {
      c.fail("law", e.what());
    }
    sim.settings().limit_damping = c.boolean("limit_damping", false);
    c.finish();
  }
  const auto materials = top.tables("material");
  if (materials.empty()) throw Error(fmt::format("{}: at least one [[material]] is required", path));
  for (const auto& m : materials) read_material(m, sim, scene.run.density_scale);
  const std::string base = std::filesystem::path(path).parent_path().string();
  const ParticleFileLabels labels = add_scene_particles(top.table("particles"), sim, scene.run.seed, base);
  size_t k = 0;
  for (const auto& w : top.tables("wall")) read_wall(w, sim, k++);
  if (auto b = top.optional_table("bonds")) read_bonds_section(*b, sim, scene.run.seed);
  read_group_sections(top.tables("group"), sim, labels);
  if (auto t = top.optional_table("test")) {
    const std::string kind = t->string("kind");
    const std::vector<std::string> kinds = LabTestRegistry::instance().kinds();
    t->document_constraint("kind", fmt::format("one of {}", fmt::join(kinds, ", ")));
    t->set_catalogue_section(fmt::format("[test] kind = \"{}\"", kind));
    try {
      scene.test = LabTestRegistry::instance().create(kind);
    } catch (const Error& e) {
      t->fail("kind", e.what());
    }
    scene.test->configure(*t, sim, scene.run.seed);
  }
  top.finish();
  sim.settings().threads = scene.run.threads;
  return scene;
}

std::string scene_identity(const std::string& text, const std::string& path) {
  toml::value v = porelab::parse_toml(text, path);
  auto& top = v.as_table();
  top.erase("output");
  if (auto it = top.find("run"); it != top.end() && it->second.is_table())
    for (const char* k : {"steps", "duration", "threads"}) it->second.as_table().erase(k);
  return porelab::sha256_hex(toml::format(v));
}

void initialize_scene(const Scene& scene, Simulation& sim) {
  try {
    sim.initialize();
  } catch (const InstabilityError&) {
    throw;
  } catch (const Error& e) {
    const double dt = sim.settings().dt;
    if (dt > 0 && sim.dt_automatic() > 0 && dt > sim.dt_automatic())
      throw Error(fmt::format("{}: [run] key 'dt' = {:.6g} s: {}", scene.path, dt, e.what()));
    throw Error(fmt::format("{}: {}", scene.path, e.what()));
  }
}

void finalize_run_control(RunControl& r, const Simulation& sim, long expected_steps) {
  if (r.duration > 0) {
    const double n = std::ceil(r.duration / sim.dt() - 1e-9);
    if (!(n <= static_cast<double>(kMaxSteps)))
      throw Error(fmt::format("[run] key 'duration' = {:.6g} s: needs {:.3g} steps of {:.4g} s, more than the limit of {:.0e}", r.duration, n,
                              sim.dt(), static_cast<double>(kMaxSteps)));
    r.steps = static_cast<long>(n);
  }
  const long length = r.steps >= 0 ? (expected_steps > 0 ? std::min(r.steps, expected_steps) : r.steps) : std::max(1L, expected_steps);
  if (r.steps < 0) r.steps = std::numeric_limits<long>::max();
  if (r.series_every <= 0) r.series_every = std::max(1L, length / 1000);
  if (r.frame_every <= 0) r.frame_every = r.frames > 0 ? std::max(1L, length / r.frames) : 0;
  if (r.checkpoint_every <= 0) r.checkpoint_every = r.frame_every > 0 ? r.frame_every : length;
}

std::string override_scene_text(const std::string& text, const std::string& dotted_key, const std::string& value) {
  return porelab::override_toml_key(text, dotted_key, value);
}

}  // namespace porescale

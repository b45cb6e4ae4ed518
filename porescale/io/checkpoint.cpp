#include "io/checkpoint.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "bond/bond_io.h"
#include "engine/simulation.h"
#include "porelab/output_dir.h"
#include "wall/wall.h"

#ifndef PORELAB_VERSION
#define PORELAB_VERSION "unknown"
#endif

namespace porescale {
namespace {

constexpr int64_t kFormat = 1;

std::vector<double> to_vector(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

Vec3 vec3_attribute(const porelab::h5::Object& o, const std::string& name) {
  const std::vector<double> v = o.doubles_attribute(name);
  if (v.size() != 3) throw Error(fmt::format("checkpoint: attribute '{}@{}' holds {} values, expected 3", o.where(), name, v.size()));
  return Vec3(v[0], v[1], v[2]);
}

const char* control_name(WallControl c) {
  switch (c) {
    case WallControl::fixed: return "fixed";
    case WallControl::velocity: return "velocity";
    case WallControl::servo: return "servo";
  }
  return "fixed";
}

WallControl control_from(const std::string& s, const std::string& where) {
  if (s == "fixed") return WallControl::fixed;
  if (s == "velocity") return WallControl::velocity;
  if (s == "servo") return WallControl::servo;
  throw Error(fmt::format("checkpoint: '{}': unknown wall control '{}' (fixed, velocity, servo)", where, s));
}

std::string law_name(const Simulation& sim) {
  for (const auto& m : sim.modules())
    if (m.rfind("contact:", 0) == 0) return m.substr(8);
  return "";
}

std::string wall_key(size_t k) { return fmt::format("{:03d}", k); }

void write_group(porelab::h5::Group& c, const Simulation& sim) {
  const ParticleStore& P = sim.particles();
  const size_t n = P.size();
  c.set_attribute("format", kFormat);
  c.set_attribute("porelab_version", std::string(PORELAB_VERSION));
  c.set_attribute("time_s", sim.time());
  c.set_attribute("steps", static_cast<int64_t>(sim.steps()));
  c.set_attribute("dt_s", sim.dt());
  c.set_attribute("contact_law", law_name(sim));
  c.set_attribute("particle_box_lo_m", to_vector(sim.particle_box_lo()));
  c.set_attribute("particle_box_hi_m", to_vector(sim.particle_box_hi()));
  {
    std::vector<std::string> names;
    for (const auto& m : sim.materials().all()) names.push_back(m.name);
    c.write_strings("material_names", names);
  }

  const EngineSettings& s = sim.settings();
  porelab::h5::Group gs = c.create_group("settings");
  gs.set_attribute("gravity_on", static_cast<int64_t>(s.gravity_on));
  gs.set_attribute("gravity_m_per_s2", to_vector(s.gravity));
  gs.set_attribute("local_damping", s.local_damping);
  gs.set_attribute("safety", s.safety);
  gs.set_attribute("dt_s", s.dt);
  gs.set_attribute("skin_m", s.skin);
  gs.set_attribute("max_overlap_fraction", s.max_overlap_fraction);
  gs.set_attribute("max_step_travel", s.max_step_travel);
  gs.set_attribute("sort_interval", static_cast<int64_t>(s.sort_interval));

  porelab::h5::Group gp = c.create_group("particles");
  gp.set_attribute("count", static_cast<int64_t>(n));
  gp.set_attribute("next_id", P.next_id());
  gp.write("position", P.position);
  gp.write("velocity", P.velocity);
  gp.write("angular_velocity", P.angular_velocity);
  gp.write("force", P.force);
  gp.write("torque", P.torque);
  gp.write("orientation_wxyz", P.orientation);
  gp.write("radius", P.radius);
  gp.write("mass", P.mass);
  gp.write("inv_mass", P.inv_mass);
  gp.write("inv_inertia", P.inv_inertia);
  gp.write("material", P.material);
  gp.write("id", P.id);
  gp.write("fixed", P.fixed);
  if (const ParticleGroups* groups = sim.particle_groups()) c.write_strings("group_names", groups->names());
  if (P.has_groups()) {
    gp.write("group_bits", P.group_bits);
    gp.write("interaction_force", P.interaction_force);
    gp.write("initial_position", P.initial_position);
  }
  if (P.has_external_loads()) {
    gp.write("external_force", P.external_force);
    gp.write("external_torque", P.external_torque);
  }

  const PairList& pl = sim.pairs();
  porelab::h5::Group gq = c.create_group("pairs");
  gq.write("i", pl.i);
  gq.write("j", pl.j);
  gq.write("history", pl.history);
  if (!pl.rolling.empty()) gq.write("rolling", pl.rolling);
  gq.write("touching", pl.touching);

  porelab::h5::Group gn = c.create_group("neighbor");
  gn.set_attribute("builds", static_cast<int64_t>(sim.neighbor().builds()));
  gn.write("reference_positions", sim.neighbor().reference_positions());

  if (const BondModel* b = sim.bond_model()) {
    porelab::h5::Group gb = c.create_group("bonds");
    write_bond_state(gb, *b);
  }

  porelab::h5::Group gw = c.create_group("walls");
  gw.set_attribute("count", static_cast<int64_t>(sim.walls().size()));
  for (size_t k = 0; k < sim.walls().size(); ++k) {
    const Wall& w = *sim.walls()[k];
    porelab::h5::Group g = gw.create_group(wall_key(k));
    g.set_attribute("name", w.name);
    g.set_attribute("kind", std::string(w.kind()));
    g.set_attribute("material", static_cast<int64_t>(w.material));
    g.set_attribute("control", std::string(control_name(w.control)));
    if (const auto* plane = dynamic_cast<const PlaneWall*>(&w)) {
      g.set_attribute("point_m", to_vector(plane->point()));
      g.set_attribute("normal", to_vector(plane->normal()));
    } else if (const auto* cyl = dynamic_cast<const CylinderWall*>(&w)) {
      g.set_attribute("point_m", to_vector(cyl->point()));
      g.set_attribute("axis", to_vector(cyl->axis()));
      g.set_attribute("radius_m", cyl->radius());
    } else {
      throw Error(fmt::format("checkpoint: wall '{}' of kind '{}' has no checkpoint support", w.name, w.kind()));
    }
    g.set_attribute("velocity_m_per_s", to_vector(w.velocity));
    g.set_attribute("normal_velocity_m_per_s", w.normal_velocity);
    g.set_attribute("servo_target_stress_Pa", w.servo.target_stress);
    g.set_attribute("servo_target_force_N", w.servo.target_force);
    g.set_attribute("servo_max_velocity_m_per_s", w.servo.max_velocity);
    g.set_attribute("servo_gain_factor", w.servo.gain_factor);
    g.set_attribute("servo_gain_m_per_s_Pa", w.servo.gain);
    g.set_attribute("servo_integral_factor", w.servo.integral_factor);
    g.set_attribute("servo_integral_m_per_s", w.servo_integral);
    g.set_attribute("servo_partner_index", w.servo.partner);
    g.set_attribute("force_N", to_vector(w.force));
    g.set_attribute("normal_force_N", w.normal_force);
    g.set_attribute("stiffness_N_per_m", w.stiffness);
    g.set_attribute("stress_Pa", w.stress);
    g.set_attribute("displacement_m", w.displacement);
    g.set_attribute("moved_since_build_m", w.moved_since_build);
    g.set_attribute("contacts", static_cast<int64_t>(w.contacts));
    g.write("candidates", w.candidates);
    g.write("history", w.history);
    if (!w.rolling.empty()) g.write("rolling", w.rolling);
  }
}

// A wall's restored state, read and checked before anything in the Simulation changes.
struct WallState {
  WallControl control;
  int material;
  Vec3 point, direction;  // plane normal or cylinder axis
  double radius = 0.0;
  Vec3 velocity, force;
  double normal_velocity, normal_force, stiffness, stress, displacement, moved_since_build, servo_integral = 0.0;
  ServoSettings servo;
  int contacts;
  std::vector<uint32_t> candidates;
  std::vector<Vec3> history;
  std::vector<Vec3> rolling;
};

template <class T>
std::vector<T> read_rows(const porelab::h5::Group& g, const std::string& name, size_t rows) {
  std::vector<hsize_t> d;
  std::vector<T> v = g.read<T>(name, &d);
  if (d.size() != 1 || d[0] != rows)
    throw Error(fmt::format("checkpoint: '{}/{}' has {} entries, expected {}", g.where(), name, v.size(), rows));
  return v;
}

std::vector<Vec3> read_vec3_rows(const porelab::h5::Group& g, const std::string& name, size_t rows) {
  std::vector<Vec3> v = g.read_vec3(name);
  if (v.size() != rows) throw Error(fmt::format("checkpoint: '{}/{}' has {} rows, expected {}", g.where(), name, v.size(), rows));
  return v;
}

// The CSR indices of a pair list grouped by i with j ascending, exactly as NeighborSearch::build
// derives them.
void index_pairs(PairList& pl, size_t n) {
  const size_t m = pl.size();
  pl.start.assign(n + 1, 0);
  for (size_t k = 0; k < m; ++k) ++pl.start[pl.i[k] + 1];
  for (size_t a = 0; a < n; ++a) pl.start[a + 1] += pl.start[a];
  pl.as_j_start.assign(n + 1, 0);
  for (size_t k = 0; k < m; ++k) ++pl.as_j_start[pl.j[k] + 1];
  for (size_t a = 0; a < n; ++a) pl.as_j_start[a + 1] += pl.as_j_start[a];
  pl.as_j.resize(m);
  std::vector<uint32_t> fill(pl.as_j_start.begin(), pl.as_j_start.end() - 1);
  for (size_t k = 0; k < m; ++k) pl.as_j[fill[pl.j[k]]++] = static_cast<uint32_t>(k);
}

void same_direction(const Vec3& stored, const Vec3& scene, const std::string& wall, const char* what) {
  if ((stored - scene).norm() > 1e-12)
    throw Error(fmt::format("checkpoint: wall '{}': {} ({}, {}, {}) differs from the scene's ({}, {}, {}); the checkpoint is of another scene",
                            wall, what, stored.x(), stored.y(), stored.z(), scene.x(), scene.y(), scene.z()));
}

void read_group(const porelab::h5::Group& c, Simulation& sim) {
  if (!c.has_attribute("format") || c.int_attribute("format") != kFormat)
    throw Error(fmt::format("checkpoint: '{}' has format {}, this build reads format {}", c.where(),
                            c.has_attribute("format") ? std::to_string(c.int_attribute("format")) : "none", kFormat));
  // --- the scene must match
  const std::string law = c.string_attribute("contact_law"), scene_law = law_name(sim);
  if (scene_law.empty()) throw Error("checkpoint: the simulation has no contact law; build it from the scene before restoring");
  if (law != scene_law)
    throw Error(fmt::format("checkpoint: contact law '{}' in the checkpoint, '{}' in the scene", law, scene_law));
  const std::vector<std::string> mats = c.read_strings("material_names");
  if (static_cast<int>(mats.size()) != sim.materials().size())
    throw Error(fmt::format("checkpoint: {} materials in the checkpoint, {} in the scene", mats.size(), sim.materials().size()));
  for (size_t m = 0; m < mats.size(); ++m)
    if (mats[m] != sim.materials()[static_cast<int>(m)].name)
      throw Error(fmt::format("checkpoint: material {} is '{}' in the checkpoint, '{}' in the scene", m, mats[m],
                              sim.materials()[static_cast<int>(m)].name));

  // --- particles
  const porelab::h5::Group gp = c.group("particles");
  const size_t n = static_cast<size_t>(gp.int_attribute("count"));
  ParticleStore P;
  P.position = read_vec3_rows(gp, "position", n);
  P.velocity = read_vec3_rows(gp, "velocity", n);
  P.angular_velocity = read_vec3_rows(gp, "angular_velocity", n);
  P.force = read_vec3_rows(gp, "force", n);
  P.torque = read_vec3_rows(gp, "torque", n);
  {
    std::vector<hsize_t> d;
    const std::vector<double> q = gp.read<double>("orientation_wxyz", &d);
    if (!(d.size() == 2 && d[0] == n && d[1] == 4) && n > 0)
      throw Error(fmt::format("checkpoint: '{}/orientation_wxyz' is not {} x 4", gp.where(), n));
    P.orientation.resize(n);
    for (size_t p = 0; p < n; ++p) P.orientation[p] = Quat(q[4 * p], q[4 * p + 1], q[4 * p + 2], q[4 * p + 3]);
  }
  P.radius = read_rows<double>(gp, "radius", n);
  P.mass = read_rows<double>(gp, "mass", n);
  P.inv_mass = read_rows<double>(gp, "inv_mass", n);
  P.inv_inertia = read_rows<double>(gp, "inv_inertia", n);
  P.material = read_rows<int32_t>(gp, "material", n);
  P.id = read_rows<int64_t>(gp, "id", n);
  P.fixed = read_rows<uint8_t>(gp, "fixed", n);
  {
    // groups: the names come from the scene and must be the checkpoint's; memberships, loads and
    // reference positions from the checkpoint
    const std::vector<std::string> scene_groups = sim.particle_groups() ? sim.particle_groups()->names() : std::vector<std::string>{};
    const std::vector<std::string> stored = c.exists("group_names") ? c.read_strings("group_names") : std::vector<std::string>{};
    if (stored != scene_groups)
      throw Error(fmt::format("checkpoint: groups [{}] in the checkpoint, [{}] in the scene ([[group]] names, in order)", fmt::join(stored, ", "),
                              fmt::join(scene_groups, ", ")));
    if (gp.exists("group_bits")) {
      P.group_bits = read_rows<uint32_t>(gp, "group_bits", n);
      P.interaction_force = read_vec3_rows(gp, "interaction_force", n);
      P.initial_position = read_vec3_rows(gp, "initial_position", n);
    }
    if (gp.exists("external_force")) {
      P.external_force = read_vec3_rows(gp, "external_force", n);
      P.external_torque = read_vec3_rows(gp, "external_torque", n);
    }
  }
  P.set_next_id(gp.int_attribute("next_id"));
  for (size_t p = 0; p < n; ++p)
    if (P.material[p] < 0 || P.material[p] >= sim.materials().size())
      throw Error(fmt::format("checkpoint: particle {} has material {}, the scene defines {}", P.id[p], P.material[p], sim.materials().size()));

  // --- bonds (bond/bond_io.h)
  if (c.exists("bonds") != (sim.bond_model() != nullptr))
    throw Error(fmt::format("checkpoint: the checkpoint {} bonds, the scene {} [bonds] section", c.exists("bonds") ? "has" : "has no",
                            sim.bond_model() ? "has a" : "has no"));
  BondModel bonds;
  if (c.exists("bonds")) read_bond_state(c.group("bonds"), P, bonds);

  // --- pairs
  const porelab::h5::Group gq = c.group("pairs");
  PairList pl;
  pl.i = gq.read<uint32_t>("i");
  const size_t m = pl.i.size();
  pl.j = read_rows<uint32_t>(gq, "j", m);
  pl.history = read_vec3_rows(gq, "history", m);
  if (gq.exists("rolling")) pl.rolling = read_vec3_rows(gq, "rolling", m);
  const std::vector<uint8_t> touching = read_rows<uint8_t>(gq, "touching", m);
  for (size_t k = 0; k < m; ++k) {
    const bool ordered = pl.i[k] < pl.j[k] && pl.j[k] < n &&
                         (k == 0 || pl.i[k - 1] < pl.i[k] || (pl.i[k - 1] == pl.i[k] && pl.j[k - 1] < pl.j[k]));
    if (!ordered) throw Error(fmt::format("checkpoint: pair {} ({}, {}) breaks the pair list order (i < j < {}, grouped by i, j ascending)", k, pl.i[k], pl.j[k], n));
  }
  index_pairs(pl, n);
  pl.resize_outputs();
  pl.touching = touching;

  // --- neighbour list
  const porelab::h5::Group gn = c.group("neighbor");
  std::vector<Vec3> reference = read_vec3_rows(gn, "reference_positions", n);
  const long builds = static_cast<long>(gn.int_attribute("builds"));

  // --- settings
  const porelab::h5::Group gs = c.group("settings");
  EngineSettings s;
  s.gravity_on = gs.int_attribute("gravity_on") != 0;
  s.gravity = vec3_attribute(gs, "gravity_m_per_s2");
  s.local_damping = gs.double_attribute("local_damping");
  s.safety = gs.double_attribute("safety");
  s.dt = gs.double_attribute("dt_s");
  s.skin = gs.double_attribute("skin_m");
  s.max_overlap_fraction = gs.double_attribute("max_overlap_fraction");
  s.max_step_travel = gs.double_attribute("max_step_travel");
  s.sort_interval = static_cast<int>(gs.int_attribute("sort_interval"));

  // --- walls
  const porelab::h5::Group gw = c.group("walls");
  const size_t nw = static_cast<size_t>(gw.int_attribute("count"));
  if (nw != sim.walls().size())
    throw Error(fmt::format("checkpoint: {} walls in the checkpoint, {} in the scene", nw, sim.walls().size()));
  std::vector<WallState> walls(nw);
  for (size_t k = 0; k < nw; ++k) {
    const Wall& w = *sim.walls()[k];
    const porelab::h5::Group g = gw.group(wall_key(k));
    const std::string name = g.string_attribute("name"), kind = g.string_attribute("kind");
    if (name != w.name || kind != w.kind())
      throw Error(fmt::format("checkpoint: wall {} is '{}' ({}) in the checkpoint, '{}' ({}) in the scene", k, name, kind, w.name, w.kind()));
    WallState& ws = walls[k];
    ws.material = static_cast<int>(g.int_attribute("material"));
    if (ws.material != w.material)
      throw Error(fmt::format("checkpoint: wall '{}' has material {} in the checkpoint, {} in the scene", name, ws.material, w.material));
    ws.control = control_from(g.string_attribute("control"), g.where());
    ws.point = vec3_attribute(g, "point_m");
    if (const auto* plane = dynamic_cast<const PlaneWall*>(&w)) {
      ws.direction = vec3_attribute(g, "normal");
      same_direction(ws.direction, plane->normal(), name, "normal");
    } else if (const auto* cyl = dynamic_cast<const CylinderWall*>(&w)) {
      ws.direction = vec3_attribute(g, "axis");
      same_direction(ws.direction, cyl->axis(), name, "axis");
      ws.radius = g.double_attribute("radius_m");
    } else {
      throw Error(fmt::format("checkpoint: wall '{}' of kind '{}' has no checkpoint support", w.name, w.kind()));
    }
    ws.velocity = vec3_attribute(g, "velocity_m_per_s");
    ws.normal_velocity = g.double_attribute("normal_velocity_m_per_s");
    ws.servo.target_stress = g.double_attribute("servo_target_stress_Pa");
    ws.servo.target_force = g.double_attribute("servo_target_force_N");
    ws.servo.max_velocity = g.double_attribute("servo_max_velocity_m_per_s");
    ws.servo.gain_factor = g.double_attribute("servo_gain_factor");
    ws.servo.gain = g.double_attribute("servo_gain_m_per_s_Pa");
    if (g.has_attribute("servo_integral_factor")) {  // absent in checkpoints written before the PI servo
      ws.servo.integral_factor = g.double_attribute("servo_integral_factor");
      ws.servo_integral = g.double_attribute("servo_integral_m_per_s");
    }
    if (g.has_attribute("servo_partner_index"))  // absent before paired servos
      ws.servo.partner = static_cast<int>(g.int_attribute("servo_partner_index"));
    ws.force = vec3_attribute(g, "force_N");
    ws.normal_force = g.double_attribute("normal_force_N");
    ws.stiffness = g.double_attribute("stiffness_N_per_m");
    ws.stress = g.double_attribute("stress_Pa");
    ws.displacement = g.double_attribute("displacement_m");
    ws.moved_since_build = g.double_attribute("moved_since_build_m");
    ws.contacts = static_cast<int>(g.int_attribute("contacts"));
    ws.candidates = g.read<uint32_t>("candidates");
    for (uint32_t p : ws.candidates)
      if (p >= n) throw Error(fmt::format("checkpoint: wall '{}' lists particle index {}, only {} particles", name, p, n));
    ws.history = g.read_vec3("history");
    if (ws.history.size() != n && !(ws.history.empty() && ws.candidates.empty()))
      throw Error(fmt::format("checkpoint: wall '{}' has history for {} particles, expected {}", name, ws.history.size(), n));
    if (g.exists("rolling")) {
      ws.rolling = g.read_vec3("rolling");
      if (ws.rolling.size() != ws.history.size())
        throw Error(fmt::format("checkpoint: wall '{}' has rolling springs for {} particles, expected {}", name, ws.rolling.size(), ws.history.size()));
    }
  }

  const double time = c.double_attribute("time_s");
  const long steps = static_cast<long>(c.int_attribute("steps"));
  const double dt = c.double_attribute("dt_s");
  const Vec3 box_lo = vec3_attribute(c, "particle_box_lo_m"), box_hi = vec3_attribute(c, "particle_box_hi_m");

  // --- everything read and checked: restore
  sim.settings() = s;
  sim.particles() = std::move(P);
  if (sim.bond_model()) sim.bonds() = std::move(bonds);
  sim.pairs() = std::move(pl);
  sim.neighbor().set_reference_positions(std::move(reference));
  sim.neighbor().set_builds(builds);
  sim.set_particle_box(box_lo, box_hi);
  for (size_t k = 0; k < nw; ++k) {
    Wall& w = *sim.walls()[k];
    WallState& ws = walls[k];
    if (auto* plane = dynamic_cast<PlaneWall*>(&w)) {
      plane->set_point(ws.point);
    } else if (auto* cyl = dynamic_cast<CylinderWall*>(&w)) {
      cyl->set_point(ws.point);
      cyl->set_radius(ws.radius);
    }
    w.control = ws.control;
    w.velocity = ws.velocity;
    w.normal_velocity = ws.normal_velocity;
    w.servo = ws.servo;
    w.force = ws.force;
    w.normal_force = ws.normal_force;
    w.stiffness = ws.stiffness;
    w.stress = ws.stress;
    w.displacement = ws.displacement;
    w.moved_since_build = ws.moved_since_build;
    w.servo_integral = ws.servo_integral;
    w.contacts = ws.contacts;
    w.history = std::move(ws.history);
    w.rolling = std::move(ws.rolling);
  }
  sim.resume(time, steps, dt);
  // resume() re-derives the candidate lists conservatively; the stored ones are the exact lists of
  // the last build, so the wall sums keep their terms and order.
  for (size_t k = 0; k < nw; ++k) sim.walls()[k]->candidates = std::move(walls[k].candidates);
  sim.build_wall_slots();
}

}  // namespace

void write_checkpoint(porelab::h5::File& file, const Simulation& sim) {
  if (!sim.initialized()) throw Error("checkpoint: the simulation is not initialized; nothing to write");
  if (file.exists("checkpoint")) file.remove("checkpoint");
  porelab::h5::Group c = file.create_group("checkpoint");
  write_group(c, sim);
  c.seal();
  file.flush();
}

void write_checkpoint(const std::filesystem::path& path, const Simulation& sim, const std::function<void(porelab::h5::Group&)>& extra) {
  if (!sim.initialized()) throw Error("checkpoint: the simulation is not initialized; nothing to write");
  porelab::TempPath tmp(path);
  porelab::h5::File f = porelab::h5::File::create(tmp.path());
  porelab::h5::Group c = f.create_group("checkpoint");
  write_group(c, sim);
  if (extra) extra(c);
  c.seal();
  f.close();
  tmp.commit();
}

void read_checkpoint(const porelab::h5::File& file, Simulation& sim) {
  if (!file.exists("checkpoint")) throw Error(fmt::format("checkpoint: '{}' holds no checkpoint group", file.path().string()));
  const porelab::h5::Group c = file.group("checkpoint");
  c.verify_seal("checkpoint");
  read_group(c, sim);
}

void read_checkpoint(const std::filesystem::path& path, Simulation& sim) {
  const porelab::h5::File f = porelab::h5::File::open(path, porelab::h5::File::Mode::read);
  read_checkpoint(f, sim);
}

}  // namespace porescale

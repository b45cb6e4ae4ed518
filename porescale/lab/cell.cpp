#include "lab/cell.h"
#include "porelab/toml_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace porescale::lab {
namespace {

PlaneWall* find_plane(Simulation& sim, const std::string& name) {
  for (auto& w : sim.walls())
    if (w->name == name)
      if (auto* p = dynamic_cast<PlaneWall*>(w.get())) return p;
  throw Error(fmt::format("lab cell: the scene has no plane wall '{}'", name));
}

// Makes walls a and b a paired servo (wall/wall.h): one controller on their mean stress, moving
// both at the same speed, so the sample cannot drift between them.
void pair(Simulation& sim, Wall* a, Wall* b) {
  const auto index = [&](const Wall* w) {
    for (size_t k = 0; k < sim.walls().size(); ++k)
      if (sim.walls()[k].get() == w) return static_cast<int>(k);
    throw Error(fmt::format("lab cell: wall '{}' is not in the simulation", w->name));
  };
  a->servo.partner = index(b);
  b->servo.partner = index(a);
}

// PI servo (wall/wall.h): the integral removes the lag behind a sample that keeps deforming.
constexpr double kIntegralFactor = 0.02;

void set_servo(Wall& w, double stress, double max_velocity) {
  if (w.control != WallControl::servo) w.servo_integral = 0.0;
  w.servo.integral_factor = kIntegralFactor;
  w.control = WallControl::servo;
  w.normal_velocity = 0.0;
  w.servo.target_stress = stress;
  w.servo.target_force = 0.0;
  w.servo.max_velocity = max_velocity;
}

void set_fixed(Wall& w) {
  w.control = WallControl::fixed;
  w.normal_velocity = 0.0;
}

template <class Walls>
double mean_stress(const Walls& walls) {
  double force = 0.0, area = 0.0;
  for (const Wall* w : walls) {
    force += w->normal_force;
    area += w->stress_area(Vec3::Zero(), Vec3::Zero());
  }
  return area > 0.0 ? force / area : 0.0;
}

template <class Walls>
double worst_deviation(const Walls& walls, double target) {
  double worst = 0.0;
  for (const Wall* w : walls) worst = std::max(worst, std::abs(w->stress - target) / target);
  return worst;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void Cell::build_platens(Simulation& sim, int material, double z_bottom, double z_top) {
  auto b = std::make_unique<PlaneWall>(Vec3(0, 0, z_bottom), Vec3(0, 0, 1));
  b->name = "platen_bottom";
  b->material = material;
  auto t = std::make_unique<PlaneWall>(Vec3(0, 0, z_top), Vec3(0, 0, -1));
  t->name = "platen_top";
  t->material = material;
  sim.add_wall(std::move(b));
  sim.add_wall(std::move(t));
  attach_platens(sim);
}

void Cell::attach_platens(Simulation& sim) {
  bottom = find_plane(sim, "platen_bottom");
  top = find_plane(sim, "platen_top");
  pair(sim, bottom, top);
}

void Cell::axial_servo(double stress, double max_velocity) {
  set_servo(*bottom, stress, max_velocity);
  set_servo(*top, stress, max_velocity);
}

void Cell::axial_velocity(double speed_each) {
  for (PlaneWall* p : {bottom, top}) {
    p->control = WallControl::velocity;
    p->normal_velocity = speed_each;
  }
}

void Cell::axial_fixed() {
  set_fixed(*bottom);
  set_fixed(*top);
}

double Cell::height() const { return top->point().z() - bottom->point().z(); }
double Cell::axial_force() const { return 0.5 * (top->normal_force + bottom->normal_force); }
double Cell::axial_stress() const { return axial_force() / cross_section(); }

// ---------------------------------------------------------------------------------------------
CylinderCell::CylinderCell(const Vec3& centre, double radius, double height, int segments_theta, int segments_z)
    : centre_(centre), radius_(radius), height_(height), n_theta_(segments_theta), n_z_(segments_z) {}

void CylinderCell::build(Simulation& sim, const CellMaterials& m) {
  build_platens(sim, m.platen, centre_.z(), centre_.z() + height_);
  const double dtheta = 2.0 * M_PI / n_theta_, dz = height_ / n_z_;
  for (int k = 0; k < n_z_; ++k)
    for (int a = 0; a < n_theta_; ++a) {
      auto w = std::make_unique<CylinderWall>(centre_, Vec3(0, 0, 1), radius_, true);
      w->name = fmt::format("membrane_{:02d}_{:02d}", k, a);
      w->material = m.lateral;
      w->set_segment(Vec3(1, 0, 0), -M_PI + a * dtheta, -M_PI + (a + 1) * dtheta, k * dz, (k + 1) * dz, k == 0, k == n_z_ - 1);
      sim.add_wall(std::move(w));
    }
  attach(sim);
}

void CylinderCell::attach(Simulation& sim) {
  attach_platens(sim);
  segments_.clear();
  for (int k = 0; k < n_z_; ++k)
    for (int a = 0; a < n_theta_; ++a) {
      const std::string name = fmt::format("membrane_{:02d}_{:02d}", k, a);
      CylinderWall* found = nullptr;
      for (auto& w : sim.walls())
        if (w->name == name) found = dynamic_cast<CylinderWall*>(w.get());
      if (!found) throw Error(fmt::format("lab cell: the scene has no membrane segment '{}'", name));
      segments_.push_back(found);
    }
}

void CylinderCell::lateral_servo(double stress, double max_velocity) {
  for (CylinderWall* s : segments_) set_servo(*s, stress, max_velocity);
}

void CylinderCell::lateral_fixed() {
  for (CylinderWall* s : segments_) set_fixed(*s);
}

void CylinderCell::update() {
  const double z0 = bottom->point().z() - centre_.z(), dz = height() / n_z_;
  for (int k = 0; k < n_z_; ++k)
    for (int a = 0; a < n_theta_; ++a) segments_[static_cast<size_t>(k * n_theta_ + a)]->set_span(z0 + k * dz, z0 + (k + 1) * dz);
  const double area = cross_section();
  bottom->carried_area = area;
  top->carried_area = area;
}

double CylinderCell::lateral_size() const {
  if (segments_.empty()) return radius_;  // no membrane: the nominal radius
  double sum = 0.0;
  for (const CylinderWall* s : segments_) sum += s->radius();
  return sum / static_cast<double>(segments_.size());
}

double CylinderCell::cross_section() const {
  const double r = lateral_size();
  return M_PI * r * r;
}

double CylinderCell::lateral_stress() const { return mean_stress(segments_); }
double CylinderCell::lateral_deviation(double target) const { return worst_deviation(segments_, target); }

std::vector<double> CylinderCell::radii() const {
  std::vector<double> r;
  for (const CylinderWall* s : segments_) r.push_back(s->radius());
  return r;
}

nlohmann::json CylinderCell::describe() const {
  return {{"shape", "cylinder"}, {"radius_m", radius_}, {"height_m", height_}, {"membrane_segments", {n_theta_, n_z_}}};
}

// ---------------------------------------------------------------------------------------------
BoxCell::BoxCell(const Vec3& lo, const Vec3& hi) : lo_(lo), hi_(hi) {}

void BoxCell::build(Simulation& sim, const CellMaterials& m) {
  build_platens(sim, m.platen, lo_.z(), hi_.z());
  const Vec3 mid = 0.5 * (lo_ + hi_);
  auto add = [&](const char* name, const Vec3& point, const Vec3& normal) {
    auto w = std::make_unique<PlaneWall>(point, normal);
    w->name = name;
    w->material = m.lateral;
    sim.add_wall(std::move(w));
  };
  add("side_x_lo", Vec3(lo_.x(), mid.y(), mid.z()), Vec3(1, 0, 0));
  add("side_x_hi", Vec3(hi_.x(), mid.y(), mid.z()), Vec3(-1, 0, 0));
  add("side_y_lo", Vec3(mid.x(), lo_.y(), mid.z()), Vec3(0, 1, 0));
  add("side_y_hi", Vec3(mid.x(), hi_.y(), mid.z()), Vec3(0, -1, 0));
  attach(sim);
}

void BoxCell::attach(Simulation& sim) {
  attach_platens(sim);
  x_lo = find_plane(sim, "side_x_lo");
  x_hi = find_plane(sim, "side_x_hi");
  y_lo = find_plane(sim, "side_y_lo");
  y_hi = find_plane(sim, "side_y_hi");
  pair(sim, x_lo, x_hi);
  pair(sim, y_lo, y_hi);
}

void BoxCell::lateral_servo(double stress, double max_velocity) {
  for (PlaneWall* w : {x_lo, x_hi, y_lo, y_hi}) set_servo(*w, stress, max_velocity);
}

void BoxCell::lateral_fixed() {
  for (PlaneWall* w : {x_lo, x_hi, y_lo, y_hi}) set_fixed(*w);
}

double BoxCell::length_x() const { return x_hi->point().x() - x_lo->point().x(); }
double BoxCell::length_y() const { return y_hi->point().y() - y_lo->point().y(); }

void BoxCell::update() {
  const double lx = length_x(), ly = length_y(), h = height();
  bottom->carried_area = top->carried_area = lx * ly;
  x_lo->carried_area = x_hi->carried_area = ly * h;
  y_lo->carried_area = y_hi->carried_area = lx * h;
}

double BoxCell::cross_section() const { return length_x() * length_y(); }
double BoxCell::stress_x() const { return 0.5 * (x_lo->normal_force + x_hi->normal_force) / (length_y() * height()); }
double BoxCell::stress_y() const { return 0.5 * (y_lo->normal_force + y_hi->normal_force) / (length_x() * height()); }

double BoxCell::lateral_stress() const {
  const std::vector<const Wall*> w = {x_lo, x_hi, y_lo, y_hi};
  return mean_stress(w);
}

double BoxCell::lateral_deviation(double target) const {
  const std::vector<const Wall*> w = {x_lo, x_hi, y_lo, y_hi};
  return worst_deviation(w, target);
}

double BoxCell::lateral_size() const { return 0.5 * (length_x() + length_y()); }

nlohmann::json BoxCell::describe() const {
  return {{"shape", "cuboid"}, {"lo_m", {lo_.x(), lo_.y(), lo_.z()}}, {"hi_m", {hi_.x(), hi_.y(), hi_.z()}}};
}

ParticleExtent particle_extent(const ParticleStore& P) {
  ParticleExtent e{Vec3::Constant(INFINITY), Vec3::Constant(-INFINITY), Vec3::Zero(), 0.0};
  for (size_t p = 0; p < P.size(); ++p) {
    e.lo = e.lo.cwiseMin(P.position[p] - Vec3::Constant(P.radius[p]));
    e.hi = e.hi.cwiseMax(P.position[p] + Vec3::Constant(P.radius[p]));
  }
  e.centre = Vec3(0.5 * (e.lo.x() + e.hi.x()), 0.5 * (e.lo.y() + e.hi.y()), e.lo.z());
  for (size_t p = 0; p < P.size(); ++p) {
    const Vec3 d = P.position[p] - e.centre;
    e.radius = std::max(e.radius, std::hypot(d.x(), d.y()) + P.radius[p]);
  }
  return e;
}

std::unique_ptr<Cell> read_cell(const porelab::TomlTable& t, const ParticleStore& P, const std::string& shape, bool lateral,
                                std::array<int, 2>& segments) {
  const ParticleExtent e = particle_extent(P);
  if (shape == "cylinder") {
    t.document_default("radius", "the largest distance of a particle's surface from the axis");
    t.document_default("height", "the particles' extent along the axis");
    t.document_default("centre", "the centre of the particles' extent");
    const double radius = t.quantity("radius", porelab::dim::length, e.radius);
    t.require(radius > 0, "radius", "must be > 0");
    const double height = t.quantity("height", porelab::dim::length, e.hi.z() - e.lo.z());
    t.require(height > 0, "height", "must be > 0");
    const Vec3 centre = t.vector("centre", porelab::dim::length, e.centre);
    if (t.has("membrane_segments")) {
      const std::vector<double> n = t.quantities("membrane_segments", porelab::dim::none);
      t.require(n.size() == 2 && n[0] >= 3 && n[1] >= 1 && n[0] <= 10000 && n[1] <= 10000 && n[0] == std::floor(n[0]) &&
                    n[1] == std::floor(n[1]),
                "membrane_segments", "expected [around, along] integers, 3 <= around <= 10000, 1 <= along <= 10000");
      segments = {static_cast<int>(n[0]), static_cast<int>(n[1])};
    }
    return std::make_unique<CylinderCell>(centre, radius, height, segments[0], lateral ? segments[1] : 0);
  }
  Vec3 lo = e.lo, hi = e.hi;
  if (auto b = t.optional_table("box")) {
    lo = b->vector("lo", porelab::dim::length);
    hi = b->vector("hi", porelab::dim::length);
    b->require((hi - lo).minCoeff() > 0, "hi", "must exceed lo in every component");
    b->finish();
  }
  return std::make_unique<BoxCell>(lo, hi);
}

}  // namespace porescale::lab

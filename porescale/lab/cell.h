// Loading cells of the virtual lab: the walls around a sample and what they measure.  Axis z is
// the axial (vertical) direction; two platens (infinite plane walls normal to z) load it, and a
// lateral boundary confines it:
//   CylinderCell  a cylindrical sample (radius R0, height H0) in a segmented servo membrane:
//                 n_theta x n_z inside-cylinder segments (CylinderWall::set_segment), each with
//                 its own radius and stress servo, so the sample can bulge (the seed's 10 x 12
//                 segmented servo walls, section 5.3.2); the rows follow the platens.
//   BoxCell       a cuboid sample between six plane walls: x_lo, x_hi, y_lo, y_hi laterally.
// Measured (compression positive):
//   sigma_a = (N_top + N_bottom) / (2 A)        A the current cross-section (pi R^2 with R the
//                                               area-weighted mean segment radius; L_x L_y)
//   sigma_lat = sum_k N_k / sum_k A_k           over the lateral walls (segments), Pa
//   eps_a = (H0 - H) / H0,  eps_lat = (W0 - W) / W0   W = R (cylinder) or (L_x + L_y)/2 (box)
//   V = A H                                     sample volume between the walls, m^3
// The platens' and lateral walls' stresses use these areas (Wall::carried_area), so their servos
// hold the true stress on the sample.  update() must run before every step (lab tests call it
// from control()).  Opposite walls (the platens; the box's x and y side pairs) are paired servos
// (wall/wall.h): one controller per axis on the pair's mean stress, both walls moving at the same
// speed, so the sample cannot drift between them (two independent servos let a membrane's net
// axial push carry sample and platens along at the servo speed).
// Limits: the platens are frictionless unless their material says otherwise; a segment's
// stress is its own normal force over its own patch, so a membrane holds sigma_3 segment by
// segment, not just on average.
#pragma once
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/simulation.h"
#include "lab/lab_test.h"
#include "wall/wall.h"

namespace porescale::lab {

class Cell {
 public:
  virtual ~Cell() = default;
  virtual const char* shape() const = 0;
  // Adds the walls to sim (names prefixed "platen_", "membrane_", "side_"): the platens of
  // m.platen, the membrane segments or side walls of m.lateral.
  virtual void build(Simulation& sim, const CellMaterials& m) = 0;
  // Finds its walls again in sim by name (after a restart rebuilt the scene).
  virtual void attach(Simulation& sim) = 0;

  // Controls (set before a step; they persist).
  void axial_servo(double stress, double max_velocity);
  void axial_velocity(double speed_each);  // platens approach each other at speed_each, m/s
  void axial_fixed();
  virtual void lateral_servo(double stress, double max_velocity) = 0;
  virtual void lateral_fixed() = 0;
  // Once per step, before it: spans follow the platens, carried areas updated.
  virtual void update() = 0;

  // Measurements (after a step).
  double height() const;                    // platen distance H, m
  double axial_stress() const;              // sigma_a, Pa
  double axial_force() const;               // mean platen normal force, N
  virtual double cross_section() const = 0; // A, m^2
  virtual double lateral_stress() const = 0;  // sigma_lat, Pa
  // Largest |sigma_k - target| / target over the lateral walls (segments), -.
  virtual double lateral_deviation(double target) const = 0;
  virtual double lateral_size() const = 0;  // W, m
  double volume() const { return cross_section() * height(); }
  virtual nlohmann::json describe() const = 0;

  PlaneWall* bottom = nullptr;
  PlaneWall* top = nullptr;

 protected:
  void attach_platens(Simulation& sim);
  void build_platens(Simulation& sim, int material, double z_bottom, double z_top);
};

class CylinderCell final : public Cell {
 public:
  // Sample axis along z through (centre.x, centre.y); base at centre.z; radius, height in m.
  CylinderCell(const Vec3& centre, double radius, double height, int segments_theta, int segments_z);
  const char* shape() const override { return "cylinder"; }
  void build(Simulation& sim, const CellMaterials& m) override;
  void attach(Simulation& sim) override;
  void lateral_servo(double stress, double max_velocity) override;
  void lateral_fixed() override;
  void update() override;
  double cross_section() const override;
  double lateral_stress() const override;
  double lateral_deviation(double target) const override;
  double lateral_size() const override;  // area-weighted mean segment radius
  nlohmann::json describe() const override;
  // Segment radii (m), row-major in z then theta, for the bulge profile.
  std::vector<double> radii() const;
  const std::vector<CylinderWall*>& segments() const { return segments_; }
  int segments_theta() const { return n_theta_; }
  int segments_z() const { return n_z_; }

 private:
  Vec3 centre_;
  double radius_, height_;
  int n_theta_, n_z_;
  std::vector<CylinderWall*> segments_;
};

class BoxCell final : public Cell {
 public:
  BoxCell(const Vec3& lo, const Vec3& hi);
  const char* shape() const override { return "cuboid"; }
  void build(Simulation& sim, const CellMaterials& m) override;
  void attach(Simulation& sim) override;
  void lateral_servo(double stress, double max_velocity) override;
  void lateral_fixed() override;
  void update() override;
  double cross_section() const override;
  double lateral_stress() const override;
  double lateral_deviation(double target) const override;
  double lateral_size() const override;  // (L_x + L_y) / 2
  nlohmann::json describe() const override;
  double length_x() const;
  double length_y() const;
  double stress_x() const;  // mean of the two x walls, Pa
  double stress_y() const;

  PlaneWall* x_lo = nullptr;
  PlaneWall* x_hi = nullptr;
  PlaneWall* y_lo = nullptr;
  PlaneWall* y_hi = nullptr;

 private:
  Vec3 lo_, hi_;
};

// The particles' extent: their bounding box, the centre of its base (the box's xy centre at its
// lowest z) and the largest horizontal distance of a sphere's surface from the vertical axis
// through that centre, m.
struct ParticleExtent {
  Vec3 lo, hi, centre;
  double radius = 0.0;
};
ParticleExtent particle_extent(const ParticleStore& P);

// A lab test's sample cell from its [test] keys: shape = "cylinder" (radius, height, centre;
// default: the particles' extent; membrane_segments = [around, along], default `segments`) or
// "cuboid" (box = {lo, hi}; default: the particles' bounding box).  lateral = false: a cylinder
// with platens only (a UCS).  `segments` returns the cylinder's [around, along].
std::unique_ptr<Cell> read_cell(const porelab::TomlTable& t, const ParticleStore& P, const std::string& shape, bool lateral,
                                std::array<int, 2>& segments);

}  // namespace porescale::lab

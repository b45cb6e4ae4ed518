// Walls: infinite or finite planes and cylinders (particles inside or outside), fixed, moving
// with a prescribed velocity, or stress-controlled by a servo.  Particle-wall contacts go through
// the scene's contact law with the wall as a body of infinite mass and radius (ContactInput).
//
// Stress- and force-controlled walls follow the servo law of wall/servo.h.
//
// Every wall reports, each step: force exerted on it by the particles (N), normal stress
// (compressive > 0, Pa), displacement of its surface towards the particles (m), contact count.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "wall/servo.h"
#include "wall/wall_batch.h"

namespace porescale {

enum class WallControl { fixed, velocity, servo };

// A wall drawn as triangles (for pictures: run.xdmf), nodes in m; triangles index nodes.
struct SurfaceMesh {
  std::vector<Vec3> nodes;
  std::vector<int64_t> triangles;  // 3 node indices per triangle
  size_t size() const { return triangles.size() / 3; }
  void add_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);  // a b c d in order around
};

class Wall {
 public:
  virtual ~Wall() = default;
  virtual const char* kind() const = 0;
  virtual std::unique_ptr<Wall> clone() const = 0;

  // Distance from the wall surface to the particle centre along the contact normal (from the wall
  // towards the particle).  Returns false when the particle is out of the wall's reach (behind it,
  // or beyond the edges of a finite wall).
  virtual bool distance(const Vec3& x, double& dist, Vec3& normal) const = 0;
  // Whether the wall takes the particle (centre x, radius r) as a contact candidate at a neighbour
  // build (true for whole walls).  A wall segment takes the particles that reach into its patch
  // at the build (centre within r of it) and keeps them until the next build.
  virtual bool selects(const Vec3& x, double radius) const { return true; }
  // Velocity of the wall surface at point x, m/s.
  virtual Vec3 surface_velocity(const Vec3& x) const { return velocity; }
  // distance() and surface_velocity() (at the contact point x - dist n) of the candidates
  // [c0, c1) of the batch, particle centres x; unbounded planes run in SIMD lanes.
  virtual void contact_geometry(const Vec3* x, const WallBatch& b, size_t c0, size_t c1) const;
  // Area that carries the stress, m^2; infinite walls use the extent [lo, hi] of the particles.
  virtual double area(const Vec3& lo, const Vec3& hi) const = 0;
  // The area its stress is taken over: carried_area when set (a lab cell sets the sample's current
  // cross-section on its platens), else area().
  double stress_area(const Vec3& lo, const Vec3& hi) const { return carried_area > 0.0 ? carried_area : area(lo, hi); }
  // Moves the surface towards the particles by s (m) and translates it by d (m).
  virtual void advance(double s, const Vec3& d) = 0;
  // Unit direction of the wall's "towards the particles" motion, for plane walls; zero otherwise.
  virtual Vec3 approach_direction() const { return Vec3::Zero(); }
  // Appends the surface as triangles: a finite wall as it is, an infinite one over the box
  // [lo, hi] (the particles' extent with a margin): a plane as the rectangle that covers the box's
  // projection, a cylinder over the box's extent along its axis.  Returns the triangles added.
  virtual size_t surface(const Vec3& lo, const Vec3& hi, SurfaceMesh& mesh) const = 0;

  // Configuration
  std::string name;
  int material = 0;
  WallControl control = WallControl::fixed;
  Vec3 velocity = Vec3::Zero();   // prescribed translation, m/s
  double normal_velocity = 0.0;   // prescribed (or servo) speed towards the particles, m/s
  ServoSettings servo;
  double servo_integral = 0.0;    // I, m/s (PI servo state)
  double carried_area = 0.0;      // m^2; > 0 replaces area() for the stress (set each step by a lab test)

  // Measured each step
  Vec3 force = Vec3::Zero();      // on the wall, N
  double normal_force = 0.0;      // sum of contact normal forces, N
  double stiffness = 0.0;         // sum of contact normal stiffnesses k_N + d_N/dt, N/m
  double stress = 0.0;            // normal_force / area, Pa
  double displacement = 0.0;      // surface displacement towards the particles, m
  double moved_since_build = 0.0; // for the neighbour-list rebuild criterion, m
  int contacts = 0;

  // Contact bookkeeping (owned by the engine): candidate particles and per-particle history (and
  // rolling spring, kept only for a law with a rolling history).
  std::vector<uint32_t> candidates;
  std::vector<Vec3> history;
  std::vector<Vec3> rolling;
};

// Plane through `point` with unit `normal` pointing to the particle side.  Finite when given
// in-plane half extents along two axes (a rectangle) or a disk radius; a particle interacts only
// while its centre projects inside the boundary.
class PlaneWall final : public Wall {
 public:
  PlaneWall(const Vec3& point, const Vec3& normal);
  void set_rectangle(const Vec3& axis_u, double half_u, double half_v);
  void set_disk(double radius);
  const char* kind() const override { return "plane"; }
  std::unique_ptr<Wall> clone() const override { return std::make_unique<PlaneWall>(*this); }
  bool distance(const Vec3& x, double& dist, Vec3& normal) const override;
  Vec3 surface_velocity(const Vec3&) const override { return velocity + normal_velocity * normal_; }
  void contact_geometry(const Vec3* x, const WallBatch& b, size_t c0, size_t c1) const override;
  double area(const Vec3& lo, const Vec3& hi) const override;
  void advance(double s, const Vec3& d) override { point_ += s * normal_ + d; }
  Vec3 approach_direction() const override { return normal_; }
  size_t surface(const Vec3& lo, const Vec3& hi, SurfaceMesh& mesh) const override;
  const Vec3& point() const { return point_; }
  const Vec3& normal() const { return normal_; }
  void set_point(const Vec3& p) { point_ = p; }  // restart: the moved surface

 private:
  Vec3 point_, normal_;
  enum class Bound { none, rectangle, disk } bound_ = Bound::none;
  Vec3 u_ = Vec3::Zero(), v_ = Vec3::Zero();
  double half_u_ = 0, half_v_ = 0, disk_ = 0;
};

// Cylinder of radius R about the axis through `point` along unit `axis`.  inside = true holds
// particles inside (a triaxial membrane or a die); false keeps them outside (a pile or pin).
// Finite when half_length > 0 (measured from `point` along the axis).  Its servo and
// normal_velocity change the radius.
// A segment (set_segment) is the patch theta in [theta_lo, theta_hi) (rad, about the axis, from
// `reference`, a unit vector normal to it) and along-axis coordinate in [span_lo, span_hi) (m,
// from `point`): it selects the particles whose centres lie in the patch at a neighbour build
// (Wall::selects) and carries the stress on its own area R (theta_hi - theta_lo)(span_hi - span_lo).
// A segmented servo membrane (the seed's 10 x 12 servo walls, section 5.3.2) is a set of such
// segments, each with its own radius and servo; the lab test moves the spans with the platens.
class CylinderWall final : public Wall {
 public:
  CylinderWall(const Vec3& point, const Vec3& axis, double radius, bool inside, double half_length = 0.0);
  const char* kind() const override { return inside_ ? "cylinder_inside" : "cylinder_outside"; }
  std::unique_ptr<Wall> clone() const override { return std::make_unique<CylinderWall>(*this); }
  bool distance(const Vec3& x, double& dist, Vec3& normal) const override;
  Vec3 surface_velocity(const Vec3& x) const override;
  double area(const Vec3& lo, const Vec3& hi) const override;
  bool selects(const Vec3& x, double radius) const override;
  size_t surface(const Vec3& lo, const Vec3& hi, SurfaceMesh& mesh) const override;
  void advance(double s, const Vec3& d) override {
    radius_ += inside_ ? -s : s;
    point_ += d;
  }
  // open_lo / open_hi: the segment also selects particles below span_lo / above span_hi (the
  // end rows of a membrane, so that no particle pushed past a platen edge is left unconfined);
  // the area is always that of [span_lo, span_hi).
  void set_segment(const Vec3& reference, double theta_lo, double theta_hi, double span_lo, double span_hi, bool open_lo = false,
                   bool open_hi = false);
  void set_span(double span_lo, double span_hi) {
    span_lo_ = span_lo;
    span_hi_ = span_hi;
  }
  bool segment() const { return segment_; }
  double span_lo() const { return span_lo_; }
  double span_hi() const { return span_hi_; }
  double radius() const { return radius_; }
  const Vec3& point() const { return point_; }
  void set_point(const Vec3& p) { point_ = p; }  // restart: the moved surface
  void set_radius(double r) { radius_ = r; }
  const Vec3& axis() const { return axis_; }
  bool inside() const { return inside_; }

 private:
  Vec3 point_, axis_;
  double radius_;
  bool inside_;
  double half_length_;
  bool segment_ = false;
  Vec3 e1_ = Vec3::Zero(), e2_ = Vec3::Zero();  // theta = atan2(rel . e2, rel . e1)
  double theta_lo_ = 0, theta_hi_ = 0, span_lo_ = 0, span_hi_ = 0;
  bool open_lo_ = false, open_hi_ = false;
};

}  // namespace porescale

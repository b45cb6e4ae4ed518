#include "wall/wall.h"

#include <algorithm>
#include <cmath>

namespace porescale {
namespace {

// A unit vector normal to n.
Vec3 any_normal_to(const Vec3& n) {
  const Vec3 t = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (t - t.dot(n) * n).normalized();
}

// The extent [lo, hi] of the box's corners projected on the unit direction e (from origin o).
void project_box(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& e, double& a, double& b) {
  a = INFINITY;
  b = -INFINITY;
  for (int c = 0; c < 8; ++c) {
    const Vec3 x((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const double s = (x - o).dot(e);
    a = std::min(a, s);
    b = std::max(b, s);
  }
}

constexpr int kCircleSegments = 48;

}  // namespace

void SurfaceMesh::add_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const auto n = static_cast<int64_t>(nodes.size());
  nodes.insert(nodes.end(), {a, b, c, d});
  triangles.insert(triangles.end(), {n, n + 1, n + 2, n, n + 2, n + 3});
}

void Wall::contact_geometry(const Vec3* x, const WallBatch& b, size_t c0, size_t c1) const {
  for (size_t c = c0; c < c1; ++c) {
    const Vec3& xp = x[b.particle[c]];
    double dist = 0.0;
    Vec3 n = Vec3::UnitZ();
    const bool reach = distance(xp, dist, n);
    const Vec3 vs = reach ? surface_velocity(xp - dist * n) : Vec3::Zero();
    b.reach[c] = reach;
    b.dist[c] = reach ? dist : 0.0;
    b.nx[c] = n.x();
    b.ny[c] = n.y();
    b.nz[c] = n.z();
    b.vsx[c] = vs.x();
    b.vsy[c] = vs.y();
    b.vsz[c] = vs.z();
  }
}

void PlaneWall::contact_geometry(const Vec3* x, const WallBatch& b, size_t c0, size_t c1) const {
  if (bound_ != Bound::none) {
    Wall::contact_geometry(x, b, c0, c1);
    return;
  }
  // distance(): (x - point) . n, one-sided; the surface moves as a whole
  const double* X = x->data();
  const double px = point_.x(), py = point_.y(), pz = point_.z();
  const double nx = normal_.x(), ny = normal_.y(), nz = normal_.z();
  const Vec3 vs = surface_velocity(point_);
  const double vx = vs.x(), vy = vs.y(), vz = vs.z();
  const WallBatch B = b;  // a local copy: the flag stores (uint8_t) cannot alias its pointers
#pragma omp simd
  for (size_t c = c0; c < c1; ++c) {
    const size_t q3 = 3 * static_cast<size_t>(B.particle[c]);
    const double dist = ((X[q3] - px) * nx + (X[q3 + 1] - py) * ny) + (X[q3 + 2] - pz) * nz;
    B.reach[c] = dist >= 0.0;
    B.dist[c] = dist;
    B.nx[c] = nx;
    B.ny[c] = ny;
    B.nz[c] = nz;
    B.vsx[c] = vx;
    B.vsy[c] = vy;
    B.vsz[c] = vz;
  }
}

PlaneWall::PlaneWall(const Vec3& point, const Vec3& normal) : point_(point), normal_(normal.normalized()) {}

void PlaneWall::set_rectangle(const Vec3& axis_u, double half_u, double half_v) {
  u_ = (axis_u - axis_u.dot(normal_) * normal_).normalized();
  v_ = normal_.cross(u_);
  half_u_ = half_u;
  half_v_ = half_v;
  bound_ = Bound::rectangle;
}

void PlaneWall::set_disk(double radius) {
  disk_ = radius;
  bound_ = Bound::disk;
}

bool PlaneWall::distance(const Vec3& x, double& dist, Vec3& normal) const {
  const Vec3 rel = x - point_;
  dist = rel.dot(normal_);
  normal = normal_;
  if (dist < 0.0) return false;  // behind the plane: one-sided
  switch (bound_) {
    case Bound::none: return true;
    case Bound::rectangle: return std::abs(rel.dot(u_)) <= half_u_ && std::abs(rel.dot(v_)) <= half_v_;
    case Bound::disk: return (rel - dist * normal_).squaredNorm() <= disk_ * disk_;
  }
  return true;
}

double PlaneWall::area(const Vec3& lo, const Vec3& hi) const {
  switch (bound_) {
    case Bound::rectangle: return 4.0 * half_u_ * half_v_;
    case Bound::disk: return M_PI * disk_ * disk_;
    case Bound::none: break;
  }
  // Infinite plane: the particles' bounding box projected on the plane.
  const Vec3 e = (hi - lo).cwiseMax(0.0);
  const Vec3 n = normal_.cwiseAbs();
  return n.x() * e.y() * e.z() + n.y() * e.x() * e.z() + n.z() * e.x() * e.y();
}

CylinderWall::CylinderWall(const Vec3& point, const Vec3& axis, double radius, bool inside, double half_length)
    : point_(point), axis_(axis.normalized()), radius_(radius), inside_(inside), half_length_(half_length) {}

bool CylinderWall::distance(const Vec3& x, double& dist, Vec3& normal) const {
  const Vec3 rel = x - point_;
  const double along = rel.dot(axis_);
  if (half_length_ > 0.0 && std::abs(along) > half_length_) return false;
  if (segment_) {
    // the nearest point of the patch: on its face (radial contact) or on its edge, so that a
    // sphere beside a segment standing further in touches that segment's edge gradually
    const double u = rel.dot(e1_), v = rel.dot(e2_);
    const double mid = 0.5 * (theta_lo_ + theta_hi_), half = 0.5 * (theta_hi_ - theta_lo_);
    const double offset = std::remainder(std::atan2(v, u) - mid, 2.0 * M_PI);
    const double clamped = std::clamp(offset, -half, half);
    double z = along;
    if (along < span_lo_ && !open_lo_) z = span_lo_;
    if (along > span_hi_ && !open_hi_) z = span_hi_;
    if (clamped != offset || z != along) {
      const double th = mid + clamped;
      const Vec3 p = point_ + z * axis_ + radius_ * (std::cos(th) * e1_ + std::sin(th) * e2_);
      const Vec3 d = x - p;
      dist = d.norm();
      if (dist == 0.0) return false;
      normal = d / dist;
      return true;
    }
  }
  const Vec3 radial = rel - along * axis_;
  const double rho = radial.norm();
  if (rho == 0.0) {
    if (!inside_) return false;
    dist = radius_;
    normal = axis_.unitOrthogonal();
    return true;
  }
  const Vec3 e_r = radial / rho;
  if (inside_) {
    dist = radius_ - rho;
    normal = -e_r;
  } else {
    dist = rho - radius_;
    normal = e_r;
  }
  return dist >= 0.0;
}

Vec3 CylinderWall::surface_velocity(const Vec3& x) const {
  const Vec3 rel = x - point_;
  Vec3 radial = rel - rel.dot(axis_) * axis_;
  const double rho = radial.norm();
  if (rho == 0.0) return velocity;
  // normal_velocity > 0 moves the surface towards the particles
  const double dr_dt = inside_ ? -normal_velocity : normal_velocity;
  return velocity + dr_dt * radial / rho;
}

void CylinderWall::set_segment(const Vec3& reference, double theta_lo, double theta_hi, double span_lo, double span_hi, bool open_lo,
                               bool open_hi) {
  open_lo_ = open_lo;
  open_hi_ = open_hi;
  e1_ = (reference - reference.dot(axis_) * axis_).normalized();
  e2_ = axis_.cross(e1_);
  theta_lo_ = theta_lo;
  theta_hi_ = theta_hi;
  span_lo_ = span_lo;
  span_hi_ = span_hi;
  segment_ = true;
}

bool CylinderWall::selects(const Vec3& x, double radius) const {
  if (!segment_) return true;
  const Vec3 rel = x - point_;
  const double along = rel.dot(axis_);
  if ((along < span_lo_ - 1.5 * radius && !open_lo_) || (along >= span_hi_ + 1.5 * radius && !open_hi_)) return false;
  const double u = rel.dot(e1_), v = rel.dot(e2_), rho = std::hypot(u, v);
  // the sphere's angular half-width, with room for the patch's and the sphere's motion until the
  // next build (edge contacts: distance())
  const double reach = 1.5 * radius;
  const double margin = rho > reach ? std::asin(reach / rho) : M_PI;
  double theta = std::atan2(v, u);
  if (theta < theta_lo_ - margin) theta += 2.0 * M_PI;
  if (theta > theta_hi_ + margin) theta -= 2.0 * M_PI;
  return theta >= theta_lo_ - margin && theta < theta_hi_ + margin;
}

double CylinderWall::area(const Vec3& lo, const Vec3& hi) const {
  if (segment_) return radius_ * (theta_hi_ - theta_lo_) * (span_hi_ - span_lo_);
  double length = 2.0 * half_length_;
  if (length <= 0.0) {
    const Vec3 e = (hi - lo).cwiseMax(0.0);
    length = e.cwiseProduct(axis_.cwiseAbs()).norm();
  }
  return 2.0 * M_PI * radius_ * length;
}

size_t PlaneWall::surface(const Vec3& lo, const Vec3& hi, SurfaceMesh& mesh) const {
  const size_t before = mesh.size();
  if (bound_ == Bound::disk) {
    const Vec3 u = any_normal_to(normal_), v = normal_.cross(u);
    const auto centre = static_cast<int64_t>(mesh.nodes.size());
    mesh.nodes.push_back(point_);
    for (int k = 0; k < kCircleSegments; ++k) {
      const double th = 2.0 * M_PI * k / kCircleSegments;
      mesh.nodes.push_back(point_ + disk_ * (std::cos(th) * u + std::sin(th) * v));
      mesh.triangles.insert(mesh.triangles.end(), {centre, centre + 1 + k, centre + 1 + (k + 1) % kCircleSegments});
    }
    return mesh.size() - before;
  }
  Vec3 u = u_, v = v_;
  double u0 = -half_u_, u1 = half_u_, v0 = -half_v_, v1 = half_v_;
  if (bound_ == Bound::none) {
    u = any_normal_to(normal_);
    v = normal_.cross(u);
    project_box(lo, hi, point_, u, u0, u1);
    project_box(lo, hi, point_, v, v0, v1);
  }
  mesh.add_quad(point_ + u0 * u + v0 * v, point_ + u1 * u + v0 * v, point_ + u1 * u + v1 * v, point_ + u0 * u + v1 * v);
  return mesh.size() - before;
}

size_t CylinderWall::surface(const Vec3& lo, const Vec3& hi, SurfaceMesh& mesh) const {
  const size_t before = mesh.size();
  Vec3 e1 = e1_, e2 = e2_;
  double th0 = theta_lo_, th1 = theta_hi_, s0 = span_lo_, s1 = span_hi_;
  if (!segment_) {
    e1 = any_normal_to(axis_);
    e2 = axis_.cross(e1);
    th0 = 0.0;
    th1 = 2.0 * M_PI;
    if (half_length_ > 0.0) {
      s0 = -half_length_;
      s1 = half_length_;
    } else {
      project_box(lo, hi, point_, axis_, s0, s1);
    }
  }
  const int pieces = std::max(1, static_cast<int>(std::ceil((th1 - th0) / (2.0 * M_PI / kCircleSegments) - 1e-9)));
  auto at = [&](double th, double s) { return point_ + s * axis_ + radius_ * (std::cos(th) * e1 + std::sin(th) * e2); };
  for (int k = 0; k < pieces; ++k) {
    const double a = th0 + (th1 - th0) * k / pieces, b = th0 + (th1 - th0) * (k + 1) / pieces;
    mesh.add_quad(at(a, s0), at(b, s0), at(b, s1), at(a, s1));
  }
  return mesh.size() - before;
}

}  // namespace porescale

#include "engine/simulation.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <type_traits>

#include "bond/bond_model.h"

namespace porescale {

Simulation::Simulation() = default;
Simulation::~Simulation() = default;

void Simulation::set_contact_law(const std::string& name) { law_ = ContactLawRegistry::instance().create(name); }

Wall& Simulation::add_wall(std::unique_ptr<Wall> w) {
  walls_.push_back(std::move(w));
  return *walls_.back();
}

std::vector<std::string> Simulation::modules() const {
  std::vector<std::string> m{"particles"};
  if (law_) m.push_back(std::string("contact:") + law_->name());
  if (!walls_.empty()) m.push_back("walls");
  for (const auto& w : walls_)
    if (w->control == WallControl::servo) { m.push_back("servo"); break; }
  if (bonds_) m.push_back("bonds");
  if (groups_) m.push_back("groups");
  if (settings_.gravity_on) m.push_back("gravity");
  if (settings_.local_damping > 0.0) m.push_back("local_damping");
  return m;
}

void Simulation::initialize() {
  if (!law_) throw Error("simulation: no contact law set");
  if (!(settings_.safety > 0.0 && settings_.safety <= 0.5))
    throw Error(fmt::format("time step safety factor {} must be in (0, 0.5]", settings_.safety));
  for (auto& w : walls_)
    if (w->material < 0 || w->material >= materials_.size()) throw Error(fmt::format("wall '{}': no material", w->name));
  law_->set_limit_damping(settings_.limit_damping);
  law_->set_materials(materials_);
  if (bonds_) bonds_->reindex(particles_);
  choose_dof_kernels();
  choose_time_scale();
  if (settings_.dt > 0.0) {
    if (settings_.dt > dt_auto_)
      throw Error(fmt::format("time step {:.6g} s exceeds the automatic stable step {:.6g} s ({} x {}); a scene may only lower it",
                              settings_.dt, dt_auto_, settings_.safety, time_scale_.limit));
    dt_ = settings_.dt;
  } else {
    dt_ = dt_auto_;
  }
  if (!std::isfinite(dt_)) throw Error("no time step: the scene has no particles that can touch");
  if (!(dt_ > 0.0))
    throw Error(fmt::format("the time step is {:.3g} s ({} x {:.3g} s: {}): no usable contact time scale; check the materials' youngs and "
                            "density and the particle radii", dt_, settings_.safety, time_scale_.time, time_scale_.limit));
  if (settings_.skin <= 0.0) {
    double sum = 0.0;
    for (double r : particles_.radius) sum += r;
    settings_.skin = particles_.size() ? 0.5 * sum / static_cast<double>(particles_.size()) : 1e-3;
  }
  neighbor_.set_skin(settings_.skin);
  neighbor_.set_sort_interval(settings_.sort_interval);
  neighbor_.invalidate();
  pairs_ = PairList{};
  threads_ = threads();
  rebuild();
  compute_forces(0.0, false, INFINITY);  // initial forces; no history increment
  initialized_ = true;
}

int Simulation::threads() const { return settings_.threads > 0 ? settings_.threads : omp_get_max_threads(); }

void Simulation::resume(double time, long steps, double dt) {
  if (!law_) throw Error("simulation: no contact law set");
  law_->set_limit_damping(settings_.limit_damping);
  law_->set_materials(materials_);
  if (bonds_) bonds_->reindex(particles_);
  threads_ = threads();
  choose_dof_kernels();
  choose_time_scale();
  dt_ = dt;
  time_ = time;
  steps_ = steps;
  neighbor_.set_skin(settings_.skin);
  neighbor_.set_sort_interval(settings_.sort_interval);
  // wall candidate lists are rebuilt exactly as at the last neighbour build
  for (auto& w : walls_) {
    w->candidates.clear();
    const auto& ref = neighbor_.reference_positions();
    for (size_t p = 0; p < particles_.size(); ++p) {
      double dist;
      Vec3 n;
      // candidates were chosen from the positions at the last build and the wall as it was then;
      // the wall has moved by moved_since_build since, so widen the test by that amount.
      if (w->selects(ref[p], particles_.radius[p]) && w->distance(ref[p], dist, n) && dist - particles_.radius[p] < neighbor_.skin() + w->moved_since_build)
        w->candidates.push_back(static_cast<uint32_t>(p));
    }
  }
  build_wall_slots();
  travel_bound_ = INFINITY;
  initialized_ = true;
}

void Simulation::choose_dof_kernels() {
  const ParticleStore& P = particles_;
  bool partial = false;
  for (uint8_t f : P.fixed) partial = partial || (f != 0 && f != dof::kFixAll);
  dof_kernels_ = groups_ != nullptr || P.has_groups() || P.has_external_loads() || partial;
}

ParticleGroups& Simulation::groups() {
  travel_bound_ = INFINITY;
  if (!groups_) groups_ = std::make_unique<ParticleGroups>();
  return *groups_;
}

void Simulation::choose_time_scale() {
  std::vector<int> wall_materials;
  for (const auto& w : walls_) wall_materials.push_back(w->material);
  time_scale_ = law_->time_scale(particles_, materials_, wall_materials, settings_.max_overlap_fraction);
  // bonds (present and planned) add their stiffness: omega^2 = (pi / T_contact)^2 + omega_bonds^2
  std::string what = "a scheduled cementation";
  double w2 = planned_bond_omega2_;
  if (bonds_) {
    std::string present;
    const double wb = bonds_->omega2_bound(particles_, present);
    if (wb > w2) {
      w2 = wb;
      what = present;
    }
  }
  if (w2 > 0.0) {
    const double wc = std::isfinite(time_scale_.time) ? M_PI / time_scale_.time : 0.0;
    if (w2 > wc * wc) time_scale_.limit = what + " (with " + time_scale_.limit + ")";
    time_scale_.time = M_PI / std::sqrt(wc * wc + w2);
  }
  dt_auto_ = settings_.safety * time_scale_.time;
}

void Simulation::rebuild() {
  std::vector<uint32_t> order;
  const bool sorted = neighbor_.build(particles_, pairs_, order, threads_);
  const size_t n = particles_.size();
  if (bonds_ && sorted) bonds_->reorder(order);
  box_lo_ = Vec3::Constant(INFINITY);
  box_hi_ = Vec3::Constant(-INFINITY);
  for (size_t p = 0; p < n; ++p) {
    box_lo_ = box_lo_.cwiseMin(particles_.position[p] - Vec3::Constant(particles_.radius[p]));
    box_hi_ = box_hi_.cwiseMax(particles_.position[p] + Vec3::Constant(particles_.radius[p]));
  }
  const bool rolling = law_ && law_->rolling_history();
  for (auto& w : walls_) {
    if (w->history.size() != n) w->history.assign(n, Vec3::Zero());
    if (rolling && w->rolling.size() != n) w->rolling.assign(n, Vec3::Zero());
    if (sorted) {
      const auto permute = [&](std::vector<Vec3>& v) {
        std::vector<Vec3> h(n);
        for (size_t k = 0; k < n; ++k) h[k] = v[order[k]];
        v.swap(h);
      };
      permute(w->history);
      if (rolling) permute(w->rolling);
    }
    w->candidates.clear();
    for (size_t p = 0; p < n; ++p) {
      double dist;
      Vec3 nrm;
      if (w->selects(particles_.position[p], particles_.radius[p]) && w->distance(particles_.position[p], dist, nrm) && dist - particles_.radius[p] < neighbor_.skin())
        w->candidates.push_back(static_cast<uint32_t>(p));
      else {
        w->history[p].setZero();
        if (rolling) w->rolling[p].setZero();
      }
    }
    w->moved_since_build = 0.0;
  }
  build_wall_slots();
}

void Simulation::build_wall_slots() {
  const size_t n = particles_.size();
  wall_slot_start_.assign(n + 1, 0);
  wall_scratch_.resize(walls_.size());
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    auto& cand = walls_[iw]->candidates;
    // in particle order (as every build makes them), so that a thread's are one range
    if (!std::is_sorted(cand.begin(), cand.end())) std::sort(cand.begin(), cand.end());
    wall_scratch_[iw].resize(cand);
    for (uint32_t p : cand) ++wall_slot_start_[p + 1];
  }
  for (size_t p = 0; p < n; ++p) wall_slot_start_[p + 1] += wall_slot_start_[p];
  wall_particles_.clear();
  for (size_t p = 0; p < n; ++p)
    if (wall_slot_start_[p + 1] != wall_slot_start_[p]) wall_particles_.push_back(static_cast<uint32_t>(p));
  wall_slot_wall_.resize(wall_slot_start_[n]);
  wall_slot_candidate_.resize(wall_slot_start_[n]);
  std::vector<uint32_t> fill(wall_slot_start_.begin(), wall_slot_start_.end() - 1);
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    const auto& cand = walls_[iw]->candidates;
    for (size_t c = 0; c < cand.size(); ++c) {
      const uint32_t s = fill[cand[c]]++;
      wall_slot_wall_[s] = static_cast<uint32_t>(iw);
      wall_slot_candidate_[s] = static_cast<uint32_t>(c);
    }
  }
}

void Simulation::ensure_wall_slots() {
  // a wall added since the last build (it has no candidates until the next one)
  if (!walls_.empty() && (wall_scratch_.size() != walls_.size() || wall_slot_start_.size() != particles_.size() + 1))
    build_wall_slots();
}

void Simulation::WallScratch::resize(const std::vector<uint32_t>& candidates) {
  const size_t nc = candidates.size();
  planes.assign(15 * nc, 0.0);
  reach.assign(nc, 0);
  touch.assign(nc, 1);  // 1: the first pass clears the results (and history) of those apart
  active.assign(nc, 0);
  double* d = planes.data();
  double** plane[] = {&batch.dist, &batch.nx, &batch.ny, &batch.nz, &batch.vsx, &batch.vsy, &batch.vsz, &batch.fx,
                      &batch.fy, &batch.fz, &batch.tx, &batch.ty, &batch.tz, &batch.normal, &batch.stiffness};
  for (size_t k = 0; k < 15; ++k) *plane[k] = d + k * nc;
  batch.particle = candidates.data();
  batch.reach = reach.data();
  batch.touch = touch.data();
  batch.active = active.data();
}

double Simulation::wall_contacts(size_t p0, size_t p1, double history_dt) {
  double worst = 0.0;
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    const Wall& W = *walls_[iw];
    const auto& cand = W.candidates;
    const size_t c0 = static_cast<size_t>(std::lower_bound(cand.begin(), cand.end(), p0) - cand.begin());
    const size_t c1 = static_cast<size_t>(std::lower_bound(cand.begin() + c0, cand.end(), p1) - cand.begin());
    if (c0 == c1) continue;
    const WallBatch& b = wall_scratch_[iw].batch;
    W.contact_geometry(particles_.position.data(), b, c0, c1);
    worst = std::max(worst, law_->wall_pass(particles_, W.material, b, c0, c1, walls_[iw]->history.data(), walls_[iw]->rolling.data(), history_dt));
  }
  return worst;
}

void Simulation::drift_range(size_t p0, size_t p1, double& moved2, double& turn2) {
  if (dof_kernels_) drift_block<true>(p0, p1, moved2, turn2);
  else drift_block<false>(p0, p1, moved2, turn2);
}

template <bool Dof>
void Simulation::drift_block(size_t p0, size_t p1, double& moved2, double& turn2) {
  const double dt = dt_, h = 0.5 * dt_;
  ParticleStore& P = particles_;
  const double* im = P.inv_mass.data();
  const double* ii = P.inv_inertia.data();
  const uint8_t* fixed = P.fixed.data();
  // Kick, drift and rotation in plain doubles so that the loop runs in SIMD lanes.  The
  // orientation turns by exp(w dt / 2) (exact rotation by |w| dt about w); the series used here is
  // exact to 1e-17 below 1e-3 rad, and larger turns (rare) are redone with cos/sin afterwards.
  double* X = P.position.data()->data();
  double* V = P.velocity.data()->data();
  double* W = P.angular_velocity.data()->data();
  double* Q = P.orientation.data()->coeffs().data();  // x, y, z, w per particle
  double* F = P.force.data()->data();
  double* T = P.torque.data()->data();
  const double* R = neighbor_.reference_positions().data()->data();
  double m2 = 0.0;
  double t2 = 0.0;  // largest (half turn)^2 of a moving particle
#pragma omp simd reduction(max : m2, t2)
  for (size_t p = p0; p < p1; ++p) {
    // a fixed particle gets zero coefficients, which leave it exactly as it is (selects on the
    // stored values would keep GCC from vectorising the interleaved x/y/z and quaternion arrays);
    // with groups (Dof), per degree of freedom: a clamped component is neither kicked nor moved,
    // a prescribed one moves but is not kicked
    double ax, ay, az, b, dx, dy, dz, dr;
    if constexpr (Dof) {
      const unsigned f = fixed[p];
      const double a = h * im[p];
      ax = (f & (dof::kFixX | dof::kPrescribedX)) ? 0.0 : a;
      ay = (f & (dof::kFixY | dof::kPrescribedY)) ? 0.0 : a;
      az = (f & (dof::kFixZ | dof::kPrescribedZ)) ? 0.0 : a;
      dx = (f & dof::kFixX) ? 0.0 : dt;
      dy = (f & dof::kFixY) ? 0.0 : dt;
      dz = (f & dof::kFixZ) ? 0.0 : dt;
      b = (f & dof::kFixRotation) ? 0.0 : h * ii[p];
      dr = (f & dof::kFixRotation) ? 0.0 : dt;
    } else {
      const bool move = !fixed[p];
      const double a = move ? h * im[p] : 0.0, d = move ? dt : 0.0;
      ax = ay = az = a;
      b = move ? h * ii[p] : 0.0;
      dx = dy = dz = dr = d;
    }
    const double vx = V[3 * p] + ax * F[3 * p], vy = V[3 * p + 1] + ay * F[3 * p + 1], vz = V[3 * p + 2] + az * F[3 * p + 2];
    const double wx = W[3 * p] + b * T[3 * p], wy = W[3 * p + 1] + b * T[3 * p + 1], wz = W[3 * p + 2] + b * T[3 * p + 2];
    V[3 * p] = vx;
    V[3 * p + 1] = vy;
    V[3 * p + 2] = vz;
    W[3 * p] = wx;
    W[3 * p + 1] = wy;
    W[3 * p + 2] = wz;
    const double px = X[3 * p] + dx * vx, py = X[3 * p + 1] + dy * vy, pz = X[3 * p + 2] + dz * vz;
    X[3 * p] = px;
    X[3 * p + 1] = py;
    X[3 * p + 2] = pz;
    const double ex = px - R[3 * p], ey = py - R[3 * p + 1], ez = pz - R[3 * p + 2];
    m2 = std::max(m2, (ex * ex + ey * ey) + ez * ez);
    const double hx = 0.5 * dr * wx, hy = 0.5 * dr * wy, hz = 0.5 * dr * wz;
    const double a2 = (hx * hx + hy * hy) + hz * hz;
    const bool turn = (a2 > 0.0) & (a2 < 1e-6);
    // q <- (c, s h) q, normalised; c = 1, s = 0 (no turn) leaves q exactly as it is
    const double c = turn ? 1.0 - a2 * (0.5 - a2 / 24.0) : 1.0, s = turn ? 1.0 - a2 * (1.0 / 6.0 - a2 / 120.0) : 0.0;
    const double ux = s * hx, uy = s * hy, uz = s * hz;
    const double qx = Q[4 * p], qy = Q[4 * p + 1], qz = Q[4 * p + 2], qw = Q[4 * p + 3];
    const double nw = c * qw - ((ux * qx + uy * qy) + uz * qz);
    const double nx = c * qx + qw * ux + (uy * qz - uz * qy);
    const double ny = c * qy + qw * uy + (uz * qx - ux * qz);
    const double nz = c * qz + qw * uz + (ux * qy - uy * qx);
    const double inv = turn ? 1.0 / std::sqrt((nw * nw + nx * nx) + (ny * ny + nz * nz)) : 1.0;
    Q[4 * p] = nx * inv;
    Q[4 * p + 1] = ny * inv;
    Q[4 * p + 2] = nz * inv;
    Q[4 * p + 3] = nw * inv;
    t2 = std::max(t2, a2);
    F[3 * p] = 0.0;  // ready for the pair pass's scatter
    F[3 * p + 1] = 0.0;
    F[3 * p + 2] = 0.0;
    T[3 * p] = 0.0;
    T[3 * p + 1] = 0.0;
    T[3 * p + 2] = 0.0;
  }
  if (t2 >= 1e-6) {
    const Vec3* w = P.angular_velocity.data();
    Quat* q = P.orientation.data();
    for (size_t p = p0; p < p1; ++p) {
      const Vec3 half = 0.5 * dt * w[p];
      const double a2 = half.squaredNorm();
      if ((Dof ? (fixed[p] & dof::kFixRotation) : fixed[p]) || a2 < 1e-6) continue;
      const double an = std::sqrt(a2), s = std::sin(an) / an;
      q[p] = (Quat(std::cos(an), s * half.x(), s * half.y(), s * half.z()) * q[p]).normalized();
    }
  }
  moved2 = std::max(moved2, m2);
  turn2 = std::max(turn2, t2);
}

double Simulation::advance_walls() {
  const double dt = dt_;
  double wall_moved = 0.0;
  for (size_t wi = 0; wi < walls_.size(); ++wi) {
    Wall& W = *walls_[wi];
    if (W.control == WallControl::servo) W.normal_velocity = servo_velocity(walls_, wi, box_lo_, box_hi_, dt);
    const double ds = W.normal_velocity * dt;
    const Vec3 dx = W.velocity * dt;
    if (ds != 0.0 || dx.squaredNorm() != 0.0) {
      W.advance(ds, dx);
      W.displacement += ds + dx.dot(W.approach_direction());
      W.moved_since_build += std::abs(ds) + dx.norm();
    }
    wall_moved = std::max(wall_moved, W.moved_since_build);
  }
  return wall_moved;
}

void Simulation::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
}

void Simulation::step() {
  if (!initialized_) initialize();
  threads_ = threads();
  for (auto& hook : step_hooks_) hook(*this);
  // walls first: their motion (servo) uses only the last step's wall forces
  const double wall_moved = advance_walls();
  time_ += dt_;
  ++steps_;
  // the whole step in one parallel region when nothing can need a rebuild (engine/schedule.cpp)
  if (can_fuse(wall_moved)) {
    fused_step();
    return;
  }
  // first half kick, drift and rotation; neighbour list; forces, closing half kick and checks
  double moved = drift();
  const double half_skin = 0.5 * neighbor_.skin();
  if (moved > half_skin || wall_moved > half_skin) {
    rebuild();
    moved = 0.0;
  }
  compute_forces(dt_, true, moved);
}

namespace {
// The closing sum of one particle p in plain doubles (so that a loop of it runs in SIMD lanes):
// F, T from force/torque (pair sums with bonds and walls already added), gravity, Cundall
// damping, stored back; then the closing kick.  The arithmetic of the per-particle Eigen code it
// replaced, operation for operation.
struct CloseArrays {
  double *F, *T, *V, *W;
  const double *m, *im, *ii, *r;
  const uint8_t* fixed;
  double gx, gy, gz, alpha, h, limit2;
  // with groups (Dof) only, each null when not in use: interaction force (written), external loads
  double* Fc = nullptr;
  const double *Fe = nullptr, *Te = nullptr;
};

// Dof: the scene has groups; the interaction force is recorded, external loads are added and the
// kick honours each particle's clamped and prescribed degrees of freedom (core/groups.h).
template <bool Gravity, bool Damping, bool Kick, bool Dof>
[[gnu::always_inline]] inline void close_one(const CloseArrays& A, size_t p, bool& bad, double& travel2) {
  double fx = A.F[3 * p], fy = A.F[3 * p + 1], fz = A.F[3 * p + 2];
  double tx = A.T[3 * p], ty = A.T[3 * p + 1], tz = A.T[3 * p + 2];
  const double vx = A.V[3 * p], vy = A.V[3 * p + 1], vz = A.V[3 * p + 2];
  const double wx = A.W[3 * p], wy = A.W[3 * p + 1], wz = A.W[3 * p + 2];
  if constexpr (Dof) {
    if (A.Fc) {
      A.Fc[3 * p] = fx;
      A.Fc[3 * p + 1] = fy;
      A.Fc[3 * p + 2] = fz;
    }
  }
  if constexpr (Gravity) {
    const double m = A.m[p];
    fx = fx + m * A.gx;
    fy = fy + m * A.gy;
    fz = fz + m * A.gz;
  }
  if constexpr (Dof) {
    if (A.Fe) {
      fx += A.Fe[3 * p];
      fy += A.Fe[3 * p + 1];
      fz += A.Fe[3 * p + 2];
      tx += A.Te[3 * p];
      ty += A.Te[3 * p + 1];
      tz += A.Te[3 * p + 2];
    }
  }
  if constexpr (Damping) {
    const auto sign = [](double s) { return static_cast<double>((s > 0.0) - (s < 0.0)); };
    fx -= A.alpha * std::abs(fx) * sign(vx);
    fy -= A.alpha * std::abs(fy) * sign(vy);
    fz -= A.alpha * std::abs(fz) * sign(vz);
    tx -= A.alpha * std::abs(tx) * sign(wx);
    ty -= A.alpha * std::abs(ty) * sign(wy);
    tz -= A.alpha * std::abs(tz) * sign(wz);
  }
  A.F[3 * p] = fx;
  A.F[3 * p + 1] = fy;
  A.F[3 * p + 2] = fz;
  A.T[3 * p] = tx;
  A.T[3 * p + 1] = ty;
  A.T[3 * p + 2] = tz;
  if constexpr (Kick && Dof) {
    const unsigned f = A.fixed[p];
    const bool hx = f & (dof::kFixX | dof::kPrescribedX), hy = f & (dof::kFixY | dof::kPrescribedY),
               hz = f & (dof::kFixZ | dof::kPrescribedZ), hr = f & dof::kFixRotation;
    const double a = A.h * A.im[p], b = A.h * A.ii[p];
    const double ux = hx ? vx : vx + a * fx, uy = hy ? vy : vy + a * fy, uz = hz ? vz : vz + a * fz;
    const double ox = hr ? wx : wx + b * tx, oy = hr ? wy : wy + b * ty, oz = hr ? wz : wz + b * tz;
    A.V[3 * p] = ux;
    A.V[3 * p + 1] = uy;
    A.V[3 * p + 2] = uz;
    A.W[3 * p] = ox;
    A.W[3 * p + 1] = oy;
    A.W[3 * p + 2] = oz;
    const double r2 = A.r[p] * A.r[p];
    const bool ok = ((ux * ux + uy * uy) + uz * uz) + ((ox * ox + oy * oy) + oz * oz) * r2 <= A.limit2 * r2;
    bad = bad || ((f & dof::kFixAll) != dof::kFixAll && !ok);
    // the next drift moves p by dt |v + h F / m| along its free components, dt v along prescribed ones
    const double nx = (f & dof::kFixX) ? 0.0 : hx ? ux : ux + a * fx, ny = (f & dof::kFixY) ? 0.0 : hy ? uy : uy + a * fy,
                 nz = (f & dof::kFixZ) ? 0.0 : hz ? uz : uz + a * fz;
    travel2 = std::max(travel2, (nx * nx + ny * ny) + nz * nz);
  } else if constexpr (Kick) {
    const bool move = !A.fixed[p];
    const double a = A.h * A.im[p], b = A.h * A.ii[p];
    const double ux = vx + a * fx, uy = vy + a * fy, uz = vz + a * fz;
    const double ox = wx + b * tx, oy = wy + b * ty, oz = wz + b * tz;
    A.V[3 * p] = move ? ux : vx;
    A.V[3 * p + 1] = move ? uy : vy;
    A.V[3 * p + 2] = move ? uz : vz;
    A.W[3 * p] = move ? ox : wx;
    A.W[3 * p + 1] = move ? oy : wy;
    A.W[3 * p + 2] = move ? oz : wz;
    // one comparison catches both a runaway speed and NaN (NaN <= x is false)
    const double r2 = A.r[p] * A.r[p];
    const bool ok = ((ux * ux + uy * uy) + uz * uz) + ((ox * ox + oy * oy) + oz * oz) * r2 <= A.limit2 * r2;
    bad = bad || (move && !ok);
    // the next drift moves p by dt |v + h F / m|
    const double nx = ux + a * fx, ny = uy + a * fy, nz = uz + a * fz;
    travel2 = std::max(travel2, move ? (nx * nx + ny * ny) + nz * nz : 0.0);
  }
}

// Particles [p0, p1): those between the windows (ranges = true) in SIMD lanes, then the listed
// ones (inside the windows) one by one.
template <bool Gravity, bool Damping, bool Kick, bool Dof>
void close_block(const CloseArrays& A, size_t p0, size_t p1, const std::vector<std::pair<size_t, size_t>>& windows, bool ranges,
                 const std::vector<uint32_t>& list, bool& bad, double& travel2) {
  bool b = false;
  double t2 = 0.0;
  const auto simd = [&](size_t a, size_t e) {
    bool rb = false;
    double rt = 0.0;
#pragma omp simd reduction(|| : rb) reduction(max : rt)
    for (size_t p = a; p < e; ++p) close_one<Gravity, Damping, Kick, Dof>(A, p, rb, rt);
    b = b || rb;
    t2 = std::max(t2, rt);
  };
  if (ranges) {
    size_t next = p0;
    for (const auto& [a, e] : windows) {
      if (next < a) simd(next, a);
      next = e;
    }
    if (next < p1) simd(next, p1);
  }
  for (uint32_t p : list) close_one<Gravity, Damping, Kick, Dof>(A, p, b, t2);
  bad = bad || b;
  travel2 = std::max(travel2, t2);
}
}  // namespace

void Simulation::gather_range(size_t p0, size_t p1, int which, bool kick, bool& bad, double& travel2) {
  // in blocks, so that the particles' data stays in cache between the two passes of a block
  constexpr size_t kGatherBlock = 512;
  for (size_t q0 = p0; q0 < p1; q0 += kGatherBlock)
    gather_block(q0, std::min(p1, q0 + kGatherBlock), which, kick, bad, travel2);
}

void Simulation::gather_block(size_t p0, size_t p1, int which, bool kick, bool& bad, double& travel2) {
  ParticleStore& P = particles_;
  Vec3* f = P.force.data();
  Vec3* t = P.torque.data();
  const bool threaded = threads_ > 1;
  const uint32_t* start = pairs_.start.data();
  const uint32_t* js = pairs_.as_j_start.data();
  const uint32_t* jl = pairs_.as_j.data();
  const Vec3* pf = pairs_.force.data();
  const Vec3* pti = pairs_.torque_i.data();
  const Vec3* ptj = pairs_.torque_j.data();
  const uint8_t* boundary = pairs_.boundary.data();
  const BondModel* bonds = bonds_ && !bonds_->empty() ? bonds_.get() : nullptr;
  const uint32_t* slot_start = wall_slot_start_.data();
  const uint32_t* slot_wall = wall_slot_wall_.data();
  const uint32_t* slot_candidate = wall_slot_candidate_.data();
  const WallScratch* scratch = wall_scratch_.data();
  const bool have_walls = !walls_.empty();
  // Boundary particles (threads) lie in the windows [owner_start[u], boundary_end[u]) of threads
  // u >= 1; outside them the closing sum runs in SIMD lanes over whole ranges.
  thread_local std::vector<std::pair<size_t, size_t>> windows;
  thread_local std::vector<uint32_t> list;
  windows.clear();
  list.clear();
  if (threaded) {
    for (size_t u = 1; u + 1 < pairs_.owner_start.size(); ++u) {
      const size_t a = std::max<size_t>(p0, pairs_.owner_start[u]), b = std::min<size_t>(p1, pairs_.boundary_end[u]);
      if (a < b) windows.emplace_back(a, b);
    }
  }
  // 1. sums that are not simply force/torque: a boundary particle's pair sum from the per-pair
  // results (in the order of the one-thread scatter, pairs where p is second first), then bonds
  // and walls (in wall order), into force/torque
  const auto prepare = [&](size_t p) {
    const bool on_boundary = threaded && boundary[p];
    Vec3 F = f[p], T = t[p];
    if (on_boundary) {
      F = Vec3::Zero();
      T = Vec3::Zero();
      for (uint32_t s = js[p]; s < js[p + 1]; ++s) {
        const uint32_t k = jl[s];
        F -= pf[k];
        T += ptj[k];
      }
      for (uint32_t k = start[p]; k < start[p + 1]; ++k) {
        F += pf[k];
        T += pti[k];
      }
    }
    if (bonds) bonds->gather(p, F, T);
    if (have_walls && slot_start[p] != slot_start[p + 1]) {
      Vec3 Fw = Vec3::Zero(), Tw = Vec3::Zero();
      for (uint32_t k = slot_start[p]; k < slot_start[p + 1]; ++k) {
        const WallBatch& b = scratch[slot_wall[k]].batch;
        const uint32_t c = slot_candidate[k];
        Fw += Vec3(b.fx[c], b.fy[c], b.fz[c]);
        Tw += Vec3(b.tx[c], b.ty[c], b.tz[c]);
      }
      F += Fw;
      T += Tw;
    }
    f[p] = F;
    t[p] = T;
  };
  const auto wanted = [&](size_t p) {
    const bool on_boundary = threaded && boundary[p];
    return which == kGatherAll || (which == kGatherBoundary) == on_boundary;
  };
  if (which == kGatherBoundary) {
    for (const auto& [a, b] : windows)
      for (size_t p = a; p < b; ++p)
        if (boundary[p]) prepare(p);
  } else if (bonds) {
    for (size_t p = p0; p < p1; ++p)
      if (wanted(p)) prepare(p);
  } else {
    // the particles with walls: every boundary particle in a window, the rest from the slot list
    const auto lo = std::lower_bound(wall_particles_.begin(), wall_particles_.end(), static_cast<uint32_t>(p0));
    const auto hi = std::lower_bound(lo, wall_particles_.end(), static_cast<uint32_t>(p1));
    for (auto it = lo; it != hi; ++it)
      if (!(threaded && boundary[*it])) prepare(*it);
    if (which == kGatherAll)
      for (const auto& [a, b] : windows)
        for (size_t p = a; p < b; ++p)
          if (boundary[p]) prepare(p);
  }
  // 2. gravity, damping, store and kick: SIMD between the windows, one by one inside them
  const Vec3 g = settings_.gravity_on ? settings_.gravity : Vec3::Zero();
  CloseArrays A{P.force.data()->data(), P.torque.data()->data(), P.velocity.data()->data(), P.angular_velocity.data()->data(),
                      P.mass.data(), P.inv_mass.data(), P.inv_inertia.data(), P.radius.data(), P.fixed.data(), g.x(), g.y(), g.z(),
                      settings_.local_damping, 0.5 * dt_, std::pow(settings_.max_step_travel / dt_, 2)};
  for (const auto& [a, b] : windows)
    for (size_t p = a; p < b; ++p)
      if (wanted(p)) list.push_back(static_cast<uint32_t>(p));
  const bool ranges = which != kGatherBoundary;
  if (dof_kernels_) {
    A.Fc = P.interaction_force.empty() ? nullptr : P.interaction_force.data()->data();
    A.Fe = P.external_force.empty() ? nullptr : P.external_force.data()->data();
    A.Te = P.external_torque.empty() ? nullptr : P.external_torque.data()->data();
  }
  // one instance per combination of what the scene has (no test inside the loops)
  const auto flag = [](bool on, auto&& next) {
    if (on) next(std::true_type{});
    else next(std::false_type{});
  };
  flag(settings_.gravity_on, [&](auto gravity) {
    flag(settings_.local_damping > 0.0, [&](auto damping) {
      flag(kick, [&](auto kicked) {
        flag(dof_kernels_, [&](auto dof) {
          close_block<decltype(gravity)::value, decltype(damping)::value, decltype(kicked)::value, decltype(dof)::value>(
              A, p0, p1, windows, ranges, list, bad, travel2);
        });
      });
    });
  });
}

void Simulation::finish_forces(double worst, bool bad, double travel_bound) {
  if (!walls_.empty()) sum_walls();
  last_overlap_ = worst;
  travel_bound_ = travel_bound;
  if (worst > settings_.max_overlap_fraction) check_overlap(worst);
  if (bonds_ && !bonds_->empty()) bonds_->commit_breaks(particles_, time_);
  if (bad) diagnose_particles();
}

void Simulation::diagnose_particles() const {
  const ParticleStore& P = particles_;
  const double limit = settings_.max_step_travel / dt_;
  for (size_t p = 0; p < P.size(); ++p) {
    if ((P.fixed[p] & dof::kFixAll) == dof::kFixAll) continue;
    const double s2 = P.velocity[p].squaredNorm() + P.angular_velocity[p].squaredNorm() * P.radius[p] * P.radius[p];
    if (!std::isfinite(s2 + P.position[p].squaredNorm())) fail_particle(p, "non-finite position or velocity (NaN/Inf)");
    if (s2 > limit * limit * P.radius[p] * P.radius[p])
      fail_particle(p, fmt::format("runaway kinetic energy: speed {:.4g} m/s (surface speed {:.4g} m/s) moves it {:.3g} radii per "
                                   "step (limit {})",
                                   P.velocity[p].norm(), P.angular_velocity[p].norm() * P.radius[p], std::sqrt(s2) * dt_ / P.radius[p],
                                   settings_.max_step_travel));
  }
}

void Simulation::sum_walls() {
  for (size_t iw = 0; iw < walls_.size(); ++iw) {
    Wall& W = *walls_[iw];
    const WallBatch& b = wall_scratch_[iw].batch;
    Vec3 F = Vec3::Zero();
    double fn = 0.0, k = 0.0;
    int touching = 0;
    for (size_t c = 0; c < W.candidates.size(); ++c) {  // serial, fixed order: same sums for any thread count
      F -= Vec3(b.fx[c], b.fy[c], b.fz[c]);                // the reaction on the wall
      fn += b.normal[c];
      k += b.stiffness[c];
      touching += b.touch[c];
    }
    W.force = F;
    W.normal_force = fn;
    W.stiffness = k;
    W.contacts = touching;
    W.stress = fn / W.stress_area(box_lo_, box_hi_);
  }
}

void Simulation::check_overlap(double worst) const {
  const ParticleStore& P = particles_;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const uint32_t i = pairs_.i[k], j = pairs_.j[k];
    const double ov = P.radius[i] + P.radius[j] - (P.position[i] - P.position[j]).norm();
    if (ov / std::min(P.radius[i], P.radius[j]) >= worst * (1 - 1e-12))
      throw InstabilityError(fmt::format(
          "overlap {:.3g} of the smaller radius between particles {} and {} at t = {:.6g} s (step {}) exceeds max_overlap_fraction = {}; "
          "the contacts are too soft for the load or the step too large",
          ov / std::min(P.radius[i], P.radius[j]), P.id[i], P.id[j], time_, steps_, settings_.max_overlap_fraction));
  }
  for (const auto& w : walls_)
    for (uint32_t p : w->candidates) {
      double dist;
      Vec3 nrm;
      if (w->distance(P.position[p], dist, nrm) && (P.radius[p] - dist) / P.radius[p] >= worst * (1 - 1e-12))
        throw InstabilityError(fmt::format("overlap {:.3g} of the radius between particle {} and wall '{}' at t = {:.6g} s (step {}) exceeds "
                                           "max_overlap_fraction = {}",
                                           (P.radius[p] - dist) / P.radius[p], P.id[p], w->name, time_, steps_,
                                           settings_.max_overlap_fraction));
    }
  throw InstabilityError(fmt::format("overlap {:.3g} exceeds max_overlap_fraction = {} at t = {:.6g} s", worst,
                                     settings_.max_overlap_fraction, time_));
}

void Simulation::fail_particle(size_t p, const std::string& what) const {
  const Vec3& x = particles_.position[p];
  throw InstabilityError(fmt::format("particle {} at ({:.6g}, {:.6g}, {:.6g}) m, t = {:.6g} s (step {}): {}", particles_.id[p], x.x(),
                                     x.y(), x.z(), time_, steps_, what));
}

double Simulation::translational_energy() const {
  double e = 0.0;
  for (size_t p = 0; p < particles_.size(); ++p) e += 0.5 * particles_.mass[p] * particles_.velocity[p].squaredNorm();
  return e;
}

double Simulation::rotational_energy() const {
  double e = 0.0;
  for (size_t p = 0; p < particles_.size(); ++p)
    e += 0.5 / particles_.inv_inertia[p] * particles_.angular_velocity[p].squaredNorm();
  return e;
}

double Simulation::elastic_energy() const {
  const ParticleStore& P = particles_;
  double e = 0.0;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const uint32_t i = pairs_.i[k], j = pairs_.j[k];
    const double rs = P.radius[i] + P.radius[j];
    const double ov = rs - (P.position[i] - P.position[j]).norm();
    if (ov > 0.0)
      e += law_->energy(P.material[i], P.material[j], ov, P.radius[i] * P.radius[j] / rs, rs, pairs_.history[k],
                        pairs_.rolling.size() == pairs_.size() ? pairs_.rolling[k] : Vec3::Zero());
  }
  for (const auto& w : walls_)
    for (uint32_t p : w->candidates) {
      double dist;
      Vec3 nrm;
      if (w->distance(P.position[p], dist, nrm) && dist < P.radius[p])
        e += law_->energy(P.material[p], w->material, P.radius[p] - dist, P.radius[p], 2.0 * P.radius[p], w->history[p],
                          w->rolling.empty() ? Vec3::Zero() : w->rolling[p]);
    }
  return e;
}

BondModel& Simulation::bonds() {
  if (!bonds_) {
    bonds_ = std::make_unique<BondModel>();
    bonds_->build_layout(particles_.size());
  }
  return *bonds_;
}

double Simulation::bond_energy() const { return bonds_ ? bonds_->energy(particles_) : 0.0; }

void Simulation::remove_particles(const std::vector<uint8_t>& remove) {
  if (bonds_) bonds_->remove_particles(remove);
  particles_.remove_if(remove);
  for (auto& w : walls_) {
    w->history.clear();
    w->rolling.clear();
  }
  pairs_ = PairList{};
  neighbor_.invalidate();
  travel_bound_ = INFINITY;
  if (initialized_) {
    threads_ = threads();
    rebuild();
    compute_forces(0.0, false, INFINITY);
  }
}

double Simulation::gravitational_energy() const {
  if (!settings_.gravity_on) return 0.0;
  double e = 0.0;
  for (size_t p = 0; p < particles_.size(); ++p) e -= particles_.mass[p] * settings_.gravity.dot(particles_.position[p]);
  return e;
}

Vec3 Simulation::linear_momentum() const {
  Vec3 m = Vec3::Zero();
  for (size_t p = 0; p < particles_.size(); ++p) m += particles_.mass[p] * particles_.velocity[p];
  return m;
}

Vec3 Simulation::angular_momentum() const {
  Vec3 l = Vec3::Zero();
  for (size_t p = 0; p < particles_.size(); ++p)
    l += particles_.mass[p] * particles_.position[p].cross(particles_.velocity[p]) +
         particles_.angular_velocity[p] / particles_.inv_inertia[p];
  return l;
}

long Simulation::touching_pairs() const {
  long c = 0;
  for (uint8_t t : pairs_.touching) c += t;
  return c;
}

long Simulation::index_of(int64_t id) const {
  for (size_t p = 0; p < particles_.size(); ++p)
    if (particles_.id[p] == id) return static_cast<long>(p);
  return -1;
}

}  // namespace porescale

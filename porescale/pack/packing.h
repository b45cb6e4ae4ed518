// Packing builders: sphere size distributions, regular lattices and random packings brought to a
// target porosity by radius expansion (as PFC's and YADE's radius-expansion packers).  Stateless
// functions; every random choice comes from the `seed` argument through std::mt19937_64 and this
// file's own uniform mapping (u = (rng() >> 11) 2^-53, no std::*_distribution, whose output is
// implementation-defined): a seed draws the same sizes and positions on every platform, and gives
// the same packing, bit for bit, from a given build on any OpenMP thread count (the engine's pair
// pass and gather are thread-order independent; another compiler or -march may round otherwise).
//
// Porosity of a region:
//   n = 1 - sum_i (pi/6) d_i^3 / V_region
// summing the full volume of every sphere whose centre lies in the region (-).
//
// Random packing (random_packing):
//   1. Diameters d_i drawn from the distribution until sum (pi/6) d_i^3 >= (1 - n_target) V_region
//      (or exactly `count` drawn).
//   2. Random sequential insertion of the spheres at reduced radii s_0 r_i (largest first), fully
//      inside the region, without overlap: solid fraction `initial_solid_fraction`.
//   3. Radius expansion: all radii scaled by a common factor s in stages (solid volume +
//      `growth_per_stage` each), each stage a fresh porescale::Simulation started at rest (masses
//      and inertias from the density at the new radii, time step and neighbour list from the new
//      radii) with walls on the region boundary, a frictionless contact law and Cundall local
//      damping, run until the largest overlap is below `stage_overlap` of the smaller radius.  The
//      last stage lands on s_t = ((1 - n_target) V_region / sum V_i)^(1/3), so the porosity is the
//      target to rounding, and the drawn diameters change by s_t ~ 1 only.
//   4. That last stage relaxes until the largest overlap (pairs and walls) is below
//      `overlap_tolerance` and the kinetic energy per particle is below `kinetic_tolerance` times
//      the elastic energy of one mean-radius contact at that overlap.
// A stage whose overlaps stay above its tolerance while the motion has died out (kinetic energy
// below 1e-3 of the elastic energy, elastic energy flat to 0.1% over 1000 steps) has jammed: the
// target is unreachable for this distribution, region and protocol, and porescale::Error says at
// which porosity the spheres jammed.  A stage that neither relaxes nor jams within
// `max_stage_steps` also fails, saying so.
// Cost: ~2,000 spheres (d 50-100 um) in a box 12.5 mean diameters wide reach n = 0.40 in ~35
// stages and 6,000-10,000 steps (linear law; Hertz needs ~3x the steps, its time step being set
// at 10% overlap), and jam near n = 0.39.
// Limits: frictionless random close packing of monodisperse spheres is n ~ 0.36 in bulk and
// higher next to walls (wall layers); wider distributions pack denser.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "core/material.h"
#include "core/particles.h"
#include "core/random.h"
#include "core/types.h"

namespace porescale {

// What a builder produces: sphere centres (m), radii (m) and material indices.
struct PackingSpec {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<int> material;
  size_t size() const { return position.size(); }
};

// Adds every sphere of `spec` to `store` (masses from the material densities); returns the index
// of the first one.  Throws Error when a material index is not in `materials`.
size_t add_to_store(const PackingSpec& spec, ParticleStore& store, const MaterialTable& materials);


// ---------------------------------------------------------------------------------------------
// Size distributions (by number), diameters in m.
class SizeDistribution {
 public:
  enum class Kind { mono, uniform, discrete };

  static SizeDistribution mono(double diameter);
  // Diameter uniform by number in [d_min, d_max].
  static SizeDistribution uniform(double d_min, double d_max);
  // Diameters with number fractions (normalised here; each fraction >= 0, sum > 0).
  static SizeDistribution discrete(std::vector<double> diameters, std::vector<double> number_fractions);

  double sample(std::mt19937_64& rng) const;  // a diameter, m
  Kind kind() const { return kind_; }
  double min_diameter() const;
  double max_diameter() const;
  double mean_diameter() const;
  double mean_volume() const;  // E[(pi/6) d^3], m^3
  const std::vector<double>& diameters() const { return diameters_; }
  const std::vector<double>& fractions() const { return fractions_; }

 private:
  Kind kind_ = Kind::mono;
  double d_min_ = 0.0, d_max_ = 0.0;
  std::vector<double> diameters_, fractions_, cumulative_;
};

// ---------------------------------------------------------------------------------------------
// Lattices.  Nearest-neighbour distance `spacing` (0: touching, 2R).  Simple cubic (lattice
// constant a = spacing, coordination 6, solid fraction pi/6 when touching), FCC (cubic cell
// a = sqrt(2) spacing, axes along x, y, z) and HCP (ABAB stacking of hexagonal layers in xy, rows
// along x, layer distance sqrt(2/3) spacing), both coordination 12 and solid fraction
// pi/(3 sqrt 2) = 0.7405 when touching.  The first site sits at origin + (R, R, R); every sphere
// lies inside the box [origin, origin + extents] before jitter.  Jitter displaces each centre by
// a uniform amount in [-jitter, jitter] per component (m), drawn from `seed`.
enum class LatticeType { simple_cubic, fcc, hcp };

struct LatticeOptions {
  double spacing = 0.0;  // nearest-neighbour centre distance, m; 0: 2R; must be >= 2R
  double jitter = 0.0;   // m, >= 0
  uint64_t seed = 0;
};

std::vector<Vec3> lattice_positions(LatticeType type, const Vec3& origin, const Vec3& extents, double radius,
                                    const LatticeOptions& options = {});
PackingSpec lattice_packing(LatticeType type, const Vec3& origin, const Vec3& extents, double radius,
                            const LatticeOptions& options = {}, int material = 0);
// "simple_cubic" (or "sc"), "fcc", "hcp"; Error names the known ones.
LatticeType lattice_type_from_name(const std::string& name);

// ---------------------------------------------------------------------------------------------
// Regions.
struct BoxRegion {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // corners, m
};
// Cylinder with axis along z: base disk centred at `base`, radius and height in m.
struct CylinderRegion {
  Vec3 base = Vec3::Zero();
  double radius = 0.0, height = 0.0;
};
using Region = std::variant<BoxRegion, CylinderRegion>;

double region_volume(const Region& region);                 // m^3
bool region_contains(const Region& region, const Vec3& x);  // closed region
// Porosity of the region: spheres counted (full volume) when their centre lies inside.
double porosity(const PackingSpec& spec, const Region& region);
// Largest overlap of the packing, as a fraction of the smaller radius (pairs) or the radius
// (region boundary); 0 when nothing overlaps.
double max_overlap_fraction(const PackingSpec& spec, const Region& region);

// ---------------------------------------------------------------------------------------------
// Random packing by insertion and radius expansion (see the top of this file).

// Material of the expansion runs: quartz density 2650 kg/m^3, contact modulus 100 MPa (the
// geometry does not depend on it: overlaps are relaxed away), restitution 0.5, frictionless.
Material default_packing_material();

struct RandomPackingOptions {
  double porosity = 0.4;                 // target n, in (0, 1)
  long count = 0;                        // number of spheres; 0: from the region volume and target
  uint64_t seed = 0;
  int material = 0;                      // material index written into the spec
  double initial_solid_fraction = 0.3;   // after insertion (capped at 1 - porosity), in (0, 0.35]
  long insertion_attempts = 100000;      // random trial positions per sphere
  double growth_per_stage = 0.02;        // relative solid-volume increase per stage, (0, 0.1]
  double stage_overlap = 0.01;           // overlap a stage relaxes to, of the smaller radius
  double overlap_tolerance = 0.005;      // final largest overlap, of the smaller radius
  double kinetic_tolerance = 1e-3;       // final kinetic energy per particle / contact energy at
                                         // overlap_tolerance, -
  long check_interval = 50;              // steps between convergence checks
  long max_stage_steps = 50000;          // step budget of one stage (and of the final relaxation)
  // Engine model for the expansion: frictionless contacts (friction and k_T/k_N are set to 0
  // whatever `packing_material` says), Cundall local damping.
  std::string contact_law = "linear";    // "linear" or "hertz_mindlin"
  Material packing_material = default_packing_material();
  double local_damping = 0.3;
  // Fraction of the contact half period per step.  Below the engine's 0.2: a sphere held by z
  // contacts vibrates up to sqrt(z) faster than one contact, and the dashpots lower the stable
  // step further (0.2 with restitution 0.2 diverged in trials).
  double safety = 0.15;
  // Verlet skin, of the mean radius (engine default 0.5): spheres barely move in a stage, so a
  // thin skin lists fewer idle pairs without frequent rebuilds (0.1-0.5 timed alike in trials).
  double skin_fraction = 0.1;
};

struct PackingReport {
  double target_porosity = 0.0;
  double porosity = 0.0;           // achieved (porosity() of the result)
  double radius_scale = 1.0;       // common factor applied to the drawn radii (s_t)
  double max_overlap = 0.0;        // largest overlap at the end, of the smaller radius
  double kinetic_energy = 0.0;     // at the end, J
  double initial_porosity = 0.0;   // after insertion
  long count = 0;
  int stages = 0;                  // radius-expansion stages including the final relaxation
  long steps = 0;                  // DEM steps in all
};

struct RandomPacking {
  PackingSpec packing;
  PackingReport report;
};

RandomPacking random_packing(const Region& region, const SizeDistribution& sizes, const RandomPackingOptions& options);

}  // namespace porescale

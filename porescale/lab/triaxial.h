// Triaxial and unconfined compression (UCS) tests, `[test] kind = "triaxial"` (seed section
// 5.3): a cylindrical (or cuboid) bonded sample between two platens and a servo-controlled
// lateral boundary (lab/cell.h: the seed's segmented servo membrane, 10 x 12 segments by default).
//
//   [test]
//   kind = "triaxial"
//   shape = "cylinder"            # or "cuboid" (box = {lo = [...], hi = [...]}, six walls)
//   radius = "0.635 mm"           # cylinder; default: from the particles (centre, radius, height)
//   height = "2.54 mm"
//   membrane_segments = [10, 12]  # around x along the axis
//   confining_stress = "0.69 MPa" # sigma_3; 0: UCS (no lateral boundary)
//   seating_stress = "0.1 MPa"    # UCS only: platen stress of the consolidation stage
//   axial_strain_rate = "10 1/s"  # platens approach at rate H0/2 each
//   max_axial_strain = 0.05       # end of the test at the latest
//   end_strain_ratio = 2.0        # end once eps_a >= ratio x strain at peak and q has dropped
//   end_drop = 0.2                #   below (1 - end_drop) x peak (0: run to max_axial_strain)
//   min_axial_strain = 0.002      #   and eps_a >= this (start-of-shear transients are no peak)
//   max_velocity = "0.5 m/s"      # servo speed limit of platens and membrane (as box cells)
//   wall_material = "name"        # default: a frictionless copy of the first material (lubricated)
//   platen_material = "name"      # the platens' own (default wall_material), e.g. rough platens
//   lateral_material = "name"     # the membrane's own (default wall_material)
//   record_every = 100            # steps between curve points
//   equilibrium_* keys            # consolidation end criterion (lab_test.h)
//
// Stages: "consolidate" (platens and membrane servo to sigma_3, or the platens to the seating
// stress for a UCS, until lab::Equilibrium on the platens' and the membrane's mean stress, each
// segment within 5x the tolerance), then "shear" (platens at constant speed, membrane
// holding sigma_3, the rows following the platens) until the end criterion.
//
// Measured at each curve point (compression positive; strains from the start of shear):
//   eps_a = (H0 - H)/H0 from the platens; eps_r = (R0 - R)/R0 from the membrane (mean segment
//   radius; cuboid: mean width) and, as in the seed, from the particles at mid-height: the ring
//   of particles within `mid_band` x H0 of mid-height whose centres lie within one largest
//   diameter of the surface, eps_r = -(sum rho_i - sum rho_i0) / sum rho_i0 over the ring;
//   eps_v = eps_a + 2 eps_r; sigma_1 = platen force / pi R^2; sigma_3 the membrane's
//   (force / area over all segments); q = sigma_1 - sigma_3; broken bonds by mode; the kinetic
//   ratio (kinetic / stored elastic energy).
// Summary (lab/analysis.h): tangent E and nu at 40% of peak (nu from the membrane, and from the
// particles), peak and residual q, strain at peak, BI_p (Eq. 5.1), crack counts at peak and at the
// end, how well sigma_3 was held (mean, 95th percentile and max over the curve points of the
// relative deviation of the membrane's stress, over the whole curve and up to the peak, and of the
// largest segment deviation averaged over each `record_every` window), the quasi-static indicators (largest
// kinetic ratio during shear, inertial number I = rate d_mean sqrt(rho / sigma_3)), and the wall time
// to 1.5 x the strain at peak (benchmark).
// Limits: strains are engineering strains from the start of shear; sigma_1 uses the mean
// membrane radius (uniform bulge); a sample under a UCS has no lateral boundary, so eps_r there
// comes from the particles only.
#pragma once
#include <memory>

#include "lab/cell.h"
#include "lab/lab_test.h"
#include "lab/staged_test.h"

namespace porescale::lab {

struct TriaxialSettings {
  std::string shape = "cylinder";
  double confining_stress = 0.0;      // Pa
  double seating_stress = 1e5;        // Pa (UCS)
  double axial_strain_rate = 10.0;    // 1/s
  double max_axial_strain = 0.05;
  double end_strain_ratio = 2.0;
  double end_drop = 0.2;
  double min_axial_strain = 0.002;    // the post-peak end criterion applies only beyond it
  double max_velocity = 0.5;          // m/s, the servo speed limit
  double mid_band = 0.1;              // fraction of H0 each side of mid-height
  long record_every = 100;
  int segments_theta = 10, segments_z = 12;
  EquilibriumCriterion equilibrium;
};

// One curve point.
struct TriaxialPoint {
  double axial_strain = 0, radial_strain = 0, radial_strain_particles = 0, volumetric_strain = 0;
  double sigma1 = 0, sigma3 = 0, deviatoric = 0;  // Pa
  double segment_deviation = 0;                    // largest segment |sigma - sigma_3| / sigma_3 (window mean)
  double kinetic_ratio = 0;
  long tensile = 0, shear = 0, mixed = 0;          // broken bonds since the start of shear
  double time = 0;
  long step = 0;
};

class TriaxialTest final : public StagedTest {
 public:
  const char* kind() const override { return "triaxial"; }
  void configure(const porelab::TomlTable& t, Simulation& sim, uint64_t seed) override;
  void start(Simulation& sim) override;
  bool control(Simulation& sim) override;
  void observe(const Simulation& sim) override;
  std::vector<std::string> series_columns() const override;
  std::vector<double> series_row(const Simulation& sim) const override;
  nlohmann::json summary(const Simulation& sim) const override;
  std::string progress() const override;
  long expected_steps(const Simulation& sim) const override;

  const std::vector<TriaxialPoint>& curve() const { return curve_; }
  const TriaxialSettings& settings() const { return s_; }

 protected:
  void attach(Simulation& sim) override { cell_->attach(sim); }
  void update_cell() override { cell_->update(); }
  void write_fields(nlohmann::json& j) const override;
  void read_fields(const nlohmann::json& j) override;

 private:
  // 0 consolidate, 1 shear, 2 done (the series column test_stage_1)
  int stage_number() const { return finished_ ? 2 : static_cast<int>(stages_.size()) - 1; }
  template <class Self, class F>
  static void fields(Self& s, F&& f);
  void begin_shear(const Simulation& sim);
  TriaxialPoint measure(const Simulation& sim) const;
  void count_breaks(const Simulation& sim);
  double ring_radial_strain(const Simulation& sim) const;

  TriaxialSettings s_;
  std::unique_ptr<Cell> cell_;
  // shear reference
  double height0_ = 0, size0_ = 0, mean_diameter_ = 0, density_ = 0;
  Vec3 ring_centre_ = Vec3::Zero();
  std::vector<int64_t> ring_ids_;
  std::vector<double> ring_rho0_;
  size_t breaks_seen_ = 0;
  long tensile_ = 0, shear_ = 0, mixed_ = 0;
  double segment_dev_sum_ = 0;
  long segment_dev_count_ = 0;
  std::vector<TriaxialPoint> curve_;
  double peak_ = 0, strain_at_peak_ = 0;
  std::string end_reason_;
  bool has_membrane_ = false;
};

}  // namespace porescale::lab

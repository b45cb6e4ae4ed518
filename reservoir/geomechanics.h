// Geomechanics around the depleting layer.
//
// Surface subsidence (Geertsma 1973, "Land subsidence above compacting oil and gas reservoirs",
// JPT 25:734): a disc of radius R at depth D in a homogeneous elastic half-space (Poisson nu)
// compacting uniformly by dh subsides the surface above its centre by
//   u_z(0) = 2 (1 - nu) dh (1 - D / sqrt(D^2 + R^2)),
// so a ring [a, b] contributes 2 (1 - nu) dh (D/sqrt(D^2 + a^2) - D/sqrt(D^2 + b^2)) (superposition).
// Limits: the reservoir and the overburden share one elastic modulus (no rigid basement); D >> h.
//
// Stress transfer (seed sec. 5.4.2): a column of bonded horizontal layers j (thickness h_j,
// plane-strain modulus M_j = E_j/(1 - nu_j^2)) carries a constant far-field horizontal force per
// unit length F = sum_j h_j sigma_j (effective sigma_xx, compression positive).  A weakening layer
// (dissolution, reaction progress lambda) loses stiffness, E_j(lambda) = E_j e(lambda)/e(lambda_0),
// and the stress it holds at unchanged strain, sigma_j^free = sigma_j0 r(lambda)/r(lambda_0), with
// e = youngs_Pa and r = sigma_xx_over_initial from a dissolution-weakening table.  Force balance and
// one common horizontal strain increment de (strain compatibility) give
//   de = sum_j h_j (sigma_j0 - sigma_j^free) / sum_j h_j M_j(lambda),   sigma_j = sigma_j^free + M_j de,
// so the stress the weakened layer sheds is carried by the stiff ones; sum_j h_j sigma_j = F exactly.
// Coulomb failure stress on the optimally oriented fault of friction mu in the (x, z) plane with
// effective principal stresses s1 >= s3 (the layer's sigma_xx and its constant sigma_v):
//   CFS = (s1 - s3)/2 sqrt(1 + mu^2) - mu (s1 + s3)/2,   dCFS = CFS(t) - CFS(0)  (> 0: toward failure).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "table.h"

namespace reservoir {

double geertsma_ring_subsidence(double inner_radius, double outer_radius, double compaction, double depth, double poisson);

struct Layer {
  std::string name;
  double thickness = 0, youngs_Pa = 0, poisson = 0.25;
  double sigma_h_Pa = 0;  // initial effective horizontal stress (sigma_xx)
  double sigma_v_Pa = 0;  // effective vertical stress (constant)
  bool weakens = false;
  double modulus() const { return youngs_Pa / (1 - poisson * poisson); }
};

// lambda(t): a schedule (linear between points, constant beyond) or first-order reaction
// d lambda/dt = -rate (lambda - lambda_final).
struct LambdaLaw {
  enum class Kind { schedule, first_order };
  Kind kind = Kind::first_order;
  std::vector<double> times_s, values;
  double initial = 0.8, final_value = 0.4, rate_per_s = 0;
  double operator()(double t) const;
};

struct WeakeningTable {
  std::shared_ptr<const upscale::Table1D> youngs, sigma_ratio;  // over lambda
  std::shared_ptr<const upscale::Table1D> strength;            // peak_over_intact or peak_Pa over lambda, where the table has it
};

struct ColumnState {
  double lambda = 0, strain_increment = 0;
  std::vector<double> sigma_h_Pa, dsigma_h_Pa, dcfs_Pa;
  double force_N_per_m = 0;  // sum_j h_j sigma_j in total stress (effective plus the reservoir's alpha dp)
};

// What drives the column at one time.  The weakening layers (`weakens`, the reservoir) also carry
// the reservoir's pore-pressure change dp: their effective vertical stress changes by dsigma_v and,
// at unchanged lateral strain (the uniaxial-strain path), their effective horizontal stress by
// dsigma_h_path (K0 dsigma_v from the table's k0_ratio, or the poroelastic nu/(1 - nu) dsigma_v,
// i.e. a total-stress change alpha (1 - 2 nu)/(1 - nu) dp).  Their free stress at unchanged strain
// is then (sigma_h0 + dsigma_h_path) r(lambda)/r(lambda_0) effective, plus alpha dp in total; the
// force balance is on total stress, sum_j h_j (sigma'_j + alpha_j dp_j) = F, so
//   de = sum_j h_j (sigma_j0 - sigma_j^free,total) / sum_j h_j M_j(lambda),  sigma'_j = sigma'_j^free + M_j de.
struct ColumnDrivers {
  double lambda = 0;
  double dsigma_v_Pa = 0, dsigma_h_path_Pa = 0, dp_Pa = 0, biot = 1;
};

class StressTransfer {
 public:
  StressTransfer(std::vector<Layer> layers, WeakeningTable table, double lambda0, double friction);
  ColumnState at(double lambda) const { return at(ColumnDrivers{lambda}); }
  ColumnState at(const ColumnDrivers& drivers) const;
  double lambda0() const { return lambda0_; }
  const std::vector<Layer>& layers() const { return layers_; }
  double initial_force() const;
  static double coulomb(double sigma_h, double sigma_v, double friction);

 private:
  std::vector<Layer> layers_;
  WeakeningTable table_;
  double lambda0_, friction_;
};

}  // namespace reservoir

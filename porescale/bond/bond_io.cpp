#include "bond/bond_io.h"

#include <fmt/format.h>

#include "bond/fragments.h"

namespace porescale {
namespace {

template <class T, class F>
std::vector<T> column(const std::vector<BondValues>& v, F f) {
  std::vector<T> out;
  out.reserve(v.size());
  for (const auto& x : v) out.push_back(f(x));
  return out;
}

void unit(porelab::h5::Dataset d, const char* u) { d.set_attribute("unit", std::string(u)); }

template <class T>
std::vector<T> rows(const porelab::h5::Group& g, const std::string& name, size_t n) {
  std::vector<T> v = g.read<T>(name);
  if (v.size() != n) throw Error(fmt::format("checkpoint: '{}/{}' holds {} values, expected {}", g.where(), name, v.size(), n));
  return v;
}

std::vector<Vec3> vec_rows(const porelab::h5::Group& g, const std::string& name, size_t n) {
  std::vector<Vec3> v = g.read_vec3(name);
  if (v.size() != n) throw Error(fmt::format("checkpoint: '{}/{}' holds {} rows, expected {}", g.where(), name, v.size(), n));
  return v;
}

}  // namespace

void write_bond_state(porelab::h5::Group& g, const BondModel& b) {
  g.set_attribute("count", static_cast<int64_t>(b.size()));
  g.set_attribute("made", static_cast<int64_t>(b.made()));
  g.set_attribute("cementation_time_s", b.report.time);
  g.set_attribute("cementation_bonds_made", static_cast<int64_t>(b.report.bonds_made));
  g.set_attribute("cementation_particles", static_cast<int64_t>(b.report.particles));
  g.set_attribute("removed_particles", static_cast<int64_t>(b.report.removed_particles));
  g.set_attribute("removed_bonds", static_cast<int64_t>(b.report.removed_bonds));
  g.set_attribute("cementation_lambda_mean", b.report.lambda_mean);
  g.set_attribute("bulk_volume_m3", b.report.bulk_volume);
  g.write("i", b.i());
  g.write("j", b.j());
  g.write("id_i", b.id_i());
  g.write("id_j", b.id_j());
  g.write("arm_i", b.arm_i());
  g.write("arm_j", b.arm_j());
  g.write("q_ref_wxyz", b.q_ref());
  g.write("length", b.length());
  g.write("youngs", column<double>(b.values(), [](const BondValues& v) { return v.youngs; }));
  g.write("shear_modulus", column<double>(b.values(), [](const BondValues& v) { return v.shear_modulus; }));
  g.write("lambda", column<double>(b.values(), [](const BondValues& v) { return v.lambda; }));
  g.write("tensile_strength", column<double>(b.values(), [](const BondValues& v) { return v.tensile_strength; }));
  g.write("shear_strength", column<double>(b.values(), [](const BondValues& v) { return v.shear_strength; }));
  g.write("damping", column<double>(b.values(), [](const BondValues& v) { return v.damping; }));
  g.write("set", column<int32_t>(b.values(), [](const BondValues& v) { return v.set; }));
  g.write("bending_contribution", column<double>(b.values(), [](const BondValues& v) { return v.bending_contribution; }));
  g.write("twist_contribution", column<double>(b.values(), [](const BondValues& v) { return v.twist_contribution; }));
  write_bond_breaks(g, "breaks", b.breaks());
}

void read_bond_state(const porelab::h5::Group& g, const ParticleStore& p, BondModel& out) {
  const size_t n = static_cast<size_t>(g.int_attribute("count"));
  BondModel b;
  BondModel::Arrays a;
  a.i = rows<uint32_t>(g, "i", n);
  a.j = rows<uint32_t>(g, "j", n);
  a.id_i = rows<int64_t>(g, "id_i", n);
  a.id_j = rows<int64_t>(g, "id_j", n);
  a.arm_i = vec_rows(g, "arm_i", n);
  a.arm_j = vec_rows(g, "arm_j", n);
  {
    const std::vector<double> q = rows<double>(g, "q_ref_wxyz", 4 * n);
    a.q_ref.resize(n);
    for (size_t k = 0; k < n; ++k) a.q_ref[k] = Quat(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
  }
  a.length = rows<double>(g, "length", n);
  const auto E = rows<double>(g, "youngs", n), G = rows<double>(g, "shear_modulus", n), L = rows<double>(g, "lambda", n),
             S = rows<double>(g, "tensile_strength", n), T = rows<double>(g, "shear_strength", n), D = rows<double>(g, "damping", n);
  const auto set = rows<int32_t>(g, "set", n);
  const auto beta_b = rows<double>(g, "bending_contribution", n), beta_t = rows<double>(g, "twist_contribution", n);
  a.values.resize(n);
  for (size_t k = 0; k < n; ++k) a.values[k] = BondValues{E[k], G[k], L[k], S[k], T[k], D[k], set[k], beta_b[k], beta_t[k]};
  b.restore(std::move(a), p, fmt::format("checkpoint: '{}'", g.where()));
  // break records
  const porelab::h5::Group br = g.group("breaks");
  const auto time = br.read<double>("time");
  const size_t m = time.size();
  const auto mid = vec_rows(br, "midpoint", m);
  const auto bi = rows<int64_t>(br, "id_i", m), bj = rows<int64_t>(br, "id_j", m);
  const auto mode = rows<int32_t>(br, "mode", m);
  const auto sg = rows<double>(br, "sigma", m), ta = rows<double>(br, "tau", m);
  for (size_t k = 0; k < m; ++k) b.breaks().push_back(BondBreak{time[k], mid[k], bi[k], bj[k], static_cast<BreakMode>(mode[k]), sg[k], ta[k]});
  b.set_made(g.int_attribute("made"));
  b.report.time = g.double_attribute("cementation_time_s");
  b.report.bonds_made = g.int_attribute("cementation_bonds_made");
  b.report.particles = g.int_attribute("cementation_particles");
  b.report.removed_particles = g.int_attribute("removed_particles");
  b.report.removed_bonds = g.int_attribute("removed_bonds");
  b.report.lambda_mean = g.double_attribute("cementation_lambda_mean");
  b.report.bulk_volume = g.double_attribute("bulk_volume_m3");
  out = std::move(b);
}

void write_bond_breaks(porelab::h5::Group& parent, const std::string& name, const std::vector<BondBreak>& breaks) {
  if (parent.exists(name)) parent.remove(name);
  porelab::h5::Group g = parent.create_group(name);
  std::vector<double> time, sigma, tau;
  std::vector<Vec3> mid;
  std::vector<int64_t> a, b;
  std::vector<int32_t> mode;
  for (const auto& r : breaks) {
    time.push_back(r.time);
    mid.push_back(r.midpoint);
    a.push_back(r.id_i);
    b.push_back(r.id_j);
    mode.push_back(static_cast<int32_t>(r.mode));
    sigma.push_back(r.sigma);
    tau.push_back(r.tau);
  }
  g.set_attribute("count", static_cast<int64_t>(breaks.size()));
  unit(g.write("time", time), "s");
  unit(g.write("midpoint", mid), "m");
  unit(g.write("id_i", a), "1");
  unit(g.write("id_j", b), "1");
  porelab::h5::Dataset dm = g.write("mode", mode);
  dm.set_attribute("unit", std::string("1"));
  dm.set_attribute("modes", std::string("1 tensile, 2 shear, 3 both"));
  unit(g.write("sigma", sigma), "Pa");
  unit(g.write("tau", tau), "Pa");
}

void write_bond_frame(porelab::h5::Group& frame, const BondModel& bonds, const ParticleStore& p) {
  porelab::h5::Group g = frame.create_group("bonds");
  unit(g.write("id_i", bonds.id_i()), "1");
  unit(g.write("id_j", bonds.id_j()), "1");
  std::vector<double> s(bonds.sigma()), t(bonds.tau());
  s.resize(bonds.size(), 0.0);
  t.resize(bonds.size(), 0.0);
  unit(g.write("sigma", s), "Pa");
  unit(g.write("tau", t), "Pa");
  std::vector<int64_t> ends(2 * bonds.size());
  std::vector<double> lambda(bonds.size());
  for (size_t b = 0; b < bonds.size(); ++b) {
    ends[2 * b] = bonds.i()[b];
    ends[2 * b + 1] = bonds.j()[b];
    lambda[b] = bonds.values()[b].lambda;
  }
  unit(g.write("connectivity", ends, bonds.size(), 2), "1");
  unit(g.write("lambda", lambda), "1");
  const FragmentAnalysis f = fragments(p.size(), bonds);
  const std::vector<double> diameters = fragment_diameters(f, p);
  std::vector<int64_t> label(f.label.begin(), f.label.end());
  std::vector<double> size(p.size());
  for (size_t k = 0; k < p.size(); ++k) size[k] = diameters[f.label[k]];
  unit(g.write("fragment", label), "1");
  unit(g.write("fragment_diameter", size), "m");
  const FragmentDistribution psd = fragment_distribution(diameters);
  unit(g.write("fragment_size_classes", psd.size_m), "m");
  unit(g.write("fragment_volume_percent_passing", psd.volume_percent_passing), "%");
  g.set_attribute("fragments", static_cast<int64_t>(psd.count));
  g.set_attribute("fragment_harmonic_mean_diameter_m", psd.harmonic_mean_m);
}

}  // namespace porescale

// porescale bench: particle-steps per second of the engine on data/bench/packing10k.toml (10,000
// Hertz-Mindlin spheres settling in a box of five planes, then the dense pile), at each thread
// count, optionally beside LIGGGHTS on the identical scene in the same run (--peers); with
// --bonded the bonded sample data/bench/bonded8k.toml, beside YADE's analogue (--peers).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "app/commands.h"
#include "bond/bond_model.h"
#include "engine/simulation.h"
#include "scene/scene.h"

namespace porescale::app {

std::string data_dir() {
  if (const char* d = std::getenv("PORELAB_DATA")) return d;
  return PORELAB_DATA_DIR;
}

namespace {

struct Figure {
  std::string code, phase;
  int threads;
  long steps;
  double seconds, rate, contacts;
  int round = 0;
};

std::string run_capture(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return out;
  while (fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  return out;
}

double field(const std::string& line, const std::string& key) {
  const auto p = line.find(key + "=");
  return p == std::string::npos ? NAN : std::atof(line.c_str() + p + key.size() + 1);
}

// Benchmark B: the bonded sample (data/bench/bonded8k.toml), particle-steps/s and bond-steps/s.
int bench_bonded(const BenchOptions& o) {
  const std::string scene_path = o.scene.empty() ? data_dir() + "/bench/bonded8k.toml" : o.scene;
  fmt::print("porescale bench --bonded: {}\n", scene_path);
  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv);
    csv << "code,threads,steps,seconds_s,particle_steps_per_s,bond_steps_per_s,bonds_1,broken_1,contacts_per_particle_1\n";
  }
  std::map<int, double> rates;
  for (int t : o.threads) {
    Simulation sim;
    load_scene(scene_path, sim);
    sim.settings().threads = t;
    sim.initialize();
    const BondModel* b = sim.bond_model();
    const double bonds0 = b ? static_cast<double>(b->size()) : 0.0;
    if (t == o.threads.front())
      fmt::print("{} particles, {} bonds ({:.2f} per particle), dt = {:.4g} s ({})\n", sim.particles().size(), bonds0,
                 b ? b->bonds_per_particle(sim.particles().size()) : 0.0, sim.dt(), sim.time_scale().limit);
    const auto t0 = std::chrono::steady_clock::now();
    double bond_steps = 0;
    for (long s = 0; s < o.bonded_steps; ++s) {
      sim.step();
      bond_steps += b ? static_cast<double>(b->size()) : 0.0;
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = static_cast<double>(sim.particles().size());
    const double rate = n * static_cast<double>(o.bonded_steps) / sec, brate = bond_steps / sec;
    const double cpp = 2.0 * static_cast<double>(sim.touching_pairs()) / n;
    const size_t broken = b ? b->breaks().size() : 0;
    fmt::print("porelab bonded threads {}  {:6d} steps  {:7.2f} s  {:.3g} particle-steps/s  {:.3g} bond-steps/s  {} bonds broke  "
               "{:.3f} contacts/particle\n",
               t, o.bonded_steps, sec, rate, brate, broken, cpp);
    std::fflush(stdout);
    if (csv) csv << fmt::format("porelab,{},{},{:.6g},{:.6g},{:.6g},{},{},{:.6g}\n", t, o.bonded_steps, sec, rate, brate, bonds0, broken, cpp);
    rates[t] = rate;
  }
  if (o.peers) {
    // YADE 2023.02 on its analogue of the scene (data/bench/peers/yade_bonded.py), same run
    const std::string script = data_dir() + "/bench/peers/run_yade_bonded.sh";
    fmt::print("\n");
    for (int t : o.threads) {
      const std::string out = run_capture(fmt::format("bash '{}' {} {} 2>&1", script, t, o.bonded_steps));
      const auto p = out.find("yade phase=bonded");
      if (p == std::string::npos) {
        fmt::print("yade at {} cores did not run:\n{}\n", t, out);
        continue;
      }
      const std::string line = out.substr(p, out.find('\n', p) - p);
      const double rate = field(line, "particle_steps_per_s"), bonds = field(line, "bonds");
      fmt::print("yade    bonded threads {}  {:6.0f} steps  {:7.2f} s  {:.3g} particle-steps/s  ({:.0f} bonds)   porelab / yade: {:.2f}x\n", t,
                 field(line, "steps"), field(line, "wall_s"), rate, bonds, rates[t] / rate);
      if (csv) csv << fmt::format("yade,{},{:.0f},{:.6g},{:.6g},,{:.0f},,\n", t, field(line, "steps"), field(line, "wall_s"), rate, bonds);
    }
  }
  return 0;
}

}  // namespace

int bench(const BenchOptions& o) {
  if (o.bonded) return bench_bonded(o);
  const std::string scene_path = o.scene.empty() ? data_dir() + "/bench/packing10k.toml" : o.scene;
  std::vector<Figure> figures;
  fmt::print("porescale bench: {}\n", scene_path);
#if defined(__AVX512F__)
  fmt::print("build: -march=native (AVX-512)\n");
#elif defined(__AVX2__)
  fmt::print("build: -march=native (AVX2)\n");
#else
  fmt::print("build: generic x86-64 (no -march=native)\n");
#endif
  // Rounds of (porelab at t threads, then LIGGGHTS at t cores) for each t: the two codes of a
  // comparison run minutes apart at most, so that the VM's slow and fast stretches (±30% here)
  // fall on both; the ratio reported is the median over the rounds of each round's ratio.
  auto run_porelab = [&](int t, int round) {
    Simulation sim;
    Scene scene = load_scene(scene_path, sim);
    sim.settings().threads = t;  // over the scene's own `threads` key
    sim.initialize();
    if (t == o.threads.front() && round == 0)
      fmt::print("{} particles, dt = {:.4g} s = {} x {:.4g} s ({}), skin {:.3g} m\n", sim.particles().size(), sim.dt(), sim.settings().safety,
                 sim.time_scale().time, sim.time_scale().limit, sim.skin());
    const double n = static_cast<double>(sim.particles().size());
    auto phase = [&](const char* name, long steps) {
      const long b0 = sim.neighbor_builds();
      const auto t0 = std::chrono::steady_clock::now();
      sim.run(steps);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpp = 2.0 * static_cast<double>(sim.touching_pairs()) / n;
      figures.push_back({"porelab", name, t, steps, s, n * static_cast<double>(steps) / s, cpp, round});
      fmt::print("porelab  {:6s} threads {}  {:6d} steps  {:7.2f} s  {:.3g} particle-steps/s  {:.3f} contacts/particle  {} rebuilds\n", name,
                 t, steps, s, n * static_cast<double>(steps) / s, cpp, sim.neighbor_builds() - b0);
      std::fflush(stdout);
    };
    phase("settle", o.settle_steps);
    phase("dense", o.dense_steps);
  };
  auto run_liggghts = [&](int t, int round) {
    const std::string script = data_dir() + "/bench/peers/run_liggghts.sh";
    const std::string cmd = fmt::format("DENSE_STEPS={} bash '{}' '' {} {} 2>&1", o.dense_steps, script, t, o.settle_steps);
    const std::string out = run_capture(cmd);
    std::istringstream in(out);
    std::string line;
    bool any = false;
    while (std::getline(in, line)) {
      if (line.rfind("liggghts ", 0) != 0) continue;
      any = true;
      Figure f{"liggghts", line.find("phase=settle") != std::string::npos ? "settle" : "dense", t,
               static_cast<long>(field(line, "steps")), field(line, "loop_s"), field(line, "particle_steps_per_s"),
               field(line, "contacts_per_particle"), round};
      figures.push_back(f);
      fmt::print("liggghts {:6s} threads {}  {:6d} steps  {:7.2f} s  {:.3g} particle-steps/s  {:.3f} contacts/particle\n", f.phase, t,
                 f.steps, f.seconds, f.rate, f.contacts);
    }
    if (!any) fmt::print("liggghts at {} cores did not run:\n{}\n", t, out);
  };
  for (int round = 0; round < o.rounds; ++round) {
    if (o.rounds > 1) fmt::print("round {} of {}\n", round + 1, o.rounds);
    for (int t : o.threads) {
      run_porelab(t, round);
      if (o.peers) run_liggghts(t, round);
    }
  }
  if (o.peers) {
    fmt::print("\nratio porelab / liggghts (each round's codes run back to back; median over {} round(s)):\n", o.rounds);
    for (int t : o.threads)
      for (const char* ph : {"settle", "dense"}) {
        std::vector<double> ratios;
        for (const auto& a : figures)
          for (const auto& b : figures)
            if (a.code == "porelab" && b.code == "liggghts" && a.phase == ph && b.phase == ph && a.threads == t && b.threads == t &&
                a.round == b.round)
              ratios.push_back(a.rate / b.rate);
        if (ratios.empty()) continue;
        std::sort(ratios.begin(), ratios.end());
        const size_t k = ratios.size();
        const double median = k % 2 ? ratios[k / 2] : 0.5 * (ratios[k / 2 - 1] + ratios[k / 2]);
        fmt::print("  {:6s} threads {}: {:.2f}x  (rounds: {:.2f})\n", ph, t, median, fmt::join(ratios, ", "));
      }
  }
  if (!o.csv.empty()) {
    std::ofstream c(o.csv);
    c << "code,phase,threads,round,steps,seconds_s,particle_steps_per_s,contacts_per_particle_1\n";
    for (const auto& f : figures)
      c << fmt::format("{},{},{},{},{},{:.6g},{:.6g},{:.6g}\n", f.code, f.phase, f.threads, f.round + 1, f.steps, f.seconds, f.rate,
                       f.contacts);
    fmt::print("wrote {}\n", o.csv);
  }
  return 0;
}

}  // namespace porescale::app

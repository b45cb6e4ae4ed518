// The `porescale` command's sub-commands (main.cpp wires them to CLI11).
#pragma once
#include <string>
#include <vector>

namespace porescale::app {

struct BenchOptions {
  std::string scene;               // default: data/bench/packing10k.toml
  std::vector<int> threads{1, 2};
  long settle_steps = 20000;
  long dense_steps = 5000;
  bool peers = false;              // also run LIGGGHTS on the same scene (data/bench/peers)
  int rounds = 1;                  // repetitions, each code back to back per thread count
  std::string csv;                 // optional CSV of the figures
  bool bonded = false;             // benchmark B instead: data/bench/bonded8k.toml (bonded-particle model)
  long bonded_steps = 3000;
};
int bench(const BenchOptions& o);

struct AccuracyOptions {
  std::string csv = "accuracy.csv";
  bool quick = false;  // fewer points (used by the tests)
  bool lab = false;    // the virtual lab's knobs (triaxial at 0.69 MPa): minutes, not seconds
  bool engine = true;  // the engine's knobs (time step, skin)
};
int accuracy(const AccuracyOptions& o);

// Directory of the project's data/ (compiled in; overridable with PORELAB_DATA).
std::string data_dir();

}  // namespace porescale::app

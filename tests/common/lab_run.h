// A lab-test scene run as the runner runs it (run/runner.cpp) without output: control, step,
// observe until the test ends (or max_steps); its summary.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "engine/simulation.h"
#include "lab/lab_test.h"
#include "scene/scene.h"

namespace porelab_test {

inline nlohmann::json run_lab_test(const std::string& text, long max_steps = 2000000) {
  porescale::Simulation sim;
  porescale::Scene scene = porescale::load_scene_text(text, "test.toml", sim);
  porescale::initialize_scene(scene, sim);
  scene.test->start(sim);
  for (long s = 0; s < max_steps && scene.test->control(sim); ++s) {
    sim.step();
    scene.test->observe(sim);
  }
  return scene.test->summary(sim);
}

}  // namespace porelab_test

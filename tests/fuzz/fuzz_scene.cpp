// Fuzz target: the scene reader, porescale::load_scene_text, on the input as scene TOML text.
// The scene's path is in data/scenes/, so that relative particle files in the seeds resolve.
#include "fuzz_input.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = porelab_fuzz::as_text(data, size);
  porelab_fuzz::reject_quietly([&] {
    porescale::Simulation sim;
    porescale::load_scene_text(text, PORELAB_DATA_DIR "/scenes/fuzz_input.toml", sim);
  });
  return 0;
}

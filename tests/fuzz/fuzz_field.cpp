// Fuzz target: the reservoir field reader, reservoir::load_field_text, on the input as field TOML
// text.  The field's path is in data/fields/, so that the seeds' relative table paths resolve.
#include "field.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = porelab_fuzz::as_text(data, size);
  porelab_fuzz::reject_quietly([&] { reservoir::load_field_text(text, PORELAB_DATA_DIR "/fields/fuzz_input.toml"); });
  return 0;
}

// Fuzz target: the particle file reader, porescale::read_particle_file, on the input written to a
// private temporary file.
#include "pack/particle_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const porelab_fuzz::TempFile file(data, size);
  porelab_fuzz::reject_quietly([&] { porescale::read_particle_file(file.path()); });
  return 0;
}

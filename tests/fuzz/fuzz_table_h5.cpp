// Fuzz target: the table reader, upscale::read_table, on the input written to a private temporary
// .h5 file (the HDF5 table schema: /tables/<name> with 1-D datasets and string attributes).
#include "fuzz_input.h"
#include "table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const porelab_fuzz::TempFile file(data, size, ".h5");
  porelab_fuzz::reject_quietly([&] { upscale::read_table(file.path()); });
  return 0;
}

// Fuzz target: the table reader, upscale::read_table, on the input written to a private temporary
// .csv file (read_table picks the CSV reader by the extension).
#include "fuzz_input.h"
#include "table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const porelab_fuzz::TempFile file(data, size, ".csv");
  porelab_fuzz::reject_quietly([&] { upscale::read_table(file.path()); });
  return 0;
}

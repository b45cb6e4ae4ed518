// Fuzz target: the ROCKTAB reader, upscale::read_rocktab, on the input written to a private
// temporary file, with the Ewing Bank references (sigma_v = 76 MPa, alpha = 1, porosity 0.3 and
// permeability 1e-13 m^2 where the multipliers are 1).
#include "fuzz_input.h"
#include "table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const porelab_fuzz::TempFile file(data, size, ".inc");
  porelab_fuzz::reject_quietly([&] { upscale::read_rocktab(file.path(), 76e6, 1.0, 0.3, 1e-13); });
  return 0;
}

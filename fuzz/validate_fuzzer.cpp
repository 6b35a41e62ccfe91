// libFuzzer target "validate": the first byte picks a reader (vtk, vtu, off, tetgen, gmsh, plot3d, or detection
// by content), the rest is its input; on every accepted mesh the CGAL validator and the repairs run and must
// agree with themselves and with the renderer's frame setup (fuzzValidate in fuzz/fuzz_checks.h).
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(tetscan::fuzzValidate, data, size);
}

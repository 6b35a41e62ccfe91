// libFuzzer target "vtk_round_trip": what the VTK legacy reader accepts is written (ASCII and binary) and read
// back; points (bit for bit), tets and fields must come back unchanged.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(tetscan::fuzzVtkRoundTrip, data, size);
}

// libFuzzer target "plot3d": the PLOT3D reader. The input is the grid (fuzz.xyz), optionally followed by the separator line
// kCompanionSeparator and the solution (fuzz.q, served from memory by the FileLoader); accepted meshes must be
// consistent, rejections must name one of the two files.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(
        [](std::string_view input) { return tetscan::readFuzzInput(tetscan::FuzzFormat::Plot3d, input, "plot3d"); }, data, size);
}

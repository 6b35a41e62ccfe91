// libFuzzer target "vtk_legacy": the VTK legacy reader (ASCII and binary); accepted meshes must be consistent, rejections must name the file.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(
        [](std::string_view input) { return tetscan::readFuzzInput(tetscan::FuzzFormat::VtkLegacy, input, "vtk_legacy"); }, data, size);
}

// libFuzzer target "vtu": the VTK XML (.vtu) reader (ascii, base64, appended raw, zlib); accepted meshes must be consistent, rejections must name the file.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(
        [](std::string_view input) { return tetscan::readFuzzInput(tetscan::FuzzFormat::Vtu, input, "vtu"); }, data, size);
}

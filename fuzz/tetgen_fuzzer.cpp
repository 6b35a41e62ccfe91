// libFuzzer target "tetgen": the TetGen reader. The input is fuzz.node, then the separator line kCompanionSeparator, then fuzz.ele
// (served to the reader from memory by the FileLoader); accepted meshes must be consistent, rejections must name
// one of the two files.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(
        [](std::string_view input) { return tetscan::readFuzzInput(tetscan::FuzzFormat::TetGen, input, "tetgen"); }, data, size);
}

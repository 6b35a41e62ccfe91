// libFuzzer target "gunzip": gzip decompression with a 64 KiB limit; accepted data must start with the gzip
// magic and stay within the limit, corrupt or over-limit data must be a clean InputError naming the file.
// The check code is fuzz/fuzz_checks.h, shared with tests/fuzz_regression_test.cpp.
#include "fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(tetscan::fuzzGunzip, data, size);
}

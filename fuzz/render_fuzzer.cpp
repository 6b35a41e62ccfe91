// libFuzzer target "render": structure-aware; the bytes decode into a valid jittered-grid mesh and a view at
// 4x4 to 12x12 pixels, rendered by the production renderer (accurate) and the oracle, which must agree within
// 1e-4 per channel with no NaN, values in [0, 1] and no broken tet chain (fuzz/fuzz_render_check.h).
#include "fuzz/fuzz_render_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return tetscan::runFuzzerInput(tetscan::fuzzRender, data, size);
}

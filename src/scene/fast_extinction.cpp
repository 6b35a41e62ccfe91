#include "scene/fast_extinction.h"

namespace tetscan {

ExtinctionTable::ExtinctionTable() : knots_(kKnots) {
    // Knot k: binade e = k / 2^7 - 20, slice j = k mod 2^7, w in [2^e (1 + j/128), 2^e (1 + (j+1)/128)),
    // w_k its middle 2^e (1 + (j + 1/2) / 128), so |w - w_k| <= 2^e / 256 <= w_k / 256.
    for (size_t k = 0; k < knots_.size(); ++k) {
        const int e = int(k >> kMantissaBits) - kBinades;
        const double j = double(k & ((size_t(1) << kMantissaBits) - 1));
        const double w = std::ldexp(1 + (j + 0.5) / (1 << kMantissaBits), e);
        Knot &knot = knots_[k];
        knot.a = 1 - w; // exact: w is a multiple of 2^(e - 8) >= 2^-28 below 1
        knot.g = -std::log1p(-knot.a);
        knot.invW = 1 / w;
    }
}

const ExtinctionTable &ExtinctionTable::instance() {
    static const ExtinctionTable table;
    return table;
}

} // namespace tetscan

// The pixel's z-list (paper, section 2): its crossings, their strict (depth, face id) order, and the two
// sorts the renderer keeps it with, both O(n) when the order barely changes from one pixel to the next.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace tetscan {

// One crossing of the current pixel's z-list: its depth and the span it belongs to (16 bytes, so that the
// insertion sort moves little).
struct Crossing {
    double t; // ray parameter (world distance / |D|)
    uint32_t faceId;
    uint32_t span;
};

inline bool crossingBefore(const Crossing &a, const Crossing &b) {
    return a.t < b.t || (a.t == b.t && a.faceId < b.faceId);
}

// Puts c into the sorted z[0 .. n), which becomes the sorted z[0 .. n]: O(1) when c belongs at the end. Returns
// where c went (n - that is how many crossings it moved).
inline size_t insertSorted(Crossing *z, size_t n, Crossing c) {
    size_t at = n;
    for (; at > 0 && crossingBefore(c, z[at - 1]); --at) z[at] = z[at - 1];
    z[at] = c;
    return at;
}

// The crossings that start at one pixel come nearly in order (the renderer's x-buckets list them so), often many
// at once: on Blunt Fin at 512 x 512, 16% of the oblique view's pixels take more than 32 (50 on average, 87% of
// adjacent pairs in order), 29% of the side view's (65 on average, 80% in order). They are sorted by insertion,
// O(n + moves), unless the moves pass this many per crossing, when std::sort finishes the job (O(n log n)
// whatever the order, so a random order cannot cost O(n^2)).
constexpr size_t kInsertionMovesPerCrossing = 32;

// Sorts [z, z + n) by crossingBefore: by insertion while it moves at most kInsertionMovesPerCrossing
// crossings per crossing (O(n) when the order barely changes), else by std::sort (the array is still a
// permutation of the crossings, and the order is strict, so either way gives the same result).
inline void sortCrossings(Crossing *z, size_t n) {
    size_t budget = kInsertionMovesPerCrossing * n;
    for (size_t a = 1; a < n; ++a) {
        const size_t moved = a - insertSorted(z, a, z[a]);
        if (moved > budget) {
            std::sort(z, z + n, [](const Crossing &x, const Crossing &y) { return crossingBefore(x, y); });
            return;
        }
        budget -= moved;
    }
}

} // namespace tetscan

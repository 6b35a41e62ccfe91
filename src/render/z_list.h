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

// Crossings of one pixel closer than kTieTolerance * (t + 1) in t are treated as simultaneous (repairTies below):
// far above the rounding of a well-conditioned crossing (a few ulps; every crossing is within a fifth of it,
// span_crossings.h) and far below any segment that can change a pixel (docs/design.md).
constexpr double kTieTolerance = 1e-9;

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
// adjacent pairs in order), 29% of the side view's (65 on average, 80% in order). Fewer than kMergeSortFrom are
// sorted by insertion, O(n + moves), at most 31 * 30 / 2 moves; more by merging the runs they already come in
// (sortCrossings), O(n log r) for r runs, where insertion took the side view 14 moves a crossing (and, beyond a
// budget of moves, std::sort). Measured (docs/performance.md, fourteenth session): 32 against 8 and 16; a merge
// that picks each crossing by a select instead of a branch was slower (a dependency chain through both runs).
constexpr size_t kMergeSortFrom = 32;

// Merges the sorted [a, aEnd) and [b, bEnd) into out (a crossing of b goes first only if it precedes a's).
inline void mergeCrossings(const Crossing *a, const Crossing *aEnd, const Crossing *b, const Crossing *bEnd,
                           Crossing *out) {
    while (a < aEnd && b < bEnd) *out++ = crossingBefore(*b, *a) ? *b++ : *a++;
    out = std::copy(a, aEnd, out);
    std::copy(b, bEnd, out);
}

// Sorts [z, z + n) by crossingBefore: by insertion below kMergeSortFrom, else by a natural merge sort (the
// maximal runs in order found in one pass, then merged pairwise until one is left, ping-ponging between z and
// `scratch`). `scratch` has room for n crossings and `runs` for n run ends. The order is strict, so either way
// gives the same result.
inline void sortCrossings(Crossing *z, size_t n, Crossing *scratch, uint32_t *runs) {
    if (n < kMergeSortFrom) {
        for (size_t a = 1; a < n; ++a) insertSorted(z, a, z[a]);
        return;
    }
    size_t r = 0;
    for (size_t k = 1; k < n; ++k)
        if (crossingBefore(z[k], z[k - 1])) runs[r++] = uint32_t(k);
    runs[r++] = uint32_t(n);
    Crossing *from = z, *to = scratch;
    while (r > 1) {
        size_t merged = 0, begin = 0;
        for (size_t q = 0; q < r; q += 2) {
            const size_t middle = runs[q];
            const size_t end = q + 1 < r ? runs[q + 1] : middle; // an odd run out is copied
            mergeCrossings(from + begin, from + middle, from + middle, from + end, to + begin);
            runs[merged++] = uint32_t(end);
            begin = end;
        }
        r = merged;
        std::swap(from, to);
    }
    if (from != z) std::copy(from, from + n, z);
}

// Among crossings at (nearly) the same depth, puts first the one that continues the tet chain: exact ties (a ray
// through a shared edge or vertex) are then walked in the order a slightly shifted ray would see, and crossings
// within their depth error of each other in chain order. A group is a run of crossings each within kTieTolerance
// of the one before it, so two crossings that rounding may have swapped are in one group wherever it starts
// (a group measured from its first crossing could end between them). Only reorders inside groups; a list that
// continues its chain is left unchanged. `spans[z[k].span]` gives crossing k's fromTet and toTet; `outside` is
// the tet id of the outside (the ray starts there unless the list's first crossing says otherwise).
template <class Span>
void repairTies(Crossing *z, size_t m, const Span *spans, int32_t outside) {
    auto fromTet = [&](size_t k) { return spans[z[k].span].fromTet; };
    auto toTet = [&](size_t k) { return spans[z[k].span].toTet; };
    size_t k = 0;
    while (k < m) {
        size_t end = k + 1;
        while (end < m && z[end].t <= z[end - 1].t + kTieTolerance * (z[end - 1].t + 1.0)) ++end;
        if (end - k > 1) {
            // Start of the group: continues from the tet before it, or is entered by no other group member.
            int32_t cur = k > 0 ? toTet(k - 1) : outside;
            bool known = k > 0;
            for (size_t a = k; a < end; ++a) {
                size_t pick = end;
                for (size_t b = a; b < end && pick == end; ++b) {
                    const int32_t from = fromTet(b);
                    if (known) {
                        if (from == cur) pick = b;
                        continue;
                    }
                    bool entered = false;
                    for (size_t c = k; c < end && !entered; ++c) entered = c != b && toTet(c) == from;
                    if (!entered) pick = b;
                }
                if (pick == end) break; // no continuation: leave the rest of the group sorted
                std::rotate(z + a, z + pick, z + pick + 1);
                cur = toTet(a);
                known = true;
            }
        }
        k = end;
    }
}

} // namespace tetscan

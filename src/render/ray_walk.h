// The ray walk: a pixel's sorted crossings turned into the inside segments the integrator composites, front to
// back, with the checks that the crossings continue one tet chain (docs/design.md, "Which segments are inside").
// Also the per-span records of a row that it reads (SpanInRow, SpanTopology), which the renderer fills.
#pragma once

#include "mesh/face_table.h" // kOutside
#include "render/z_list.h"
#include "scene/integrator.h" // RaySegment

#include <cstddef>
#include <cstdint>

namespace tetscan {

// What the pixel loop reads of a span on the current scanline: where its crossings are (the crossing at
// column i is crossingT/S[offset + i], computed for the whole span at once when the span is made), the last
// column it covers and the tets on its two sides (what the tie repair and the chain walk compare).
struct SpanInRow {
    int32_t offset; // index of the span's column-0 crossing in the row's arrays (first crossing - first column)
    int32_t last;   // last covered column
    int32_t fromTet, toTet;
};
static_assert(sizeof(SpanInRow) == 16, "one aligned load per crossing in the pixel loop");

// Whether one side of the span's face is outside the mesh (the walk's inside/outside parity): tets are
// numbered from 0 and kOutside is negative.
static_assert(kOutside < 0, "crossesBoundary tests the sign");
inline bool crossesBoundary(const SpanInRow &q) { return (q.fromTet | q.toTet) < 0; }

// What is read of a span only when it starts or ends, and by the eye-inside and cell-data segments.
struct SpanTopology {
    double fromRow, fromPerU; // ds/dt in the tet the ray comes from: fromRow + fromPerU * u
    double cellFrom, cellTo;
    uint64_t chainStep; // tetHash(toTet) - tetHash(fromTet), for the chain check
};

// A 64-bit hash of a tet id (0 for the outside), for the order-independent chain check.
inline uint64_t tetHash(int32_t tet) {
    if (tet == kOutside) return 0;
    uint64_t h = uint64_t(uint32_t(tet)) + 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
    return h ^ (h >> 31);
}

// What the walk reads besides the crossings: the row's spans and their topology, the row's fields at this pixel
// (fieldAt[offset] is a span's crossing here), the pixel's u and ray length per unit of t, whether the eye is
// inside the mesh, and whether the scalar is per cell.
struct RayWalkInput {
    const SpanInRow *span;
    const SpanTopology *topology;
    const double *fieldAt;
    double u, segmentScale;
    bool eyeInside, cellData;
};
struct RayWalk {
    int32_t start;     // the tet the ray starts in (kOutside unless the eye is inside)
    bool ordered, tie; // each crossing continues the tet chain; some successor lies within the tie tolerance
    size_t segments;
};

// Walks the pixel's crossings z[0 .. m), m >= 1, front to back, writing the inside segments (at most m) into
// `segments`, and checks the chain. Inside or outside is decided by the parity of boundary crossings, which the
// watertight coverage rule counts exactly: the eye is inside iff the ray crosses the boundary an odd number of
// times. The tet chain (from -> to) serves cell values and the consistency check: a consistent crossing set
// telescopes, sum of h(to) - h(from) = h(last) - h(start) = -h(start); walked in order, each crossing must leave the
// tet the next enters. The tie test: repairTies has a group to reorder exactly when some crossing's successor lies
// within the tie tolerance of it (the same expression as its groups' links), so a pixel without one needs no
// separate scan.
RayWalk walkRay(const Crossing *z, size_t m, const RayWalkInput &in, RaySegment *segments);

} // namespace tetscan

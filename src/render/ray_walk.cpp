#include "render/ray_walk.h"

#include <algorithm>

namespace tetscan {

namespace {

// The segment from the eye to the first crossing when the eye is inside a tetrahedron (SPEC section 3): the ray
// starts there. Returns how many segments it wrote (0 or 1).
inline size_t eyeSegment(const Crossing *z, const RayWalkInput &in, RaySegment *segments) {
    if (!in.eyeInside) return 0;
    const SpanTopology &tp = in.topology[z[0].span];
    const double t = z[0].t, s = in.fieldAt[in.span[z[0].span].offset];
    const double s0 = in.cellData ? tp.cellFrom : s - t * (tp.fromRow + tp.fromPerU * in.u);
    const double s1 = in.cellData ? tp.cellFrom : s;
    segments[0] = RaySegment{s0, s1, t * in.segmentScale};
    return 1;
}

} // namespace

// A function of its own, so that its inputs are parameters (registers) rather than a closure's members, which the
// segment stores could alias.
RayWalk walkRay(const Crossing *z, size_t m, const RayWalkInput &in, RaySegment *segments) {
    const SpanInRow *const span = in.span;
    const SpanTopology *const topology = in.topology;
    const double *const fieldAt = in.fieldAt;
    const double scale = in.segmentScale;
    const bool cellData = in.cellData;
    bool inside = in.eyeInside;
    const SpanInRow *q = &span[z[0].span]; // the span of z[k]
    const int32_t start = inside ? q->fromTet : kOutside;
    bool ordered = q->fromTet == start, tie = false;
    size_t count = eyeSegment(z, in, segments);
    auto add = [&](double sFront, double sBack, double length) {
        RaySegment &seg = segments[count++];
        seg.sFront = sFront;
        seg.sBack = sBack;
        seg.length = length;
    };
    double t = z[0].t, s = fieldAt[q->offset]; // z[k]'s depth and field
    for (size_t k = 0; k + 1 < m; ++k) {
        const Crossing &next = z[k + 1];
        const SpanInRow *qNext = &span[next.span];
        const double tNext = next.t, sNext = fieldAt[qNext->offset];
        tie |= tNext <= t + kTieTolerance * (t + 1.0);
        ordered &= q->toTet == qNext->fromTet;
        inside ^= crossesBoundary(*q); // a boundary face
        if (inside) { // else a gap in a non-convex mesh, which contributes nothing
            const double len = std::max(tNext - t, 0.0) * scale;
            if (cellData) {
                const double cell = topology[z[k].span].cellTo;
                add(cell, cell, len);
            } else {
                add(s, sNext, len);
            }
        }
        q = qNext;
        t = tNext;
        s = sNext;
    }
    return RayWalk{start, ordered, tie, count};
}

} // namespace tetscan

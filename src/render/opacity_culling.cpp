#include "render/opacity_culling.h"

#include "core/check.h"

#include <algorithm>

namespace tetscan {

TetScalarRanges tetScalarRanges(const TetMesh &mesh, const ScalarBinding &scalar) {
    TetScalarRanges r;
    const size_t n = mesh.tetCount();
    r.lo.resize(n);
    r.hi.resize(n);
    const bool cell = scalar.association == FieldAssociation::Cell;
    TETSCAN_CHECK(scalar.values.size() == (cell ? n : mesh.vertexCount()));
    for (size_t t = 0; t < n; ++t) {
        if (cell) {
            r.lo[t] = r.hi[t] = scalar.values[t];
            continue;
        }
        const auto &v = mesh.tets[t];
        double lo = scalar.values[v[0]], hi = lo;
        for (int k = 1; k < 4; ++k) {
            lo = std::min(lo, scalar.values[v[size_t(k)]]);
            hi = std::max(hi, scalar.values[v[size_t(k)]]);
        }
        r.lo[t] = lo;
        r.hi[t] = hi;
    }
    return r;
}

double maxOpacityOn(const TransferFunction &tf, double lo, double hi) {
    double m = std::max(tf.opacity(lo), tf.opacity(hi));
    // Inside the range the map is linear between control points, so its maximum is at one of them; at a
    // step (two points with the same s) both values are taken.
    for (const OpacityPoint &p : tf.opacityPoints())
        if (p.s >= lo && p.s <= hi) m = std::max(m, p.alpha);
    return m;
}

std::vector<RenderTriangle> cullByOpacity(const std::vector<RenderTriangle> &all, const TetScalarRanges &ranges,
                                          const TransferFunction &tf, CullCounts *counts) {
    const size_t n = ranges.lo.size();
    std::vector<char> visible(n);
    CullCounts c;
    for (size_t t = 0; t < n; ++t) {
        visible[t] = maxOpacityOn(tf, ranges.lo[t], ranges.hi[t]) > 0;
        c.tetsCulled += visible[t] ? 0 : 1;
    }
    auto seen = [&](int32_t tet) {
        TETSCAN_CHECK(tet == kOutside || size_t(tet) < n);
        return tet != kOutside && visible[size_t(tet)];
    };
    std::vector<RenderTriangle> out;
    out.reserve(all.size());
    for (const RenderTriangle &tri : all) {
        const bool above = seen(tri.tetAbove), below = seen(tri.tetBelow);
        if (!above && !below) {
            ++c.facesDropped;
            continue;
        }
        RenderTriangle kept = tri;
        if (!above && kept.tetAbove != kOutside) {
            kept.tetAbove = kOutside;
            kept.cellAbove = 0;
            kept.gradAbove = Vec3{0, 0, 0};
            ++c.facesMadeBoundary;
        }
        if (!below && kept.tetBelow != kOutside) {
            kept.tetBelow = kOutside;
            kept.cellBelow = 0;
            kept.gradBelow = Vec3{0, 0, 0};
            ++c.facesMadeBoundary;
        }
        out.push_back(kept);
    }
    if (counts) *counts = c;
    return out;
}

} // namespace tetscan

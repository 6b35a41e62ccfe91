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

std::vector<RenderTriangle> cullByOpacity(std::vector<RenderTriangle> faces, const TetScalarRanges &ranges,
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
    // In place (the faces were taken by value: a caller that moves them in pays no copy of ~170 bytes per face).
    size_t kept = 0;
    for (size_t i = 0; i < faces.size(); ++i) {
        RenderTriangle tri = faces[i];
        const bool above = seen(tri.tetAbove), below = seen(tri.tetBelow);
        if (!above && !below) {
            ++c.facesDropped;
            continue;
        }
        if (!above && tri.tetAbove != kOutside) {
            tri.tetAbove = kOutside;
            tri.cellAbove = 0;
            tri.gradAbove = Vec3{0, 0, 0};
            ++c.facesMadeBoundary;
        }
        if (!below && tri.tetBelow != kOutside) {
            tri.tetBelow = kOutside;
            tri.cellBelow = 0;
            tri.gradBelow = Vec3{0, 0, 0};
            ++c.facesMadeBoundary;
        }
        faces[kept++] = tri;
    }
    faces.resize(kept);
    if (counts) *counts = c;
    return faces;
}

} // namespace tetscan

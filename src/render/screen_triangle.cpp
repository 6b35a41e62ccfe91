#include "render/screen_triangle.h"

#include "render/exact_orient.h"

#include <algorithm>
#include <cmath>

namespace tetscan {

bool ScreenTriangle::covers(double px, double py) const {
    if (orientation == 0) return false;
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        if (perturbedEdgeSign(x[k], y[k], x[n], y[n], px, py) != orientation) return false;
    }
    return true;
}

bool ScreenTriangle::rowSpan(int j, int colBegin, int colEnd, int &first, int &last) const {
    if (orientation == 0) return false;
    const double yc = j + 0.5;
    // Estimate the covered x-interval from the edges' crossings of the row's centre line; the exact test
    // below decides. The row test itself is exact (comparisons of doubles).
    double xMin = INFINITY, xMax = -INFINITY;
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        const double ya = y[k], yb = y[n];
        if ((ya - yc) * (yb - yc) > 0) continue;
        if (ya == yb) {
            xMin = std::min({xMin, x[k], x[n]});
            xMax = std::max({xMax, x[k], x[n]});
        } else {
            const double xi = x[k] + (yc - ya) * (x[n] - x[k]) / (yb - ya);
            xMin = std::min(xMin, xi);
            xMax = std::max(xMax, xi);
        }
    }
    if (!(xMin <= xMax)) return false;
    // Pixel centres i + 0.5 in [xMin, xMax], widened by one pixel on each side for the estimate's rounding.
    const double lo = std::max(std::ceil(xMin - 0.5) - 1.0, double(colBegin));
    const double hi = std::min(std::floor(xMax - 0.5) + 1.0, double(colEnd - 1));
    if (lo > hi) return false;
    int l = int(lo), r = int(hi);
    while (l <= r && !covers(l + 0.5, yc)) ++l;
    while (r >= l && !covers(r + 0.5, yc)) --r;
    if (l > r) return false;
    // Coverage along a row is an interval (the triangle and the perturbed sample line are convex).
    while (l > colBegin && covers(l - 0.5, yc)) --l;
    while (r < colEnd - 1 && covers(r + 1.5, yc)) ++r;
    first = l;
    last = r;
    return true;
}

TriangleSetup::TriangleSetup(const Camera &camera, double sceneRadius) : camera_(camera) {
    // Crossings closer to the eye than nearDepth_ are not seen; 1e-9 of the scene radius is far below
    // any segment that can change a pixel by 1e-7 (opacity per unit length is bounded by the TF), yet
    // keeps projected coordinates of clipped vertices (~1e9 image widths) exact enough for the estimate.
    nearDepth_ = camera.orthographic() ? 0.0 : 1e-9 * std::max(sceneRadius, 1e-300);
}

void TriangleSetup::project(Vec3 p, double &px, double &py) const {
    const Vec3 q = p - camera_.eye();
    double u = dot(q, camera_.right()) / camera_.halfWidth();
    double v = dot(q, camera_.up()) / camera_.halfHeight();
    if (!camera_.orthographic()) {
        const double z = dot(q, camera_.forward());
        u /= z;
        v /= z;
    }
    px = (u + 1.0) * 0.5 * camera_.width();
    py = (1.0 - v) * 0.5 * camera_.height();
}

namespace {

// Lexicographic order of points, so that a shared edge is clipped with identical arithmetic by both faces.
bool lexLess(Vec3 a, Vec3 b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
}

} // namespace

int TriangleSetup::setup(const RenderTriangle &tri, ScreenTriangle out[2]) const {
    const Camera &cam = camera_;
    double z[3];
    int inFront = 0;
    for (int k = 0; k < 3; ++k) {
        z[k] = depth(tri.p[k]);
        inFront += z[k] >= nearDepth_ ? 1 : 0;
    }
    if (inFront == 0) return 0;

    // Polygon of the face in front of the near plane, in face vertex order (keeps the orientation).
    Vec3 poly[4];
    double polyDepth[4];
    int polyVertex[4]; // face vertex index, or -1 for a clip point
    int m = 0;
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        const bool kIn = z[k] >= nearDepth_, nIn = z[n] >= nearDepth_;
        if (kIn) {
            polyDepth[m] = z[k];
            polyVertex[m] = k;
            poly[m++] = tri.p[k];
        }
        if (kIn != nIn) {
            Vec3 a = tri.p[k], b = tri.p[n];
            double za = z[k], zb = z[n];
            if (lexLess(b, a)) std::swap(a, b), std::swap(za, zb);
            const double w = (nearDepth_ - za) / (zb - za);
            polyDepth[m] = nearDepth_;
            polyVertex[m] = -1;
            poly[m++] = a + (b - a) * w;
        }
    }

    const Vec3 fw = cam.forward();
    const Vec3 ru = cam.right() * cam.halfWidth(), rv = cam.up() * cam.halfHeight();
    ScreenTriangle base;
    base.faceId = tri.faceId;
    // Scalar at a polygon vertex: the face's linear interpolant (clip points lie on face edges).
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 n = cross(e1, e2);
    const double nn = dot(n, n);
    Vec3 g{};
    if (nn > 0) {
        const double d1 = tri.s[1] - tri.s[0], d2 = tri.s[2] - tri.s[0];
        g = (cross(e2, n) * d1 + cross(n, e1) * d2) / nn;
    }
    auto scalarAt = [&](Vec3 q, int vertex) {
        return vertex >= 0 ? tri.s[vertex] : tri.s[0] + dot(g, q - tri.p[0]);
    };

    auto finish = [&](ScreenTriangle &st, int a, int b, int c) {
        const int ids[3] = {a, b, c};
        double yMin = INFINITY, yMax = -INFINITY;
        for (int k = 0; k < 3; ++k) {
            const Vec3 q = poly[ids[k]];
            project(q, st.x[k], st.y[k]);
            yMin = std::min(yMin, st.y[k]);
            yMax = std::max(yMax, st.y[k]);
            const double z = polyDepth[ids[k]], sv = scalarAt(q, polyVertex[ids[k]]);
            if (cam.orthographic()) {
                st.norm[k] = 1.0;
                st.tWeight[k] = z;
                st.sWeight[k] = sv;
            } else {
                st.norm[k] = 1.0 / z;
                st.tWeight[k] = 1.0;
                st.sWeight[k] = sv / z;
            }
        }
        st.orientation = orient2dSign(st.x[0], st.y[0], st.x[1], st.y[1], st.x[2], st.y[2]);
        // Projected orientation in pixel coordinates is -sign(n . (eye - p0)) for both projections (derived
        // in docs/design.md): negative means the eye is above the face, so the ray goes above -> below.
        // Using the exact projected sign keeps entering and leaving consistent with the coverage rule.
        const bool eyeAbove = st.orientation < 0;
        st.fromTet = eyeAbove ? tri.tetAbove : tri.tetBelow;
        st.toTet = eyeAbove ? tri.tetBelow : tri.tetAbove;
        st.cellFrom = eyeAbove ? tri.cellAbove : tri.cellBelow;
        st.cellTo = eyeAbove ? tri.cellBelow : tri.cellAbove;
        const Vec3 gradFrom = eyeAbove ? tri.gradAbove : tri.gradBelow;
        st.fromSlope = cam.orthographic() ? LinearForm{dot(gradFrom, fw), 0, 0}
                                          : LinearForm{dot(gradFrom, fw), dot(gradFrom, ru), dot(gradFrom, rv)};
        // Rows whose centre j + 0.5 lies in [yMin, yMax], one extra on each side for safety; clamped to
        // the image so that far-away clipped vertices do not produce huge ranges.
        const double rb = std::max(std::ceil(yMin - 0.5) - 1.0, 0.0);
        const double re = std::min(std::floor(yMax - 0.5) + 2.0, double(cam.height()));
        st.rowBegin = int(rb);
        st.rowEnd = rb < re ? int(re) : int(rb);
    };

    int count = 0;
    if (m == 3) {
        out[0] = base;
        finish(out[0], 0, 1, 2);
        count = 1;
    } else if (m == 4) {
        out[0] = base;
        out[1] = base;
        finish(out[0], 0, 1, 2);
        finish(out[1], 0, 2, 3);
        count = 2;
    } else {
        return 0;
    }
    // Drop triangles that cover nothing (edge-on) or lie entirely outside the image.
    int kept = 0;
    for (int k = 0; k < count; ++k) {
        const ScreenTriangle &st = out[k];
        if (st.orientation == 0 || st.rowBegin >= st.rowEnd) continue;
        const double xMin = std::min({st.x[0], st.x[1], st.x[2]}), xMax = std::max({st.x[0], st.x[1], st.x[2]});
        if (xMax < 0.0 || xMin > double(cam.width())) continue;
        if (kept != k) out[kept] = st;
        ++kept;
    }
    return kept;
}

} // namespace tetscan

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
    // Each edge admits the pixel centres on one side of its crossing x_e with the row: an interval of
    // columns. The crossing is computed in double; only a centre within the rounding bound of x_e needs the
    // exact perturbed test, every other one is decided by comparison. The intersection of the three
    // intervals is the span (coverage along a row is an interval: triangle and sample line are convex).
    int lo = colBegin, hi = colEnd - 1;
    for (int k = 0; k < 3 && lo <= hi; ++k) {
        const int n = (k + 1) % 3;
        const double ax = x[k], ay = y[k], bx = x[n], by = y[n];
        if (ay == by) {
            // Horizontal edge: the same sign for the whole row.
            if (perturbedEdgeSign(ax, ay, bx, by, 0.5 * (ax + bx), yc) != orientation) return false;
            continue;
        }
        // orient2d(a, b, (px, yc)) = (bx - ax)(yc - ay) - (by - ay)(px - ax) decreases in px iff by > ay;
        // inside means its sign equals `orientation`, so the inside half-line lies right of x_e iff
        // orientation * (ay - by) > 0.
        const double q = (bx - ax) * (yc - ay) / (by - ay);
        const double xe = ax + q;
        // Rounding of q (two differences, a product and a quotient, each within eps = 2^-53) and of the sum:
        // |xe - exact| <= 6 eps (|ax| + |q|); doubled for the pixel-centre arithmetic and rounded up.
        const double bound = 1.4e-15 * (std::fabs(ax) + std::fabs(q)) + 1e-300;
        const bool rightSide = (orientation > 0) == (ay > by);
        auto insideAt = [&](int i) {
            const double px = i + 0.5;
            if (px > xe + bound) return rightSide;
            if (px < xe - bound) return !rightSide;
            return perturbedEdgeSign(ax, ay, bx, by, px, yc) == orientation;
        };
        // Nearest candidate columns to the crossing; clamp to the current interval.
        const double guess = std::ceil(xe - 0.5);
        if (rightSide) {
            // inside for i >= iFirst
            if (!(guess <= double(hi) + 1)) return false;
            int i = guess < double(lo) ? lo : int(guess);
            if (i > lo && insideAt(i - 1)) --i;
            else if (!insideAt(i)) ++i;
            lo = std::max(lo, i);
        } else {
            // inside for i <= iLast
            if (!(guess - 1 >= double(lo) - 1)) return false;
            int i = guess - 1 > double(hi) ? hi : int(guess - 1);
            if (i < hi && insideAt(i + 1)) ++i;
            else if (!insideAt(i)) --i;
            hi = std::min(hi, i);
        }
    }
    if (lo > hi) return false;
    first = lo;
    last = hi;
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
    // The face's plane and its linear field's gradient in the plane.
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 n = cross(e1, e2);
    const double nn = dot(n, n);
    Vec3 g{};
    if (nn > 0) {
        const double d1 = tri.s[1] - tri.s[0], d2 = tri.s[2] - tri.s[0];
        g = (cross(e2, n) * d1 + cross(n, e1) * d2) / nn;
    }
    // The face's plane n . (x - p0) = 0 and field s0 + g . (x - p0), relative to the eye. Ray o + t d with
    // (perspective) o = eye, d = fw + u ru + v rv or (orthographic) o = eye + u ru + v rv, d = fw:
    // t = n . (p0 - o) / n . d and s = sEye + g . (o - eye) + t g . d.
    const bool clipped = m == 4 || polyVertex[0] < 0 || polyVertex[1] < 0 || polyVertex[2] < 0;
    {
        const double toFace = dot(n, tri.p[0] - cam.eye());
        const double sEye = tri.s[0] + dot(g, cam.eye() - tri.p[0]);
        if (cam.orthographic()) {
            base.tNum = {toFace, -dot(n, ru), -dot(n, rv)};
            base.tDen = {dot(n, fw), 0, 0};
            base.sBase = {sEye, dot(g, ru), dot(g, rv)};
            base.sPerT = {dot(g, fw), 0, 0};
        } else {
            base.tNum = {toFace, 0, 0};
            base.tDen = {dot(n, fw), dot(n, ru), dot(n, rv)};
            base.sBase = {sEye, 0, 0};
            base.sPerT = {dot(g, fw), dot(g, ru), dot(g, rv)};
        }
        // Only perspective clip points project far away; an orthographic face cut by the eye plane keeps
        // well-conditioned weights, while its plane depth num / (n . fw) is 0/0 when it is seen edge-on.
        base.nearClipped = clipped && !cam.orthographic();
        // The plane depth is ill-conditioned for a face seen edge-on: kept within the face's own depths
        // (t = z in perspective), as the weights keep every other crossing.
        base.tLo = *std::min_element(polyDepth, polyDepth + m);
        base.tHi = *std::max_element(polyDepth, polyDepth + m);
    }

    auto finish = [&](ScreenTriangle &st, int a, int b, int c) {
        const int ids[3] = {a, b, c};
        double yMin = INFINITY, yMax = -INFINITY;
        for (int k = 0; k < 3; ++k) {
            const Vec3 q = poly[ids[k]];
            project(q, st.x[k], st.y[k]);
            yMin = std::min(yMin, st.y[k]);
            yMax = std::max(yMax, st.y[k]);
            const double z = polyDepth[ids[k]];
            if (cam.orthographic()) {
                st.norm[k] = 1.0;
                st.tWeight[k] = z;
            } else {
                st.norm[k] = 1.0 / z;
                st.tWeight[k] = 1.0;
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

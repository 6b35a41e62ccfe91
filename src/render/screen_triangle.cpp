#include "render/screen_triangle.h"

#include "core/check.h"
#include "render/vertex_projection_cache.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tetscan {

bool ScreenTriangle::exactInsideEdge(int k, double px, double py) const {
    const Vec3 *p = source->p;
    return rays->perturbedEdgeSign(p[(k + 1) % 3], p[(k + 2) % 3], px, py) == orientation;
}

bool ScreenTriangle::covers(double px, double py) const {
    if (orientation == 0) return false;
    if (!(px >= colBegin + 0.5 && px <= colEnd - 0.5 && py >= rowBegin + 0.5 && py <= rowEnd - 0.5)) return false;
    for (int k = 0; k < 3; ++k) {
        const EdgeFunction &e = edge[k];
        if (!insideEdge(k, (e.a + e.c * py) + e.b * px, px, py)) return false;
    }
    return true;
}

namespace {

// Columns are far inside this: guesses beyond it are clamped (the tests against lo and hi read them the same).
constexpr double kGuessLimit = 2147483648.0; // 2^31

// ceil(x) for rowSpan's column guesses, inline: std::ceil is a call into libm on baseline x86-64 (roundsd needs
// SSE4.1), three per span. Exact for |x| <= 2^31 (truncation to an integer is exact there, then one step up if it
// fell below x); beyond, and for NaN, a clamped value. A guess only chooses which columns the exact tests look
// at first, so the span does not depend on it.
inline double ceilGuess(double x) {
    const double c = x >= -kGuessLimit ? (x <= kGuessLimit ? x : kGuessLimit) : -kGuessLimit; // NaN: -2^31
    const double t = double(int64_t(c));
    return t < c ? t + 1.0 : t;
}

} // namespace

bool ScreenTriangle::rowSpan(int j, int colFrom, int colTo, int &first, int &last) const {
    if (orientation == 0 || j < rowBegin || j >= rowEnd) return false;
    const double py = j + 0.5;
    int lo = std::max(colFrom, colBegin), hi = std::min(colTo, colEnd) - 1;
    // Along a row each edge function is linear in px, so each edge admits an interval of columns and the
    // span is their intersection. The perturbed sign is monotone in px too, so an edge's boundary column is
    // found from the double crossing x_e = -row / b, checked with the (filtered) exact sign; where rounding
    // makes x_e meaningless (b near 0) a bisection on the exact sign finds it all the same.
    // Columns and rows here are never negative (px, py >= 0.5), so the bound of insideEdge is
    // rowBound + boundB px, its row part taken once per edge.
    for (int k = 0; k < 3 && lo <= hi; ++k) {
        const EdgeFunction &e = edge[k];
        const double row = e.a + e.c * py;
        const double rowBound = e.boundA + e.boundC * py;
        auto inside = [&](int i) {
            const double px = i + 0.5;
            return insideEdge(k, row + e.b * px, rowBound + e.boundB * px, px, py);
        };
        // Fast path: b's sign is certain, so the inside half-line is known (right of x_e iff b > 0), and the
        // boundary column is the one next to x_e unless the filtered exact test at it says otherwise.
        if (std::fabs(e.b) > e.boundB) {
            // First centre at or right of x_e, by the reciprocal (a guess: the exact tests decide).
            const double guess = ceilGuess(row * negInverseB[k] - 0.5);
            if (e.b > 0) {
                // Inside for i >= the boundary column.
                if (guess <= lo) {
                    if (inside(lo)) continue;
                } else if (guess > hi) {
                    if (!inside(hi)) return false;
                } else if (inside(int(guess)) && !inside(int(guess) - 1)) {
                    lo = int(guess);
                    continue;
                }
            } else {
                // Inside for i < the boundary column.
                if (guess > hi) {
                    if (inside(hi)) continue;
                } else if (guess <= lo) {
                    if (!inside(lo)) return false;
                } else if (inside(int(guess) - 1) && !inside(int(guess))) {
                    hi = int(guess) - 1;
                    continue;
                }
            }
        }
        // General case: the sides at both ends, then the boundary between them by bisection (x_e first).
        const bool inLo = inside(lo);
        if (lo == hi) {
            if (!inLo) return false;
            continue;
        }
        const bool inHi = inside(hi);
        if (inLo == inHi) {
            if (!inLo) return false;
            continue;
        }
        // The first column whose side differs from lo's lies in (L, H]: inside(L) == inLo != inside(H).
        int L = lo, H = hi;
        auto probe = [&](int i) { (inside(i) == inLo ? L : H) = i; };
        const double guess = ceilGuess(row * negInverseB[k] - 0.5); // as above (clamped if b = 0)
        if (guess > L && guess < H) {
            const int g = int(guess);
            probe(g);
            const int neighbour = H == g ? g - 1 : g + 1;
            if (neighbour > L && neighbour < H) probe(neighbour);
        }
        while (H - L > 1) probe(L + (H - L) / 2);
        if (inLo)
            hi = L;
        else
            lo = H;
    }
    if (lo > hi) return false;
    first = lo;
    last = hi;
    return true;
}

TriangleSetup::TriangleSetup(const Camera &camera, double sceneRadius) : camera_(camera), rays_(camera) {
    // Crossings closer to the eye than nearDepth_ may be dropped; 1e-9 of the scene radius is far below
    // any segment that can change a pixel by 1e-7 (opacity per unit length is bounded by the TF), yet
    // keeps projected coordinates of clipped vertices (~1e9 image widths) exact enough for the bounds.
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

// The pixels [begin, end) of n whose centres i + 0.5 lie in [lo, hi]; false if none. Clamped in double
// before converting: clip points may project ~1e9 image widths away.
bool candidatePixels(double lo, double hi, int n, int &begin, int &end) {
    const double b = std::max(std::ceil(lo - 0.5), 0.0);
    const double e = std::min(std::floor(hi - 0.5) + 1.0, double(n));
    if (!(b < e)) return false; // also NaN
    begin = int(b);
    end = int(e);
    return true;
}

// Unit roundoff of double.
constexpr double kUnitRoundoff = 0x1p-53;
// project()'s rounding, in units of kUnitRoundoff times its inputs' magnitudes (derivation at
// TriangleSetup::projectVertex): 6 for the dot products with the rounded offset, a few for the camera
// basis being orthonormal only to rounding (the rays are defined on it), doubled for safety.
constexpr double kProjectionRoundingUnits = 16;
// The first-order bound holds while the relative error of the depth stays this small; beyond (a vertex
// nearly in the eye plane far off to the side) the candidates keep a full pixel of margin, as before.
constexpr double kFirstOrderLimit = 1e-3;

} // namespace

bool TriangleSetup::projectVertex(Vec3 p, double z, double &px, double &py, double &marginX, double &marginY) const {
    // project(p) and the bound on its rounding: q = p - eye, U = (q . right) / hw, V = (q . up) / hh, divided
    // by Z = q . forward in perspective, px = (U + 1) W / 2. With Q = |q|_1, each dot product is within 6 u Q
    // of its exact value (u = 2^-53:
    // one rounding of q, three products and two sums). In orthographic, |dU| <= 6 u Q / hw + u |U|; in
    // perspective a quotient by Z adds |U| 6 u Q / |Z| to first order, so |dU| <= 6 u (Q / |Z|) (1 / hw + |U|)
    // + u |U| while 6 u Q / |Z| is small. The rays of the coverage rule are defined on forward, right * hw and
    // up * hh as doubles, a basis orthonormal to a few u: the exact (U, V) of the ray through p differ from
    // the formulas by terms of the same form. Then |dpx| <= (W / 2) |dU| + 2 u (|px| + W) for the last steps.
    // The projection is project()'s term for term (the same roundings, so the same bits), its offset q and
    // depth z = q . forward shared with the bound: z is rays_.depth(p), the same dot product of the same
    // doubles (PixelRays keeps the camera's eye and forward).
    const Camera &cam = camera_;
    const Vec3 q = p - cam.eye();
    double u = dot(q, cam.right()) / cam.halfWidth();
    double v = dot(q, cam.up()) / cam.halfHeight();
    if (!cam.orthographic()) {
        u /= z;
        v /= z;
    }
    px = (u + 1.0) * 0.5 * cam.width();
    py = (1.0 - v) * 0.5 * cam.height();
    const double Q = std::fabs(q.x) + std::fabs(q.y) + std::fabs(q.z);
    const double k = kProjectionRoundingUnits * kUnitRoundoff;
    const double U = std::fabs(2 * px / cam.width() - 1), V = std::fabs(1 - 2 * py / cam.height());
    double scale = Q;
    if (!cam.orthographic()) {
        const double zAbs = std::fabs(z);
        if (!(k * Q <= kFirstOrderLimit * zAbs)) return false;
        scale = Q / zAbs;
    }
    marginX = 0.5 * cam.width() * k * (scale * (inverseHalfWidth_ + U) + U + 1) + 2 * k * (std::fabs(px) + cam.width());
    marginY = 0.5 * cam.height() * k * (scale * (inverseHalfHeight_ + V) + V + 1) + 2 * k * (std::fabs(py) + cam.height());
    return std::isfinite(marginX) && std::isfinite(marginY);
}

ProjectedVertex TriangleSetup::projectedVertex(Vec3 p) const {
    ProjectedVertex v;
    v.p = p;
    v.depth = rays_.depth(p);
    v.px = v.py = v.marginX = v.marginY = std::numeric_limits<double>::quiet_NaN();
    if (!(v.depth >= nearDepth_)) return v; // behind the near plane: bounds() projects its clip points instead
    // (px, py) are project()'s bits either way; the margins only where projectVertex's bound holds.
    double mx, my;
    if (projectVertex(p, v.depth, v.px, v.py, mx, my)) v.marginX = mx, v.marginY = my;
    return v;
}

bool TriangleSetup::bounds(const RenderTriangle &tri, ScreenTriangle &st, VertexProjectionCache *cache) const {
    const Camera &cam = camera_;
    // A cache filled by another camera's set-up would hand out its projections.
    TETSCAN_CHECK(cache == nullptr || &cache->setup() == this);
    // Copies: two vertices of a face may share a cache slot.
    ProjectedVertex vertex[3];
    for (int k = 0; k < 3; ++k) vertex[k] = cache ? cache->get(tri.p[k]) : projectedVertex(tri.p[k]);
    double z[3];
    int inFront = 0;
    for (int k = 0; k < 3; ++k) {
        z[k] = vertex[k].depth;
        st.depth[k] = z[k];
        inFront += z[k] >= nearDepth_ ? 1 : 0;
    }
    if (inFront == 0) return false;
    st.orientation = rays_.orientation(tri.p[0], tri.p[1], tri.p[2]);
    if (st.orientation == 0) return false; // seen exactly edge-on: no ray crosses it

    // Extent of the face's part in front of the near plane: its vertices there and the points where its
    // edges cross the plane.
    st.xMin = st.yMin = INFINITY;
    st.xMax = st.yMax = -INFINITY;
    // The candidates must hold every pixel centre in the exact projection. A face wholly in front is the
    // convex hull of its vertices' projections, each within projectVertex's bound of the computed one; a clipped
    // face (its clip points interpolated in double), or a vertex beyond the first-order bound, keeps a full
    // pixel of margin.
    double marginX = 0, marginY = 0;
    bool tight = inFront == 3;
    auto extend = [&](double px, double py) {
        st.xMin = std::min(st.xMin, px), st.xMax = std::max(st.xMax, px);
        st.yMin = std::min(st.yMin, py), st.yMax = std::max(st.yMax, py);
    };
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        const bool kIn = z[k] >= nearDepth_, nIn = z[n] >= nearDepth_;
        if (kIn) {
            const ProjectedVertex &v = vertex[k];
            extend(v.px, v.py);
            if (std::isnan(v.marginX)) tight = false;
            else marginX = std::max(marginX, v.marginX), marginY = std::max(marginY, v.marginY);
        }
        if (kIn != nIn) {
            double px, py;
            project(tri.p[k] + (tri.p[n] - tri.p[k]) * ((nearDepth_ - z[k]) / (z[n] - z[k])), px, py);
            extend(px, py);
        }
    }
    if (!tight) marginX = marginY = 1.0;
    if (!candidatePixels(st.yMin - marginY, st.yMax + marginY, cam.height(), st.rowBegin, st.rowEnd)) return false;
    return candidatePixels(st.xMin - marginX, st.xMax + marginX, cam.width(), st.colBegin, st.colEnd);
}

bool TriangleSetup::setup(const RenderTriangle &tri, ScreenTriangle &st) const {
    if (!bounds(tri, st)) return false;
    completeSetup(tri, st);
    return true;
}

void TriangleSetup::completeSetup(const RenderTriangle &tri, ScreenTriangle &st) const {
    const Camera &cam = camera_;
    for (int k = 0; k < 3; ++k) st.depth[k] = rays_.depth(tri.p[k]); // as bounds() computes them
    for (int k = 0; k < 3; ++k) {
        EdgeFunction e = rays_.edge(tri.p[(k + 1) % 3], tri.p[(k + 2) % 3]);
        if (st.orientation < 0) e.a = -e.a, e.b = -e.b, e.c = -e.c;
        st.edge[k] = e;
        st.negInverseB[k] = -1.0 / e.b;
    }
    st.source = &tri;
    st.rays = &rays_;
    st.faceId = tri.faceId;

    const Vec3 fw = cam.forward();
    const Vec3 ru = cam.right() * cam.halfWidth(), rv = cam.up() * cam.halfHeight();
    // The face's linear field s0 + g . (x - p0), g its gradient in the face's plane, along the ray o + t d
    // with (perspective) o = eye, d = fw + u ru + v rv or (orthographic) o = eye + u ru + v rv, d = fw:
    // s = sEye + g . (o - eye) + t g . d.
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 n = cross(e1, e2);
    const double nn = dot(n, n);
    Vec3 g{};
    if (nn > 0) {
        const double d1 = tri.s[1] - tri.s[0], d2 = tri.s[2] - tri.s[0];
        g = (cross(e2, n) * d1 + cross(n, e1) * d2) / nn;
    }
    const double sEye = tri.s[0] + dot(g, cam.eye() - tri.p[0]);
    if (cam.orthographic()) {
        st.sBase = {sEye, dot(g, ru), dot(g, rv)};
        st.sPerT = {dot(g, fw), 0, 0};
    } else {
        st.sBase = {sEye, 0, 0};
        st.sPerT = {dot(g, fw), dot(g, ru), dot(g, rv)};
    }

    // The orientation is the sign of det[p0 - eye, p1 - eye, p2 - eye] = -n . (eye - p0) in perspective and
    // of n . forward in orthographic: negative means the rays come from the side n points to (tetAbove).
    // Using the exact sign keeps entering and leaving consistent with the coverage rule.
    const bool fromAbove = st.orientation < 0;
    st.fromTet = fromAbove ? tri.tetAbove : tri.tetBelow;
    st.toTet = fromAbove ? tri.tetBelow : tri.tetAbove;
    st.cellFrom = fromAbove ? tri.cellAbove : tri.cellBelow;
    st.cellTo = fromAbove ? tri.cellBelow : tri.cellAbove;
    const Vec3 gradFrom = fromAbove ? tri.gradAbove : tri.gradBelow;
    st.fromSlope = cam.orthographic() ? LinearForm{dot(gradFrom, fw), 0, 0}
                                      : LinearForm{dot(gradFrom, fw), dot(gradFrom, ru), dot(gradFrom, rv)};
}

} // namespace tetscan

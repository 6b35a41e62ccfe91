#include "render/screen_triangle.h"

#include "core/check.h"
#include "render/span_crossings.h" // needsDepthAccuracyTest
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

// Unit roundoff of double.
constexpr double kUnitRoundoff = 0x1p-53;

// Columns are far inside this: guesses beyond it are clamped (the tests against lo and hi read them the same).
constexpr double kGuessLimit = 2147483648.0; // 2^31

// Adding and subtracting 2^52 rounds a double in [0, 2^51] to the nearest integer (the sum's unit in the
// last place is 1; the difference is exact), without the libm call of std::nearbyint on baseline x86-64.
constexpr double kRoundingShift = 0x1p52;

// ceil(x) for narrowByExactSign's column guess, inline: std::ceil is a call into libm on baseline x86-64
// (roundsd needs SSE4.1). Exact for |x| <= 2^31 (truncation to an integer is exact there, then one step up if
// it fell below x); beyond, and for NaN, a clamped value. A guess only chooses which columns the exact tests
// look at first, so the span does not depend on it.
inline double ceilGuess(double x) {
    const double c = x >= -kGuessLimit ? (x <= kGuessLimit ? x : kGuessLimit) : -kGuessLimit; // NaN: -2^31
    const double t = double(int64_t(c));
    return t < c ? t + 1.0 : t;
}

// What narrowByGuess made of an edge on a row.
enum class EdgeCut { Narrowed, Empty, Undecided };

// finishRowSpan's first try for one edge, where rowSpan's crossing bound did not decide it: where b's sign is
// certain, the perturbed sign is monotone in px with that sign (at a zero the perturbation p + (e, e^2)
// takes the slope's sign), so the columns inside form a half-line, right of the crossing for b > 0, left
// of it for b < 0. Its boundary column is guessed from the double crossing and confirmed by the double
// values at the guess and the column before, against `bound`, which bounds the values' rounding at every
// candidate centre (a value beyond it has the exact sign, and a nonzero exact sign is the perturbed one):
// inside at one and outside at the other fixes the boundary; at an end of [lo, hi] the one column inside
// the window decides. Narrows [lo, hi] and says Narrowed, or finds no column inside (Empty), or leaves the
// edge to the exact sign (Undecided, [lo, hi] as it was).
inline EdgeCut narrowByGuess(const EdgeFunction &e, double negInverseB, double bound, double py, int &lo, int &hi) {
    if (!(std::fabs(e.b) > e.boundB)) return EdgeCut::Undecided;
    const double row = e.a + e.c * py; // as covers() evaluates it: value = row + b px
    // g = floor(x_e + 0.5) clamped to [lo, hi + 1]: the first centre right of x_e (the guess; a centre exactly
    // at x_e is a tie that the tests below leave to the exact sign). Clamped in double first, so that the
    // conversion is exact, and NaN (an overflowing quotient) lands on lo.
    double x = row * negInverseB + 0.5;
    const double loColumn = lo, endColumn = hi + 1;
    x = x > loColumn ? x : loColumn;
    x = x < endColumn ? x : endColumn;
    const int g = int(x); // floor: x >= 0
    const double pxG = g + 0.5, pxBefore = pxG - 1.0;
    if (e.b > 0) {
        // Inside for i >= the boundary: outside at g - 1 (unless g = lo) and inside at g (unless g = hi + 1,
        // where outside at hi leaves nothing).
        if (!(g == lo || row + e.b * pxBefore < -bound)) return EdgeCut::Undecided;
        if (g > hi) return EdgeCut::Empty;
        if (!(row + e.b * pxG > bound)) return EdgeCut::Undecided;
        lo = g;
    } else {
        // Inside for i < the boundary: outside at g (unless g = hi + 1) and inside at g - 1 (unless g = lo,
        // where outside at lo leaves nothing).
        if (!(g > hi || row + e.b * pxG < -bound)) return EdgeCut::Undecided;
        if (g == lo) return EdgeCut::Empty;
        if (!(row + e.b * pxBefore > bound)) return EdgeCut::Undecided;
        hi = g - 1;
    }
    return EdgeCut::Narrowed;
}

} // namespace

bool ScreenTriangle::rowSpan(int j, int colFrom, int colTo, int &first, int &last) const {
    if (orientation == 0 || j < rowBegin || j >= rowEnd) return false;
    const int loColumn = std::max(colFrom, colBegin), hiColumn = std::min(colTo, colEnd) - 1;
    if (loColumn > hiColumn) return false;
    const double py = j + 0.5;
    // Along a row each edge function is linear in px, so each edge admits an interval of columns and the
    // span is their intersection, narrowed edge by edge (lo <= hi throughout: an edge that empties it ends
    // the call). Columns are held as doubles (small integers, exact) so that the guesses need no
    // conversions. Where crossingMargin holds (completeSetup: b's sign certain and a bound delta on the
    // distance between the double crossing x_e = row * negInverseB and the exact one x*), x_e clamped to
    // [lo, hi + 1] and farther than delta from every centre puts x* strictly between the same two centres:
    // its nearest integer g is the boundary column, the first inside for b > 0 (inside right of x*) and
    // the first outside for b < 0, and no centre of the row is a tie. Clamped, x_e <= lo puts x* left of
    // lo's centre and x_e >= hi + 1 right of hi's (delta bounds the error over all of those x_e, see
    // completeSetup). Elsewhere (a centre within delta of x_e, b's sign not certain) finishRowSpan decides
    // from the filtered values and the exact sign: a call only there (a tail call), so that this common
    // path keeps everything in registers.
    // An edge whose b's sign is not certain (nearly parallel to the rows; crossingMargin not above 0) has the
    // same side at every column of the window when |row| - |b| pxMax exceeds edgeBound (which bounds the rounding
    // of every centre's value, row + b px as covers() evaluates it) by more than the rounding of that sum (2 u of
    // |row| + |b| pxMax, taken 8 u): then each value has row's sign and lies beyond its bound, so the filtered
    // test decides every column alike. Only the rows near the edge's own are left to finishRowSpan (on Blunt Fin's
    // front and side views, whose axis-aligned faces have edges exactly parallel to the rows, 10% and 27% of the
    // calls went there, docs/performance.md).
    double lo = loColumn, hi = hiColumn;
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
        const EdgeFunction &e = edge[k];
        const double row = e.a + e.c * py;
        if (!(crossingMargin[k] > 0)) {
            const double r = std::fabs(row), slope = std::fabs(e.b) * (hi + 0.5);
            if (!(r - slope > edgeBound[k] + 8 * kUnitRoundoff * (r + slope)))
                return finishRowSpan(k, py, int(lo), int(hi), first, last);
            if (row < 0) return false; // outside at every column
            continue;                  // inside at every column
        }
        double x = row * negInverseB[k];
        const double end = hi + 1.0;
        // Clamped so that NaN stays NaN (and then fails the margin test); it cannot occur where the margin
        // holds (completeSetup), but the test does not rely on that.
        x = x < lo ? lo : x;
        x = x > end ? end : x;
        const double g = (x + kRoundingShift) - kRoundingShift; // x in [0, 2^31]
        if (!(std::fabs(x - g) < crossingMargin[k])) return finishRowSpan(k, py, int(lo), int(hi), first, last);
        if (e.b > 0) {
            if (g > hi) return false; // x* right of every centre
            lo = g;
        } else {
            if (!(g > lo)) return false; // x* left of every centre
            hi = g - 1.0;
        }
    }
    first = int(lo);
    last = int(hi);
    return true;
}

bool ScreenTriangle::finishRowSpan(int k, double py, int lo, int hi, int &first, int &last) const {
    if (!narrowByExactSign(k, py, lo, hi)) return false;
    for (++k; k < 3; ++k) {
        const EdgeCut cut = narrowByGuess(edge[k], negInverseB[k], edgeBound[k], py, lo, hi);
        if (cut == EdgeCut::Empty) return false;
        if (cut == EdgeCut::Undecided && !narrowByExactSign(k, py, lo, hi)) return false;
    }
    first = lo;
    last = hi;
    return true;
}

bool ScreenTriangle::narrowByExactSign(int k, double py, int &lo, int &hi) const {
    const EdgeFunction &e = edge[k];
    const double row = e.a + e.c * py;
    // Columns and rows here are never negative (px, py >= 0.5), so the bound of insideEdge is
    // rowBound + boundB px, its row part taken once.
    const double rowBound = e.boundA + e.boundC * py;
    auto inside = [&](int i) {
        const double px = i + 0.5;
        return insideEdge(k, row + e.b * px, rowBound + e.boundB * px, px, py);
    };
    // The sides at both ends, then the boundary between them by bisection (x_e first). The perturbed sign is
    // monotone in px whatever b's sign (when b is exactly 0 it is constant along the row), so the inside
    // columns are an interval reaching one end of [lo, hi] or none.
    const bool inLo = inside(lo);
    if (lo == hi) return inLo;
    const bool inHi = inside(hi);
    if (inLo == inHi) return inLo;
    // The first column whose side differs from lo's lies in (L, H]: inside(L) == inLo != inside(H).
    int L = lo, H = hi;
    auto probe = [&](int i) { (inside(i) == inLo ? L : H) = i; };
    const double guess = ceilGuess(row * negInverseB[k] - 0.5); // clamped if b = 0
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

// project()'s rounding, in units of kUnitRoundoff times its inputs' magnitudes (derivation at
// TriangleSetup::projectVertex): 6 for the dot products with the rounded offset, a few for the camera
// basis being orthonormal only to rounding (the rays are defined on it), doubled for safety.
constexpr double kProjectionRoundingUnits = 16;
// The first-order bound holds while the relative error of the depth stays this small; beyond (a vertex
// nearly in the eye plane far off to the side) the candidates keep a full pixel of margin, as before.
constexpr double kFirstOrderLimit = 1e-3;

// A face whose candidate box holds at most this many pixel centres has each of them tested against its projected
// triangle (centresOutsideProjection): 27% of the faces the front view of Blunt Fin at 512 x 512 set up covered
// no centre, most with a box of one to four (docs/performance.md, fifteenth session).
constexpr int kCentresTested = 4;

// Whether every pixel centre (i + 0.5, j + 0.5) of columns [colBegin, colEnd) and rows [rowBegin, rowEnd) lies
// outside the triangle of the computed vertex projections (x[k], y[k]) grown by (mx, my), the bound on each
// projection's rounding (TriangleSetup::projectVertex). The exact projection of a face wholly in front of the eye
// is the triangle of its vertices' exact projections (a central or parallel projection maps the face's plane to
// the screen projectively), which lies in the Minkowski sum of the computed triangle and the box [-mx, mx] x
// [-my, my]; a centre outside that sum is on no ray that crosses the face, however a tie would be perturbed.
// Outside the sum across the edge (a, b) of a triangle of orientation s means s F(c) < -(mx |dy| + my |dx|),
// with d = b - a and F(c) = dx (cy - ay) - dy (cx - ax) (the box's support along the edge's outward normal).
// F in double is within 7 u P of F on the computed points (P = |dx (cy - ay)| + |dy (cx - ax)|: the two
// differences, the products and the difference each rounded once), the orientation likewise within 7 u of its
// permanent: both are tested with 8 u, and the limit is taken 2^-48 larger for its own rounding. False when
// the computed triangle's orientation is not certain.
bool centresOutsideProjection(const double (&x)[3], const double (&y)[3], double mx, double my, int colBegin,
                              int colEnd, int rowBegin, int rowEnd) {
    const double u = kUnitRoundoff;
    const double x10 = x[1] - x[0], y10 = y[1] - y[0], x20 = x[2] - x[0], y20 = y[2] - y[0];
    const double area = x10 * y20 - y10 * x20;
    if (!(std::fabs(area) > 8 * u * (std::fabs(x10 * y20) + std::fabs(y10 * x20)))) return false; // also NaN
    // Each edge's difference and support, signed so that inside is f >= 0 (s F), once; then every centre against
    // all three edges without an early exit (which edge separates is not predictable).
    const double s = area > 0 ? 1.0 : -1.0;
    double dx[3], dy[3], support[3];
    for (int k = 0; k < 3; ++k) {
        const int n = k == 2 ? 0 : k + 1;
        dx[k] = x[n] - x[k], dy[k] = y[n] - y[k];
        support[k] = mx * std::fabs(dy[k]) + my * std::fabs(dx[k]);
    }
    bool all = true;
    for (int j = rowBegin; j < rowEnd; ++j)
        for (int i = colBegin; i < colEnd; ++i) {
            const double cx = i + 0.5, cy = j + 0.5;
            bool outside = false;
            for (int k = 0; k < 3; ++k) {
                const double ex = cx - x[k], ey = cy - y[k];
                const double f = dx[k] * ey - dy[k] * ex, permanent = std::fabs(dx[k] * ey) + std::fabs(dy[k] * ex);
                outside |= s * f < -((support[k] + 8 * u * permanent) * (1 + 0x1p-48));
            }
            all &= outside;
        }
    return all;
}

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

bool TriangleSetup::bounds(const RenderTriangle &tri, ScreenTriangle &st, VertexProjectionCache *cache,
                           ProjectedExtent *extent) const {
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

    // Extent of the face's part in front of the near plane: its vertices there and the points where its
    // edges cross the plane.
    ProjectedExtent e{INFINITY, -INFINITY, INFINITY, -INFINITY};
    // The candidates must hold every pixel centre in the exact projection. A face wholly in front is the
    // convex hull of its vertices' projections, each within projectVertex's bound of the computed one; a clipped
    // face (its clip points interpolated in double), or a vertex beyond the first-order bound, keeps a full
    // pixel of margin.
    double marginX = 0, marginY = 0;
    bool tight = inFront == 3;
    auto extend = [&](double px, double py) {
        e.xMin = std::min(e.xMin, px), e.xMax = std::max(e.xMax, px);
        e.yMin = std::min(e.yMin, py), e.yMax = std::max(e.yMax, py);
    };
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
        const int n = k == 2 ? 0 : k + 1;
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
    if (extent) *extent = e;
    if (!pixelCentresIn(e.yMin - marginY, e.yMax + marginY, cam.height(), st.rowBegin, st.rowEnd)) return false;
    if (!pixelCentresIn(e.xMin - marginX, e.xMax + marginX, cam.width(), st.colBegin, st.colEnd)) return false;
    // A few candidate centres: a face between them covers none (a box test cannot see that).
    if (tight && (st.rowEnd - st.rowBegin) * (st.colEnd - st.colBegin) <= kCentresTested) {
        const double x[3] = {vertex[0].px, vertex[1].px, vertex[2].px}, y[3] = {vertex[0].py, vertex[1].py, vertex[2].py};
        if (centresOutsideProjection(x, y, marginX, marginY, st.colBegin, st.colEnd, st.rowBegin, st.rowEnd))
            return false;
    }
    // The exact orientation last, for the faces that still have candidates (about half of Blunt Fin's: the rest are
    // between centres or outside the image, and their exact predicate was most of what they cost).
    st.orientation = rays_.orientation(tri.p[0], tri.p[1], tri.p[2]);
    return st.orientation != 0; // 0: seen exactly edge-on, no ray crosses it
}

bool TriangleSetup::setup(const RenderTriangle &tri, ScreenTriangle &st) const {
    if (!bounds(tri, st)) return false;
    completeSetup(tri, st);
    return true;
}

namespace {

// rowSpan's crossingMargin for edge e (its b, c flipped to the face's orientation, negInverseB = -1 / b, and
// bound, which bounds |row - A| at every candidate row, row = a + c py in double and A its exact value at
// px = 0): 0.5 - delta, delta a bound on |x_e - x*| for the double crossing x_e = row * negInverseB, |x_e| <=
// colEnd, and the exact one x* = -A / B (B the exact slope, |b - B| <= boundB); not above 0 (or NaN: never
// met) where that does not hold. With rho = boundB / |b| <= 1/2:
//   |A / B - row / b| = |A (b - B) + B (row - A)| / |B b| <= |x*| rho + bound / |b|, and x_e = -(row / b)
//   (1 + e1) (1 + e2) (the quotient and the product, |e| <= u) adds at most 2.0001 u |x_e|; with |x*| <=
//   |x_e| + delta, delta (1 - rho) <= (rho + 2.0001 u) |x_e| + bound / |b|, so for |x_e| <= colEnd
//   delta <= 2 (rho + 2.0001 u) colEnd + 2 bound / |b|, below the (4 rho + 16 u) colEnd + 2 bound / |b| taken.
// Beyond colEnd (or below 0) the same inequality puts x* farther out than x_e less a fraction of |x_e|
// (its factor 2 (rho + 2.0001 u) < 1), so a clamped x_e still lies on the same side of every candidate
// centre as x*. For rho above 1/4 the delta taken exceeds 1/2 (colEnd >= 1) and the margin is negative:
// the derivation's rho <= 1/2 needs no test. The computed delta is taken 1/64 larger, which covers the few roundings of its own
// evaluation (each relative u), plus 2^-52 for the rounding of 0.5 - delta (at most 2^-54). `row` must be
// finite where the margin holds (the derivation needs |row - A| <= bound), which |a| + |c| pyFar finite
// ensures.
double crossingMargin(const EdgeFunction &e, double negInverseB, double bound, int colEnd, double pyFar) {
    // b = 0 (inverseSlope infinite) gives a margin of -infinity or NaN, a NaN bound a NaN one: never met.
    if (!std::isfinite(std::fabs(e.a) + std::fabs(e.c) * pyFar)) return -1.0;
    const double inverseSlope = std::fabs(negInverseB);
    const double rho = e.boundB * inverseSlope;
    const double delta =
        ((4 * rho + 16 * kUnitRoundoff) * colEnd + 2 * bound * inverseSlope) * (1 + 1.0 / 64) + 0x1p-52;
    return 0.5 - delta;
}

} // namespace

void TriangleSetup::completeSetup(const RenderTriangle &tri, ScreenTriangle &st) const {
    const Camera &cam = camera_;
    // The vertex depths as bounds() computes them, and edge[k] = rays_.edge(p[k + 1], p[k + 2]), sharing
    // the vertices' offsets from the eye.
    rays_.triangleEdges(tri.p, st.edge, st.depth);
    st.checkDepthAccuracy = needsDepthAccuracyTest(st.depth);
    // Where the window bound is taken (rowSpan reads no centre beyond it).
    const double pxFar = st.colEnd - 0.5, pyFar = st.rowEnd - 0.5;
    for (int k = 0; k < 3; ++k) {
        EdgeFunction &e = st.edge[k];
        if (st.orientation < 0) e.a = -e.a, e.b = -e.b, e.c = -e.c;
        st.negInverseB[k] = -1.0 / e.b;
        st.edgeBound[k] = (e.boundA + e.boundB * pxFar) + e.boundC * pyFar; // covers()'s expression there
        st.crossingMargin[k] = crossingMargin(e, st.negInverseB[k], st.edgeBound[k], st.colEnd, pyFar);
    }
    st.source = &tri;
    st.rays = &rays_;
    st.faceId = tri.faceId;

    const Vec3 fw = forward_, ru = ru_, rv = rv_;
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

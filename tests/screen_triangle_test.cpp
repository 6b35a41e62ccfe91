// ScreenTriangle::rowSpan against the per-centre rule it implements (ScreenTriangle::covers): for any row
// and any column window, including empty windows, single columns and windows reaching past the image, the
// span is exactly the set of covered centres of the window. rowSpan decides most edges from the double
// guess of the edge's crossing checked by the filtered test, and falls back to the exact sign where that
// does not decide (centres on or within rounding of an edge, edges nearly parallel to the rows); the faces
// here are drawn to reach both.
#include "property_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace tetscan {
namespace {

using test::drawScreenCase;
using test::drawTriangle;

// The covered centres of row j within columns [colFrom, colTo), column by column with `covers`: their
// first and last, and whether they form one run (a face is convex, so they must).
struct ReferenceSpan {
    bool any = false, contiguous = true;
    int first = 0, last = -1;
};

ReferenceSpan referenceSpan(const ScreenTriangle &st, int j, int colFrom, int colTo) {
    ReferenceSpan ref;
    for (int i = colFrom; i < colTo; ++i) {
        if (!st.covers(i + 0.5, j + 0.5)) continue;
        if (ref.any && i != ref.last + 1) ref.contiguous = false;
        if (!ref.any) ref.first = i;
        ref.any = true;
        ref.last = i;
    }
    return ref;
}

// Where rowSpan's fast path cannot decide an edge on row j: its slope's sign is not certain, or a centre of
// the row within [colFrom, colTo) lies within the edge function's rounding bound (a tie, decided exactly).
bool needsExactSign(const ScreenTriangle &st, int j, int colFrom, int colTo) {
    const double py = j + 0.5;
    for (const EdgeFunction &e : st.edge) {
        if (!(std::fabs(e.b) > e.boundB)) return true;
        for (int i = std::max(colFrom, 0); i < colTo; ++i) {
            const double px = i + 0.5;
            const double value = (e.a + e.c * py) + e.b * px;
            if (std::fabs(value) <= e.boundA + e.boundB * px + e.boundC * py) return true;
        }
    }
    return false;
}

void assertRowSpanMatches(const ScreenTriangle &st, int j, int colFrom, int colTo) {
    const ReferenceSpan ref = referenceSpan(st, j, colFrom, colTo);
    RC_ASSERT(ref.contiguous);
    int first = 0, last = -1;
    const bool any = st.rowSpan(j, colFrom, colTo, first, last);
    if (any != ref.any || (any && (first != ref.first || last != ref.last)))
        RC_FAIL("row " + std::to_string(j) + " window [" + std::to_string(colFrom) + ", " + std::to_string(colTo) +
                "): rowSpan " + (any ? "[" + std::to_string(first) + ", " + std::to_string(last) + "]" : "none") +
                ", covers " + (ref.any ? "[" + std::to_string(ref.first) + ", " + std::to_string(ref.last) + "]" : "none"));
}

// A face seen by the camera with one edge parallel to the rows (exactly, for the aligned screen) or within
// 2^-k pixel of it: |b| is then within its rounding bound, the case the fast path leaves to the exact sign.
RenderTriangle drawNearlyHorizontalEdge(const test::ScreenCase &c, const Camera &camera, uint32_t faceId) {
    RenderTriangle tri = drawTriangle(c, camera, faceId);
    double px[3], py[3];
    for (int k = 0; k < 3; ++k) test::drawPixelPoint(c, px[k], py[k]);
    const int tilt = *rc::gen::inRange(0, 4);
    py[1] = py[0] + (tilt == 0 ? 0.0 : std::ldexp(double(tilt - 2), -*rc::gen::inRange(20, 50)));
    for (int k = 0; k < 3; ++k) {
        const Ray ray = camera.rayAt(px[k], py[k]);
        tri.p[k] = ray.origin + ray.direction * (*rc::gen::inRange(1, 25) * 0.25);
    }
    return tri;
}

// A column window: anywhere (from two columns before the image to two past it, so also empty when
// colTo <= colFrom), a single column, empty on purpose, or the whole image.
void drawWindow(int width, int &colFrom, int &colTo) {
    switch (*rc::gen::inRange(0, 4)) {
    case 0:
        colFrom = *rc::gen::inRange(-2, width + 3);
        colTo = *rc::gen::inRange(-2, width + 3);
        break;
    case 1:
        colFrom = *rc::gen::inRange(0, width);
        colTo = colFrom + 1;
        break;
    case 2:
        colTo = *rc::gen::inRange(-2, width + 3);
        colFrom = colTo + *rc::gen::inRange(0, 3);
        break;
    default:
        colFrom = 0;
        colTo = width;
        break;
    }
}

TETSCAN_PROP(RowSpan, IsTheCoveredCentresOfAnyWindow, 1000) {
    const test::ScreenCase screen = drawScreenCase(48, 32);
    const Camera camera(screen.view, screen.width, screen.height);
    const TriangleSetup setup(camera, screen.sceneRadius);
    // Several faces per screen: many drawn faces cover no centre (sub-pixel, off the image, edge-on) and
    // are not set up, which setup's own tests cover.
    int setUp = 0;
    bool exactNeeded = false;
    const int faces = *rc::gen::inRange(1, 9);
    for (int f = 0; f < faces; ++f) {
        const RenderTriangle tri = *rc::gen::arbitrary<bool>() ? drawTriangle(screen, camera, uint32_t(f))
                                                              : drawNearlyHorizontalEdge(screen, camera, uint32_t(f));
        ScreenTriangle st;
        if (!setup.setup(tri, st)) continue;
        ++setUp;
        for (int w = 0; w < 4; ++w) {
            int colFrom, colTo;
            drawWindow(screen.width, colFrom, colTo);
            // Rows from one before the image to one past it (rowSpan must say none there).
            for (int j = -1; j <= screen.height; ++j) {
                assertRowSpanMatches(st, j, colFrom, colTo);
                exactNeeded = exactNeeded || (j >= st.rowBegin && j < st.rowEnd && needsExactSign(st, j, colFrom, colTo));
            }
        }
    }
    RC_CLASSIFY(setUp == 0, "no face set up");
    RC_CLASSIFY(exactNeeded, "an edge left to the exact sign");
}

// The same against covers at scales and offsets far from the unit scene: the screen case and its faces
// scaled by 2^s (s from -60 to 60) and moved by 2^(s + m) along a drawn direction (m up to 30, so that the
// coordinates' rounding is far coarser than the face), with vertices on pixel centres, slivers, edges
// within rounding of the rows and faces nearly edge-on among the drawn faces. rowSpan decides most edges
// from the double crossing with its error bound (crossingMargin) and leaves the rest to the filtered
// values and the exact sign; both kinds must occur and agree with covers everywhere.
TETSCAN_PROP(RowSpan, IsTheCoveredCentresAtExtremeScalesAndOffsets, 2000) {
    test::ScreenCase screen = drawScreenCase(40, 24);
    const double scale = std::ldexp(1.0, *rc::gen::inRange(-60, 61));
    const bool offset = *rc::gen::arbitrary<bool>();
    const Vec3 shift = offset ? Vec3{double(*rc::gen::inRange(-4, 5)), double(*rc::gen::inRange(-4, 5)),
                                     double(*rc::gen::inRange(-4, 5))} *
                                    (scale * std::ldexp(1.0, *rc::gen::inRange(0, 31)))
                              : Vec3{};
    // Faces are drawn for the unit view and then moved with it, so that they stay in view.
    const Camera unitCamera(screen.view, screen.width, screen.height);
    test::ScreenCase moved = screen;
    moved.view.eye = screen.view.eye * scale + shift;
    moved.view.target = screen.view.target * scale + shift;
    moved.view.orthoHeight = screen.view.orthoHeight * scale;
    moved.sceneRadius = screen.sceneRadius * scale;
    const Camera camera(moved.view, moved.width, moved.height);
    const TriangleSetup setup(camera, moved.sceneRadius);
    int setUp = 0;
    bool marginDecides = false, marginFails = false;
    const int faces = *rc::gen::inRange(1, 7);
    for (int f = 0; f < faces; ++f) {
        RenderTriangle tri = *rc::gen::arbitrary<bool>() ? drawTriangle(screen, unitCamera, uint32_t(f))
                                                        : drawNearlyHorizontalEdge(screen, unitCamera, uint32_t(f));
        for (Vec3 &p : tri.p) p = p * scale + shift;
        ScreenTriangle st;
        if (!setup.setup(tri, st)) continue;
        ++setUp;
        for (int k = 0; k < 3; ++k) (st.crossingMargin[k] > 0 ? marginDecides : marginFails) = true;
        int colFrom, colTo;
        drawWindow(moved.width, colFrom, colTo);
        for (int j = -1; j <= moved.height; ++j) {
            assertRowSpanMatches(st, j, colFrom, colTo);
            assertRowSpanMatches(st, j, 0, moved.width);
        }
    }
    RC_CLASSIFY(setUp == 0, "no face set up");
    RC_CLASSIFY(marginDecides, "an edge with a crossing margin");
    RC_CLASSIFY(marginFails, "an edge without one");
}

// PixelRays::triangleEdges shares the vertices' offsets between the edges; it must give the bits of the
// separate edge() and depth() calls (completeSetup's edge functions are read by the renderer), and
// completeSetup's edges must be those, flipped to the orientation, for both projections and any face.
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TETSCAN_PROP(TriangleSetup, EdgeFunctionsAreTheSeparateEdgeCallsBitForBit, 500) {
    const test::ScreenCase screen = drawScreenCase(48, 32);
    const Camera camera(screen.view, screen.width, screen.height);
    const TriangleSetup setup(camera, screen.sceneRadius);
    const PixelRays &rays = setup.rays();
    const RenderTriangle tri = drawTriangle(screen, camera, 0);
    EdgeFunction shared[3];
    double depth[3];
    rays.triangleEdges(tri.p, shared, depth);
    for (int k = 0; k < 3; ++k) {
        const EdgeFunction e = rays.edge(tri.p[(k + 1) % 3], tri.p[(k + 2) % 3]);
        const EdgeFunction &s = shared[k];
        RC_ASSERT(sameBits(s.a, e.a) && sameBits(s.b, e.b) && sameBits(s.c, e.c));
        RC_ASSERT(sameBits(s.boundA, e.boundA) && sameBits(s.boundB, e.boundB) && sameBits(s.boundC, e.boundC));
        RC_ASSERT(sameBits(depth[k], rays.depth(tri.p[k])));
    }
    ScreenTriangle st;
    if (!setup.setup(tri, st)) return;
    const double flip = st.orientation < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 3; ++k) {
        RC_ASSERT(sameBits(st.edge[k].a, flip * shared[k].a) && sameBits(st.edge[k].b, flip * shared[k].b) &&
                  sameBits(st.edge[k].c, flip * shared[k].c));
        RC_ASSERT(sameBits(st.edge[k].boundB, shared[k].boundB) && sameBits(st.depth[k], depth[k]));
    }
}

// The aligned screen of property_support.h (one world unit per pixel, pixel (x, y) at world (x, -y)), 16 x 16.
struct AlignedScreen {
    test::ScreenCase screen;
    Camera camera;
    TriangleSetup setup;
    AlignedScreen() : screen(make()), camera(screen.view, screen.width, screen.height), setup(camera, screen.sceneRadius) {}
    static test::ScreenCase make() {
        test::ScreenCase c;
        c.width = c.height = 16;
        c.view.projection = Projection::Orthographic;
        c.view.eye = {8, -8, 8};
        c.view.target = {8, -8, 0};
        c.view.up = {0, 1, 0};
        c.view.orthoHeight = 16;
        return c;
    }
    // The face with vertices at pixels (px[k], py[k]), exactly: world (px, -py) at depth 1.
    static RenderTriangle triangle(const double (&px)[3], const double (&py)[3]) {
        RenderTriangle tri{};
        for (int k = 0; k < 3; ++k) {
            tri.p[k] = Vec3{px[k], -py[k], 7};
            tri.s[k] = k;
        }
        tri.tetAbove = 0;
        tri.tetBelow = kOutside;
        return tri;
    }
};

// Every window of every row of the aligned screen against covers.
void expectEveryWindowMatches(const ScreenTriangle &st) {
    for (int j = 0; j < 16; ++j)
        for (int from = 0; from <= 16; ++from)
            for (int to = from; to <= 16; ++to) {
                int f = 0, l = -1;
                const bool any = st.rowSpan(j, from, to, f, l);
                int refFirst = -1, refLast = -1;
                for (int i = from; i < to; ++i)
                    if (st.covers(i + 0.5, j + 0.5)) {
                        if (refFirst < 0) refFirst = i;
                        refLast = i;
                    }
                ASSERT_EQ(any, refFirst >= 0) << "row " << j << " window [" << from << ", " << to << ")";
                if (any) {
                    ASSERT_EQ(f, refFirst) << "row " << j << " window [" << from << ", " << to << ")";
                    ASSERT_EQ(l, refLast) << "row " << j << " window [" << from << ", " << to << ")";
                }
            }
}

// The span becomes empty at the first edge, and a later edge needs the exact fallback, whose bisection
// assumes a window of one column at least (rowSpan narrows the window edge by edge and stops once it is
// empty; a version that went on would bisect an empty window). Edge 0 (v1 v2) crosses row 3 at x = 10.75
// and leaves the one-column window [10, 11) empty as lo = 11, hi = 10. Edge 2 (v0 v1) is tilted by d pixels over 8 from
// the row through v1, so little that the sign of its b is not certain in double (the fallback's case) and
// the rounding of the vertices decides where it crosses row 3; for some d it crosses between columns 10 and
// 11, and the bisection run on the empty window would then report column 10 or 11. A search over d finds
// those faces deterministically; each must report no span in [10, 11) and match covers in every window.
TEST(RowSpan, SpanEmptiedByTheFirstEdgeStaysEmpty) {
    const Camera camera(perspectiveView({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 60), 16, 16);
    const TriangleSetup setup(camera, 4);
    int found = 0;
    for (int m = -400; m <= 400; ++m) {
        const double px[3] = {18.75, 10.75, 8.75}, py[3] = {3.5 + m * 0x1p-52, 3.5, 0.5};
        RenderTriangle tri{};
        for (int k = 0; k < 3; ++k) {
            const Ray ray = camera.rayAt(px[k], py[k]);
            tri.p[k] = ray.origin + ray.direction * 2.0;
            tri.s[k] = k;
        }
        tri.tetAbove = 0;
        tri.tetBelow = kOutside;
        ScreenTriangle st;
        ASSERT_TRUE(setup.setup(tri, st)) << "m " << m;
        ASSERT_LE(st.colBegin, 10);
        ASSERT_GT(st.rowEnd, 3);
        ASSERT_GT(std::fabs(st.edge[0].b), st.edge[0].boundB); // edge 0 takes the fast path
        ASSERT_FALSE(st.covers(10.5, 3.5)) << "m " << m;     // outside edge 0
        if (!(std::fabs(st.edge[2].b) <= st.edge[2].boundB)) continue;
        int first = -7, last = -7;
        EXPECT_FALSE(st.rowSpan(3, 10, 11, first, last)) << "m " << m << ": [" << first << ", " << last << "]";
        expectEveryWindowMatches(st);
        ++found;
    }
    EXPECT_GT(found, 0);
}

// Edges whose crossing of a row lies exactly on a pixel centre or within 2^-k pixel of one (k from 10 to
// 60, on both sides), at slopes from steep to nearly parallel to the rows: the crossing's double value then
// lies within its error bound of the centre for the closest ones, which rowSpan must leave to the exact
// sign, and just outside it for the others, which its crossing bound decides. On the aligned screen the
// vertices are exact, so covers decides the centres exactly; every window of every row must match it.
TEST(RowSpan, CrossingsAtAndNearPixelCentres) {
    const AlignedScreen a;
    int faces = 0, margins = 0;
    for (int k = 10; k <= 60; k += 5)
        for (const double side : {-1.0, 0.0, 1.0})
            for (const double run : {0.25, 1.0, 5.0, 12.0}) {
                // Edge v1 -> v2 from (7.5 + side 2^-k, 0.25) down to (7.5 + run, 15.75): at row 0 (py = 0.5)
                // it crosses at 7.5 + side 2^-k + run / 62, so the top row's crossing sits on (or by) a
                // centre when run / 62 is negligible, and lower rows sweep the other columns.
                const double x0 = 7.5 + side * std::ldexp(1.0, -k);
                for (const bool flip : {false, true}) {
                    const double px[3] = {flip ? 15.75 : 0.25, x0, 7.5 + run},
                                 py[3] = {flip ? 0.25 : 15.75, 0.25, 15.75};
                    ScreenTriangle st;
                    if (!a.setup.setup(a.triangle(px, py), st)) continue;
                    ++faces;
                    for (int e = 0; e < 3; ++e) margins += st.crossingMargin[e] > 0 ? 1 : 0;
                    expectEveryWindowMatches(st);
                    if (::testing::Test::HasFatalFailure()) {
                        ADD_FAILURE() << "k " << k << " side " << side << " run " << run << " flip " << flip;
                        return;
                    }
                }
            }
    EXPECT_EQ(faces, 11 * 3 * 4 * 2);
    EXPECT_GT(margins, 0);
}

// The crossing margin is what it claims: on every candidate row of random faces, a crossing in double that
// is farther than 0.5 - crossingMargin from every centre puts the exact crossing between the same two
// centres, which the exact sign at those centres shows (the centre left of it and the centre right of it
// have opposite exact signs, the right one of b's sign).
TETSCAN_PROP(RowSpan, CrossingMarginBoundsTheCrossingError, 300) {
    const test::ScreenCase screen = drawScreenCase(48, 32);
    const Camera camera(screen.view, screen.width, screen.height);
    const TriangleSetup setup(camera, screen.sceneRadius);
    const PixelRays &rays = setup.rays();
    int checked = 0;
    for (int f = 0; f < 8; ++f) {
    const RenderTriangle tri = *rc::gen::arbitrary<bool>() ? drawTriangle(screen, camera, uint32_t(f))
                                                          : drawNearlyHorizontalEdge(screen, camera, uint32_t(f));
    ScreenTriangle st;
    if (!setup.setup(tri, st)) continue;
    for (int k = 0; k < 3; ++k) {
        const EdgeFunction &e = st.edge[k];
        if (!(st.crossingMargin[k] > 0)) continue;
        RC_ASSERT(std::fabs(e.b) > e.boundB); // the margin implies b's sign
        for (int j = st.rowBegin; j < st.rowEnd; ++j) {
            const double py = j + 0.5;
            const double x = (e.a + e.c * py) * st.negInverseB[k];
            if (!(x >= 0.5 && x <= st.colEnd - 0.5)) continue; // between two candidate centres
            const double g = std::nearbyint(x);
            if (!(std::fabs(x - g) < st.crossingMargin[k])) continue;
            // Exact signs (inside positive) at the centres g - 0.5 and g + 0.5 on either side of x.
            auto exactInside = [&](double px) {
                return rays.perturbedEdgeSign(tri.p[(k + 1) % 3], tri.p[(k + 2) % 3], px, py) == st.orientation;
            };
            const bool left = exactInside(g - 0.5), right = exactInside(g + 0.5);
            RC_ASSERT(left != right);
            RC_ASSERT(right == (e.b > 0));
            ++checked;
        }
    }
    }
    RC_CLASSIFY(checked == 0, "no crossing checked");
}

// Edges through pixel centres on both sides of a span: the double test cannot decide those centres and the
// exact perturbed rule does (the top-left rule: of two faces sharing an edge through centres, exactly one
// covers each of them).
TEST(RowSpan, CentresOnSharedEdgeBelongToExactlyOneFace) {
    const AlignedScreen a;
    // Two faces sharing the edge (3.5, 0.5) - (9.5, 12.5), x = 3.5 + j / 2 on row j: through the centre of
    // every even row. Their other edges pass through centres too (x = 0.5 + (12 - j) / 4, x = 15.5 - j / 2,
    // and the rows 0 and 12).
    const RenderTriangle left = a.triangle({3.5, 9.5, 0.5}, {0.5, 12.5, 12.5});
    const RenderTriangle right = a.triangle({9.5, 3.5, 15.5}, {12.5, 0.5, 0.5});
    ScreenTriangle sl, sr;
    ASSERT_TRUE(a.setup.setup(left, sl));
    ASSERT_TRUE(a.setup.setup(right, sr));
    int onEdge = 0;
    for (int j = 0; j < 16; ++j) {
        int lf = 0, ll = -1, rf = 0, rl = -1;
        const bool la = sl.rowSpan(j, 0, 16, lf, ll), ra = sr.rowSpan(j, 0, 16, rf, rl);
        for (int i = 0; i < 16; ++i) {
            const bool inL = la && lf <= i && i <= ll, inR = ra && rf <= i && i <= rl;
            ASSERT_EQ(inL, sl.covers(i + 0.5, j + 0.5)) << "left face, pixel " << i << ", " << j;
            ASSERT_EQ(inR, sr.covers(i + 0.5, j + 0.5)) << "right face, pixel " << i << ", " << j;
            // A centre on the shared edge, strictly between its end points' rows: exactly one face has it.
            if (j >= 1 && j <= 11 && i + 0.5 == 3.5 + j / 2.0) {
                ++onEdge;
                EXPECT_NE(inL, inR) << "pixel " << i << ", " << j;
            }
        }
    }
    EXPECT_EQ(onEdge, 5); // rows 2, 4, 6, 8 and 10
}

// pixelCentresIn against its definition in libm's ceil and floor: for n in 0 .. 5 and every lo, hi of a grid of
// values that lands on centres, on pixel edges, just beside both (one ulp), far outside the image (clip points
// project ~1e9 widths away), at the limits of int and double, and NaN.
TEST(PixelCentresIn, MatchesTheCeilAndFloorDefinition) {
    std::vector<double> values = {-INFINITY, -1e300, -3e9, -2147483649.0, -1e9, INFINITY, 1e300, 3e9, 2147483648.0, 1e9,
                                  std::nan("")};
    for (int k = -12; k <= 24; ++k) {
        const double x = k * 0.25;
        values.insert(values.end(), {x, std::nextafter(x, -INFINITY), std::nextafter(x, INFINITY)});
    }
    int compared = 0, some = 0;
    for (int n = 0; n <= 5; ++n)
        for (double lo : values)
            for (double hi : values) {
                const double b = std::max(std::ceil(lo - 0.5), 0.0), e = std::min(std::floor(hi - 0.5) + 1.0, double(n));
                const bool expected = b < e;
                int begin = -7, end = -7;
                ASSERT_EQ(pixelCentresIn(lo, hi, n, begin, end), expected) << "n " << n << " lo " << lo << " hi " << hi;
                ++compared;
                if (!expected) continue;
                ++some;
                EXPECT_EQ(begin, int(b)) << "n " << n << " lo " << lo << " hi " << hi;
                EXPECT_EQ(end, int(e)) << "n " << n << " lo " << lo << " hi " << hi;
            }
    EXPECT_GT(some, compared / 10); // the grid reaches both answers
}

// A sliver across four pixels whose box holds the centres (9.5 | 10.5, 9.5 | 10.5) but which passes between them
// (x + y from 19.7 to 19.8, the centres' sums being 19, 20 and 21) covers none and is not set up; moved onto the
// diagonal through (9.5, 10.5) and (10.5, 9.5) (x + y from 19.95 to 20.05, its thin tip at x = 9.45) it covers
// (10.5, 9.5) and is.
TEST(ScreenTriangleSetup, SliverBetweenItsCandidateCentresIsNotSetUp) {
    const Camera camera(perspectiveView({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 60), 16, 16);
    const TriangleSetup setup(camera, 4);
    auto sliver = [&](double shift) {
        const double px[3] = {9.2 + shift, 10.5 + shift, 10.6 + shift}, py[3] = {10.5, 9.2, 9.2};
        RenderTriangle tri{};
        for (int k = 0; k < 3; ++k) {
            const Ray ray = camera.rayAt(px[k], py[k]);
            tri.p[k] = ray.origin + ray.direction * 2.0;
        }
        tri.tetAbove = 0;
        tri.tetBelow = kOutside;
        return tri;
    };
    ScreenTriangle st;
    const RenderTriangle between = sliver(0.0);
    EXPECT_FALSE(setup.setup(between, st));
    EXPECT_FALSE(setup.bounds(between, st));
    const RenderTriangle across = sliver(0.25);
    ASSERT_TRUE(setup.setup(across, st));
    EXPECT_TRUE(st.covers(10.5, 9.5));
    EXPECT_FALSE(st.covers(9.5, 10.5));
    EXPECT_FALSE(st.covers(9.5, 9.5));
}

} // namespace
} // namespace tetscan

// The exact 3D coverage predicates (src/render/pixel_rays.h) and the expansion arithmetic under them,
// checked against an independent exact reference: CGAL's arbitrary-precision rationals, with the pixel
// rays built from their definition (u = 2 px / W - 1, v = 1 - 2 py / H on the camera's double basis) and
// the perturbation (px + e, py + e^2) applied as derivatives. Inputs are drawn on coarse lattices and
// along axis and diagonal views, where exact ties (rays through edges, vertices and face planes) are
// common, and with wide exponents, where plain double arithmetic fails.
#include "property_support.h"
#include "render/exact_expansion.h"
#include "render/pixel_rays.h"
#include "render/screen_triangle.h"
#include "scene/camera.h"

#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <cmath>
#include <limits>
#include <utility>

namespace tetscan {
namespace {

using Q = CGAL::Exact_rational;

struct QVec {
    Q x, y, z;
};
QVec q(Vec3 v) { return {Q(v.x), Q(v.y), Q(v.z)}; }
QVec operator-(const QVec &a, const QVec &b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
QVec operator+(const QVec &a, const QVec &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
QVec operator*(const QVec &a, const Q &s) { return {a.x * s, a.y * s, a.z * s}; }
Q det(const QVec &a, const QVec &b, const QVec &c) {
    return a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
}
int sgn(const Q &v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }

// The edge function E_ab(px, py) = det[a - o, b - o, d] of the exact pixel ray, from its definition.
Q referenceEdge(const Camera &cam, Vec3 a, Vec3 b, Q px, Q py) {
    const Q u = Q(2) * px / Q(cam.width()) - Q(1), v = Q(1) - Q(2) * py / Q(cam.height());
    const QVec ru = q(cam.right() * cam.halfWidth()), rv = q(cam.up() * cam.halfHeight()), fw = q(cam.forward());
    const QVec eye = q(cam.eye());
    QVec o, d;
    if (cam.orthographic()) {
        o = eye + ru * u + rv * v;
        d = fw;
    } else {
        o = eye;
        d = fw + ru * u + rv * v;
    }
    return det(q(a) - o, q(b) - o, d);
}

// Sign at (px + e, py + e^2): the value, else its slope in px, else in py (E is linear in both).
int referencePerturbedSign(const Camera &cam, Vec3 a, Vec3 b, double px, double py) {
    const Q at = referenceEdge(cam, a, b, Q(px), Q(py));
    if (sgn(at) != 0) return sgn(at);
    const Q perX = referenceEdge(cam, a, b, Q(px) + Q(1), Q(py)) - at;
    if (sgn(perX) != 0) return sgn(perX);
    return sgn(referenceEdge(cam, a, b, Q(px), Q(py) + Q(1)) - at);
}

// The orientation: E_ab at the ray through c (perspective: det[a - eye, b - eye, c - eye]; orthographic:
// det[a - c, b - a, fw]).
int referenceOrientation(const Camera &cam, Vec3 a, Vec3 b, Vec3 c) {
    if (cam.orthographic()) return sgn(det(q(a) - q(c), q(b) - q(a), q(cam.forward())));
    const QVec eye = q(cam.eye());
    return sgn(det(q(a) - eye, q(b) - eye, q(c) - eye));
}

// The pixel ray's intersection with the plane of (a, b, c) as the exact quotient num / den, from the ray's
// definition: n . (a - o) / n . d with n = (b - a) x (c - a).
std::pair<Q, Q> referencePlaneQuotient(const Camera &cam, Vec3 a, Vec3 b, Vec3 c, double px, double py) {
    const QVec e1 = q(b) - q(a), e2 = q(c) - q(a);
    const QVec n{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
    auto dotQ = [](const QVec &x, const QVec &y) -> Q { return x.x * y.x + x.y * y.y + x.z * y.z; };
    const Q u = Q(2) * Q(px) / Q(cam.width()) - Q(1), v = Q(1) - Q(2) * Q(py) / Q(cam.height());
    const QVec ru = q(cam.right() * cam.halfWidth()), rv = q(cam.up() * cam.halfHeight()), fw = q(cam.forward());
    const QVec o = cam.orthographic() ? q(cam.eye()) + ru * u + rv * v : q(cam.eye());
    const QVec d = cam.orthographic() ? fw : fw + ru * u + rv * v;
    return {dotQ(n, q(a) - o), dotQ(n, d)};
}

// Views whose rays run along lattice lines and planes: axes, face and main diagonals, eyes on lattice
// points, odd sizes (the centre ray is exactly the forward axis), both projections.
Camera drawCamera() {
    const auto dir = *rc::gen::element(Vec3{0, 0, -1}, Vec3{-1, 0, 0}, Vec3{1, 1, 0}, Vec3{1, 1, 1}, Vec3{-1, 1, 1},
                                       Vec3{0.5, -0.25, 1});
    const Vec3 eye{double(*rc::gen::inRange(-3, 4)), double(*rc::gen::inRange(-3, 4)), double(*rc::gen::inRange(-3, 4))};
    const Vec3 up = std::fabs(dir.y) == 0 && std::fabs(dir.x) == 0 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    const int w = 2 * *rc::gen::inRange(0, 12) + 1, h = 2 * *rc::gen::inRange(0, 12) + 1;
    const bool ortho = *rc::gen::arbitrary<bool>();
    const ViewSpec view = ortho ? orthographicView(eye - dir * 6, eye, up, double(*rc::gen::inRange(2, 9)))
                                : perspectiveView(eye - dir * 6, eye, up, *rc::gen::element(30.0, 45.0, 90.0));
    return Camera(view, w, h);
}

// Lattice points (halves), where rays through vertices, edges and face planes are exact ties.
Vec3 drawLatticePoint() {
    auto c = [] { return *rc::gen::inRange(-8, 9) / 2.0; };
    return {c(), c(), c()};
}

TETSCAN_PROP(PixelRays, PerturbedEdgeSignIsExact, 400) {
    const Camera cam = drawCamera();
    const PixelRays rays(cam);
    const Vec3 a = drawLatticePoint(), b = drawLatticePoint();
    const double px = *rc::gen::inRange(0, cam.width()) + 0.5, py = *rc::gen::inRange(0, cam.height()) + 0.5;
    const int expected = referencePerturbedSign(cam, a, b, px, py);
    RC_ASSERT(rays.perturbedEdgeSign(a, b, px, py) == expected);
    // Antisymmetric, so a shared edge is watertight.
    RC_ASSERT(rays.perturbedEdgeSign(b, a, px, py) == -expected);
    RC_CLASSIFY(sgn(referenceEdge(cam, a, b, Q(px), Q(py))) == 0, "exact tie");
}

// The second-order tie: the pixel ray lies in the plane of an edge that is horizontal in the image (an edge
// in the centre row's plane y = eye.y of a view down -z), so the value and its x slope vanish and the y
// perturbation decides.
TETSCAN_PROP(PixelRays, HorizontalEdgeTiesFollowTheYPerturbation, 200) {
    const Vec3 eye{double(*rc::gen::inRange(-3, 4)), double(*rc::gen::inRange(-3, 4)), 6};
    const bool ortho = *rc::gen::arbitrary<bool>();
    const int w = 2 * *rc::gen::inRange(0, 12) + 1, h = 2 * *rc::gen::inRange(0, 12) + 1;
    const Vec3 target = eye - Vec3{0, 0, 6};
    const Camera cam(ortho ? orthographicView(eye, target, {0, 1, 0}, 4) : perspectiveView(eye, target, {0, 1, 0}, 45), w, h);
    const PixelRays rays(cam);
    auto inPlane = [&] { return Vec3{*rc::gen::inRange(-8, 9) / 2.0, eye.y, *rc::gen::inRange(-8, 5) / 2.0}; };
    const Vec3 a = inPlane(), b = inPlane();
    const double px = *rc::gen::inRange(0, w) + 0.5, py = h / 2.0;
    const int expected = referencePerturbedSign(cam, a, b, px, py);
    RC_ASSERT(rays.perturbedEdgeSign(a, b, px, py) == expected);
    RC_CLASSIFY(expected != 0, "decided by the y perturbation");
}

TETSCAN_PROP(PixelRays, OrientationIsExact, 400) {
    const Camera cam = drawCamera();
    const PixelRays rays(cam);
    const Vec3 a = drawLatticePoint(), b = drawLatticePoint(), c = drawLatticePoint();
    const int expected = referenceOrientation(cam, a, b, c);
    RC_ASSERT(rays.orientation(a, b, c) == expected);
    RC_CLASSIFY(expected == 0, "edge-on");
}

// The double edge function stays within its stated bound of the exact value, at the inputs where its
// arithmetic cancels most: points far from the origin, tiny edges, and pixel centres near the edge line.
TETSCAN_PROP(PixelRays, EdgeFunctionRoundingStaysWithinItsBound, 600) {
    const Camera cam = drawCamera();
    const PixelRays rays(cam);
    const double offset = *rc::gen::element(0.0, 1e3, 1e6, 1e9);
    const double size = *rc::gen::element(1.0, 1e-4, 1e-8);
    auto jitter = [&] { return *rc::gen::inRange(-1000, 1001) * 1e-3 * size; };
    const Vec3 shift{offset, -offset, offset};
    const Vec3 a = cam.eye() + cam.forward() * 5.0 + shift + Vec3{jitter(), jitter(), jitter()};
    const Vec3 b = a + Vec3{jitter(), jitter(), jitter()};
    const double px = *rc::gen::inRange(0, cam.width()) + 0.5, py = *rc::gen::inRange(0, cam.height()) + 0.5;
    const EdgeFunction e = rays.edge(a, b);
    const double value = (e.a + e.c * py) + e.b * px;
    const double bound = e.boundA + e.boundB * px + e.boundC * py;
    // The double value approximates E scaled to u, v (E = F + u R + v U), the reference's own definition.
    const Q exact = referenceEdge(cam, a, b, Q(px), Q(py));
    const Q error = Q(value) - exact;
    RC_ASSERT(error <= Q(bound) && -error <= Q(bound));
    // A decided sign is the exact sign.
    if (std::fabs(value) > bound) RC_ASSERT(sgn(exact) == (value > 0 ? 1 : -1));
}

// The exact plane depth (for crossings whose weights are ill-conditioned): the ray parameter where the exact
// pixel ray meets the triangle's plane, within a few roundings of the rational value, also for planes that
// nearly contain the ray (a third vertex moved off the ray's plane by a few ulps).
TETSCAN_PROP(PixelRays, PlaneDepthIsTheExactIntersectionRounded, 300) {
    const Camera cam = drawCamera();
    const PixelRays rays(cam);
    const double px = *rc::gen::inRange(0, cam.width()) + 0.5, py = *rc::gen::inRange(0, cam.height()) + 0.5;
    const Vec3 a = drawLatticePoint(), b = drawLatticePoint();
    Vec3 c = drawLatticePoint();
    if (*rc::gen::arbitrary<bool>()) {
        // Nearly containing the ray: c on the plane through a, b and the ray direction, then nudged.
        const Ray r = cam.rayAt(px, py);
        c = a + r.direction * double(*rc::gen::inRange(1, 5));
        // A few ulps; a zero coordinate moves by 2^-40 instead (its next double is subnormal, below the
        // predicates' range: render/frame_setup.cpp).
        auto nudge = [](double x, double by) { return x != 0 ? std::nextafter(x, x + by) : std::ldexp(by, -40); };
        c.x = nudge(c.x, 1), c.y = nudge(c.y, -1);
    }
    const auto [num, den] = referencePlaneQuotient(cam, a, b, c, px, py);
    const double t = rays.planeDepth(a, b, c, px, py);
    if (den == 0) {
        RC_ASSERT(!std::isfinite(t));
        return;
    }
    const double exact = CGAL::to_double(num / den);
    if (!std::isfinite(exact)) {
        RC_ASSERT(t == exact); // beyond the double range either way
        return;
    }
    // Numerator and denominator each within one rounding, the quotient one more: 3 ulps, 4 with margin.
    RC_ASSERT(std::fabs(t - exact) <= 4 * std::numeric_limits<double>::epsilon() * std::fabs(exact) + 1e-300);
    // The double version is within its own bound whenever it gives one.
    double bound = -1;
    const double inDouble = rays.planeDepthInDouble(a, b, c, px, py, bound);
    if (!std::isnan(inDouble)) RC_ASSERT(std::fabs(inDouble - exact) <= bound);
    RC_CLASSIFY(std::isnan(inDouble), "double version declined");
}

// The case the double version exists for: a small face far from the eye (its weights' edge functions cancel
// by the ratio of distance to size), seen at any angle including nearly edge-on: within its bound of the
// exact depth (CGAL rationals) whenever it answers, and it answers for a face that is not edge-on.
TETSCAN_PROP(PixelRays, PlaneDepthInDoubleIsWithinItsBoundOnSmallFarFaces, 400) {
    const Camera cam = drawCamera();
    const PixelRays rays(cam);
    const double px = *rc::gen::inRange(0, cam.width()) + 0.5, py = *rc::gen::inRange(0, cam.height()) + 0.5;
    const Ray r = cam.rayAt(px, py);
    // A face of size 2^-k around the pixel's ray at depth about 5.
    const double size = std::ldexp(1.0, -*rc::gen::inRange(4, 30));
    const Vec3 centre = r.origin + r.direction * (5 + *rc::gen::inRange(0, 8) / 8.0);
    auto corner = [&] {
        return centre + Vec3{*rc::gen::inRange(-8, 9) / 8.0, *rc::gen::inRange(-8, 9) / 8.0, *rc::gen::inRange(-8, 9) / 8.0} * size;
    };
    const Vec3 a = corner(), b = corner();
    Vec3 c = corner();
    if (*rc::gen::arbitrary<bool>()) c = a + r.direction * (size * *rc::gen::inRange(1, 4)) + Vec3{size * 1e-9, 0, 0};
    double bound = -1;
    const double t = rays.planeDepthInDouble(a, b, c, px, py, bound);
    if (std::isnan(t)) {
        RC_CLASSIFY(true, "declined");
        return;
    }
    const auto [num, den] = referencePlaneQuotient(cam, a, b, c, px, py);
    RC_ASSERT(den != 0);
    const Q exact = num / den;
    RC_ASSERT(CGAL::abs(Q(t) - exact) <= Q(bound));
    // Tight: a few hundred ulps of the depth unless the face is nearly edge-on.
    RC_CLASSIFY(bound <= 1e-13 * std::fabs(t), "bound within 1e-13 of the depth");
}

// Expansion arithmetic: sums of products of doubles with wide exponents, where double arithmetic loses
// everything, have the sign of the exact rational value.
TETSCAN_PROP(ExactExpansion, SignOfSumsOfProductsIsExact, 2000) {
    auto draw = [] {
        const double mantissa = *rc::gen::inRange(-(1 << 20), (1 << 20) + 1) / double(1 << 20);
        return std::ldexp(mantissa, *rc::gen::inRange(-60, 61));
    };
    const double a = draw(), b = draw(), c = draw(), d = draw(), e = draw(), f = draw();
    // a b - c d + e f, with c d sometimes equal to a b exactly (total cancellation).
    const bool cancel = *rc::gen::arbitrary<bool>();
    const double c2 = cancel ? a : c, d2 = cancel ? b : d;
    const Expansion<12> value = exactDiff(a, 0) * exactValue(b) - exactValue(c2) * exactDiff(d2, 0) +
                                scale(exactDiff(e, 0), f);
    const Q expected = Q(a) * Q(b) - Q(c2) * Q(d2) + Q(e) * Q(f);
    RC_ASSERT(sign(value) == sgn(expected));
    // Products of two-term expansions (differences of doubles) are exact too.
    const Expansion<8> product = exactDiff(a, c) * exactDiff(e, d);
    RC_ASSERT(sign(product - exactValue(0)) == sgn((Q(a) - Q(c)) * (Q(e) - Q(d))));
}

// A camera for the candidate-pixel properties below: from a narrow field of view (1e-4 degrees: the projection's
// rounding is largest relative to a pixel) to 170 degrees, both projections, images up to 13 x 10.
Camera drawCandidateCamera(double &distance) {
    const Vec3 dir = *rc::gen::element(Vec3{0, 0, -1}, Vec3{1, 1, 1}, Vec3{0.5, -0.25, 1}, Vec3{-0.3, 0.7, -0.2});
    const Vec3 target{*rc::gen::inRange(-4, 5) / 4.0, *rc::gen::inRange(-4, 5) / 4.0, *rc::gen::inRange(-4, 5) / 4.0};
    distance = *rc::gen::element(0.5, 6.0, 1e4);
    const Vec3 up = std::fabs(dir.x) == 0 && std::fabs(dir.y) == 0 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    const int w = *rc::gen::inRange(1, 14), h = *rc::gen::inRange(1, 11);
    const bool ortho = *rc::gen::arbitrary<bool>();
    const double fov = *rc::gen::element(1e-4, 1.0, 40.0, 170.0);
    const Vec3 eye = target - dir * distance;
    return Camera(ortho ? orthographicView(eye, target, up, distance * *rc::gen::element(1e-5, 0.5, 2.0))
                        : perspectiveView(eye, target, up, fov),
                  w, h);
}

// Every centre of the image the exact perturbed rule (from the rays' definition) says the face covers must be a
// candidate of setup() and covered by the ScreenTriangle; returns how many there are.
int checkCoveredCentresAreCandidates(const Camera &cam, const TriangleSetup &setup, const RenderTriangle &tri) {
    ScreenTriangle st;
    const bool setUp = setup.setup(tri, st);
    const int orientation = setup.rays().orientation(tri.p[0], tri.p[1], tri.p[2]);
    int covered = 0;
    for (int j = 0; j < cam.height(); ++j)
        for (int i = 0; i < cam.width(); ++i) {
            const double px = i + 0.5, py = j + 0.5;
            bool inside = orientation != 0;
            for (int k = 0; k < 3 && inside; ++k)
                inside = referencePerturbedSign(cam, tri.p[(k + 1) % 3], tri.p[(k + 2) % 3], px, py) == orientation;
            if (!inside) continue;
            ++covered;
            RC_ASSERT(setUp);
            RC_ASSERT(i >= st.colBegin && i < st.colEnd && j >= st.rowBegin && j < st.rowEnd);
            RC_ASSERT(st.covers(px, py));
        }
    return covered;
}

// The candidate pixels of a face wholly in front hold every pixel centre its exact rule covers, though they
// are widened only by the projection's rounding bound (TriangleSetup::projectVertex), not by a pixel.
// Vertices are put within rounding of pixel-centre rays (or of pixel edges and corners), where the computed
// projection lands a few ulps either side of the centre and the exact coverage is a coin flip.
TETSCAN_PROP(ScreenTriangleSetup, CandidatesHoldEveryExactlyCoveredCentre, 1000) {
    double distance;
    const Camera cam = drawCandidateCamera(distance);
    const TriangleSetup setup(cam, 2.0);
    // Each vertex: on the ray through a pixel centre, edge or corner (half-pixel lattice), at a depth
    // around the target's, rounded to double.
    RenderTriangle tri{};
    for (int k = 0; k < 3; ++k) {
        const double px = *rc::gen::inRange(-1, 2 * cam.width() + 2) / 2.0, py = *rc::gen::inRange(-1, 2 * cam.height() + 2) / 2.0;
        const Ray ray = cam.rayAt(px, py);
        const double t = distance * *rc::gen::element(0.999, 1.0, 1.25);
        tri.p[k] = ray.origin + ray.direction * t;
    }
    tri.tetAbove = 0;
    tri.tetBelow = kOutside;
    ScreenTriangle st;
    const bool setUp = setup.setup(tri, st);
    const int covered = checkCoveredCentresAreCandidates(cam, setup, tri);
    RC_CLASSIFY(covered > 0, "covers a centre");
    RC_CLASSIFY(setUp && covered == 0, "candidates but no centre covered");
}

// Faces of a pixel or two, whose few candidate centres TriangleSetup::bounds tests against the projection grown by
// its rounding bound (a face between centres covers none and is not set up): each vertex a pixel corner or centre
// moved by 0 or +-2^-k pixel (k from 1 to 52) in x and y, so that edges pass on, within rounding of, or clear of the
// centres; every centre the exact rule covers must still be a candidate, and faces between centres are dropped.
TETSCAN_PROP(ScreenTriangleSetup, SmallFacesBetweenCentresCoverNoneAndTheRestAreKept, 1000) {
    double distance;
    const Camera cam = drawCandidateCamera(distance);
    const TriangleSetup setup(cam, 2.0);
    const double cx = *rc::gen::inRange(0, 2 * cam.width() + 1) / 2.0, cy = *rc::gen::inRange(0, 2 * cam.height() + 1) / 2.0;
    auto nudge = [] {
        const int k = *rc::gen::inRange(0, 53);
        return k == 0 ? 0.0 : std::ldexp(*rc::gen::element(-1.0, 1.0), -k);
    };
    RenderTriangle tri{};
    for (int k = 0; k < 3; ++k) {
        const double px = cx + *rc::gen::inRange(-2, 3) / 2.0 + nudge(), py = cy + *rc::gen::inRange(-2, 3) / 2.0 + nudge();
        const Ray ray = cam.rayAt(px, py);
        tri.p[k] = ray.origin + ray.direction * (distance * *rc::gen::element(0.999, 1.0, 1.25));
    }
    tri.tetAbove = 0;
    tri.tetBelow = kOutside;
    ScreenTriangle st;
    const bool setUp = setup.setup(tri, st);
    const int covered = checkCoveredCentresAreCandidates(cam, setup, tri);
    RC_CLASSIFY(covered > 0, "covers a centre");
    RC_CLASSIFY(!setUp && covered == 0, "not set up, covers none");
    RC_CLASSIFY(setUp && covered == 0, "set up, covers none");
}

// Issue 7's defect class, at the level of one face: a face whose plane contains the eye is seen exactly
// edge-on and covers nothing, though its rounded projection is a sliver over a pixel centre.
TEST(ScreenTriangleSetup, FaceInAPlaneThroughTheEyeCoversNothing) {
    // Eye at (2, 2, 10) looking down -z; the face lies in the plane x = y, which contains the eye.
    const Camera cam(perspectiveView({2, 2, 10}, {2, 2, 2}, {0, 1, 0}, 40), 41, 41);
    const TriangleSetup setup(cam, 4.0);
    RenderTriangle tri{};
    tri.p[0] = {1, 1, 0};
    tri.p[1] = {1, 1, 1};
    tri.p[2] = {3, 3, 1};
    tri.tetAbove = 0;
    tri.tetBelow = kOutside;
    ScreenTriangle st;
    EXPECT_FALSE(setup.setup(tri, st));
    EXPECT_EQ(setup.rays().orientation(tri.p[0], tri.p[1], tri.p[2]), 0);
    // Moved off the plane by one ulp-sized step in x, it is a real (thin) face and covers the diagonal
    // pixels its projection crosses.
    tri.p[2].x = std::nextafter(3.0, 4.0);
    ASSERT_TRUE(setup.setup(tri, st));
    EXPECT_NE(st.orientation, 0);
}

// The centre ray of an odd-sized image is exactly the forward axis: a ray along a lattice edge through the
// eye stays on the edge, so the faces around the edge (their planes contain the eye) are all edge-on, and
// which side the ray takes is the perturbation's choice, the same for every face.
TEST(ScreenTriangleSetup, CentreRayOfAnOddImageIsTheForwardAxis) {
    const Camera cam(perspectiveView({-5, -5, -5}, {2, 2, 2}, {0, 1, 0}, 40), 41, 41);
    const PixelRays rays(cam);
    // The edge (0, 0, 0) - (1, 1, 1) lies on the centre ray's line: its edge function vanishes identically.
    EXPECT_EQ(rays.perturbedEdgeSign({0, 0, 0}, {1, 1, 1}, 20.5, 20.5), 0);
    EXPECT_EQ(rays.perturbedEdgeSign({0, 0, 0}, {1, 1, 1}, 3.5, 20.5), 0);
    // An edge from that line to (1, 0, 0): the centre ray passes through its first vertex exactly, so the
    // value is 0 and the perturbation decides, antisymmetrically.
    const int s = rays.perturbedEdgeSign({0, 0, 0}, {1, 0, 0}, 20.5, 20.5);
    EXPECT_NE(s, 0);
    EXPECT_EQ(rays.perturbedEdgeSign({1, 0, 0}, {0, 0, 0}, 20.5, 20.5), -s);
    EXPECT_EQ(referenceEdge(cam, {0, 0, 0}, {1, 0, 0}, Q(20.5), Q(20.5)), Q(0));
}

} // namespace
} // namespace tetscan

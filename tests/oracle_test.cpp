// The oracle against closed forms (STYLE.md "Tests"): the integrator alone, then whole images of meshes
// whose integral is known exactly, including rays through shared faces, edges and vertices; then the CLI.
#include "io/image_io.h"
#include "mesh/mesh_generators.h"
#include "oracle/oracle_integrator.h"
#include "oracle/oracle_renderer.h"
#include "oracle/tet_ray_clip.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

namespace tetscan {
namespace {

// The image stores floats: a value in [0, 1] is rounded by at most 2^-25 < 3e-8; the oracle's own
// error is below 1e-9 (docs/oracle.md), so 1e-7 is the SPEC's per-channel promise for stored pixels.
constexpr double kImageTolerance = 1e-7;
// For the long double results before storage: the integrator's bound (docs/oracle.md) is 1e-9 per ray
// with ample margin; analytic references here are evaluated in long double to ~1e-18.
constexpr double kRayTolerance = 1e-11;

TransferFunction constantTf(double r, double g, double b, double alpha, double unitDistance) {
    return TransferFunction({{0, r, g, b}}, {{0, alpha}}, unitDistance);
}

long double extinctionOf(double alpha, double unitDistance) {
    return -std::log1p(-(long double)std::min(alpha, kMaxOpacity)) / unitDistance;
}

// Brute-force reference: midpoint steps between the maps' control points, each step composited exactly
// with its midpoint colour and extinction. Second order on every smooth piece, so about n = 4e5 steps
// over these paths err by ~1e-11; the control points are honoured so that steps cost no first-order error.
void bruteForce(const TransferFunction &tf, double length, double s0, double s1, int n, long double out[4]) {
    std::vector<double> cuts{0.0, 1.0};
    for (double b : tf.breakpoints())
        if (s0 != s1 && (b - s0) / (s1 - s0) > 0 && (b - s0) / (s1 - s0) < 1) cuts.push_back((b - s0) / (s1 - s0));
    std::sort(cuts.begin(), cuts.end());
    long double rgb[3] = {0, 0, 0}, depth = 0;
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const int steps = std::max(1, int(n * (cuts[k + 1] - cuts[k])));
        const long double h = (long double)length * (cuts[k + 1] - cuts[k]) / steps;
        for (int m = 0; m < steps; ++m) {
            const double w = cuts[k] + (cuts[k + 1] - cuts[k]) * ((m + 0.5) / steps);
            const double s = s0 + (s1 - s0) * w;
            double c[3];
            tf.color(s, c);
            const long double tau = extinctionOf(tf.opacity(s), tf.unitDistance());
            const long double weight = std::exp(-depth) * -std::expm1(-tau * h);
            for (int i = 0; i < 3; ++i)
                rgb[i] += weight * c[i];
            depth += tau * h;
        }
    }
    for (int i = 0; i < 3; ++i)
        out[i] = rgb[i];
    out[3] = -std::expm1(-depth);
}

// ---------------------------------------------------------------------------------------------------
// Integrator

TEST(OracleQuadrature, GaussKronrodIsExactForDegree21AndConvergesOnSmoothFunctions) {
    uint64_t evals = 0;
    // G7 is exact to degree 13 and K15 to degree 22: for x^13 both agree to rounding, so no bisection.
    const long double p = integrateGaussKronrod([](long double x) { return std::pow(x, 13); }, 0, 1, 1e-17L, &evals);
    EXPECT_NEAR(double(p - 1.0L / 14), 0.0, 1e-18);
    EXPECT_EQ(evals, 15u) << "a degree-13 polynomial must be accepted without bisection";
    const long double q = integrateGaussKronrod([](long double x) { return std::pow(x, 21); }, 0, 1, 1e-17L);
    EXPECT_NEAR(double(q - 1.0L / 22), 0.0, 1e-18);
    const long double e = integrateGaussKronrod([](long double x) { return std::exp(-30 * x); }, 0, 1, 1e-15L);
    EXPECT_NEAR(double(e - (1 - std::exp(-30.0L)) / 30), 0.0, 1e-16);
}

TEST(OracleQuadrature, MeanNegativeLogMatchesClosedFormAndIsContinuousAtEqualEnds) {
    auto closed = [](long double a, long double b) { return 1 - (b * std::log(b) - a * std::log(a)) / (b - a); };
    EXPECT_NEAR(double(meanNegativeLog(0.2L, 0.9L) - closed(0.2L, 0.9L)), 0.0, 1e-18);
    EXPECT_NEAR(double(meanNegativeLog(1e-6L, 1.0L) - closed(1e-6L, 1.0L)), 0.0, 1e-18);
    // Near-equal ends (series branch) against the midpoint expansion -ln m + r^2 / 24 + r^4 / 320,
    // r = (b - a) / m, whose next term is O(r^6) ~ 1e-23 here.
    const long double a = 0.5L, b = 0.5L + 1e-4L, m = 0.5L * (a + b), r = (b - a) / m;
    EXPECT_NEAR(double(meanNegativeLog(a, b) - (-std::log(m) + r * r / 24 + r * r * r * r / 320)), 0.0, 1e-19);
    EXPECT_EQ(meanNegativeLog(0.3L, 0.3L), -std::log(0.3L));
    EXPECT_NEAR(double(meanNegativeLog(0.3L, 0.7L) - meanNegativeLog(0.7L, 0.3L)), 0.0, 1e-18);
}

// The integrator's inputs are the transfer function's double values, so closed forms written with those
// same doubles agree to a few 1e-17; a slope through a double-evaluated map adds ~1e-16 per unit of
// d tau / d alpha = 1 / ((1 - alpha) unitDistance).
constexpr double kClosedFormTolerance = 1e-16;

TEST(OracleIntegrator, HomogeneousSegmentIsColourTimesOneMinusExp) {
    const TransferFunction tf = constantTf(0.2, 0.5, 0.8, 0.3, 0.5);
    OracleIntegrator integrator(tf);
    OracleAccumulator acc;
    integrator.addSegment(1.7, 4.0, 4.0, acc);
    const long double a = -std::expm1(-extinctionOf(0.3, 0.5) * 1.7L);
    EXPECT_NEAR(double(acc.alpha() - a), 0.0, kClosedFormTolerance);
    EXPECT_NEAR(double(acc.rgb[0] - 0.2L * a), 0.0, kClosedFormTolerance);
    EXPECT_NEAR(double(acc.rgb[1] - 0.5L * a), 0.0, kClosedFormTolerance);
    EXPECT_NEAR(double(acc.rgb[2] - 0.8L * a), 0.0, kClosedFormTolerance);
}

TEST(OracleIntegrator, LinearColourUnderConstantOpacityMatchesClosedForm) {
    // c(s) = s on [0, 1], s = 1 - t along a unit path: C = integral (1 - t) tau e^{-tau t} dt
    //   = (1 - e^{-tau}) - ((1 - e^{-tau}) / tau - e^{-tau}).
    const TransferFunction tf({{0, 0, 0, 0}, {1, 1, 1, 1}}, {{0, 0.6}, {1, 0.6}}, 0.8);
    OracleIntegrator integrator(tf);
    OracleAccumulator acc;
    integrator.addSegment(1.0, 1.0, 0.0, acc);
    const long double tau = extinctionOf(0.6, 0.8), e = std::exp(-tau);
    const long double expected = (1 - e) - ((1 - e) / tau - e);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(double(acc.rgb[c] - expected), 0.0, kClosedFormTolerance);
    EXPECT_NEAR(double(acc.alpha() - (1 - e)), 0.0, kClosedFormTolerance);
}

TEST(OracleIntegrator, LinearOpacityMatchesClosedFormOpticalDepth) {
    // alpha(s) = 0.8 s, s from 0 to 1 over length 2, unit distance 0.5:
    // depth = 2 / 0.5 * integral_0^1 -ln(1 - 0.8 s) ds = 4 (0.2 ln 0.2 + 0.8) / 0.8.
    const TransferFunction tf({{0, 1, 1, 1}}, {{0, 0}, {1, 0.8}}, 0.5);
    OracleIntegrator integrator(tf);
    OracleAccumulator acc;
    integrator.addSegment(2.0, 0.0, 1.0, acc);
    const long double depth = 4 * (0.2L * std::log(0.2L) + 0.8L) / 0.8L;
    EXPECT_NEAR(double(acc.opticalDepth - depth), 0.0, 20 * kClosedFormTolerance) << "slope up to 10 over length 2";
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(double(acc.rgb[c] - acc.alpha()), 0.0, 1e-17) << "white emission";
}

TEST(OracleIntegrator, PiecewiseMapsWithStepsMatchBruteForceInBothDirections) {
    // Colour and opacity with interior control points and a step in opacity at s = 0.6 (two points with
    // equal s). The clamp at full opacity has its own closed-form test below.
    const TransferFunction tf({{0, 0.1, 0.9, 0.2}, {0.35, 0.8, 0.3, 0.5}, {1, 0.2, 0.1, 1.0}},
                              {{0, 0.05}, {0.6, 0.4}, {0.6, 0.1}, {0.9, 0.95}, {1, 0.95}}, 0.7);
    OracleIntegrator integrator(tf);
    for (const auto &[s0, s1] : {std::pair<double, double>{-0.2, 1.1}, {1.1, -0.2}, {0.3, 0.65}}) {
        OracleAccumulator acc;
        integrator.addSegment(1.3, s0, s1, acc);
        long double ref[4];
        bruteForce(tf, 1.3, s0, s1, 400000, ref);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(double(acc.rgb[c] - ref[c]), 0.0, 1e-9) << s0 << " -> " << s1;
        EXPECT_NEAR(double(acc.alpha() - ref[3]), 0.0, 1e-9) << s0 << " -> " << s1;
    }
}

TEST(OracleIntegrator, FullOpacityIsClampedAndZeroOpacityAddsExactlyNothing) {
    const TransferFunction opaque = constantTf(1, 1, 1, 1.0, 1.0);
    OracleAccumulator acc;
    OracleIntegrator(opaque).addSegment(0.5, 0, 0, acc);
    EXPECT_NEAR(double(acc.opticalDepth - 0.5L * extinctionOf(1.0, 1.0)), 0.0, kClosedFormTolerance);
    // kMaxOpacity = 1 - 1e-6 is rounded to double, so 1 - kMaxOpacity is 1e-6 only to ~1e-10 relative.
    EXPECT_NEAR(double(acc.opticalDepth), 0.5 * -std::log(1e-6), 1e-9);

    // alpha = 0.5 + 0.5 s over s in [0, 1] reaches the clamp at s* = 1 - 2e-6; with w = 1 - s:
    // depth = integral_{2e-6}^{1} -ln(w / 2) dw + 2e-6 (-ln 1e-6) = (1 + ln 2) + 2e-6 ln(1e-6) - 2e-6 - 2e-6 ln(1e-6).
    const TransferFunction ramp({{0, 1, 1, 1}}, {{0, 0.5}, {1, 1.0}}, 1.0);
    OracleAccumulator clamped;
    OracleIntegrator(ramp).addSegment(1.0, 0, 1, clamped);
    const long double w = 2e-6L;
    const long double depth = (1 + std::log(2.0L)) + (w * std::log(w / 2) - w) - w * std::log(1e-6L);
    EXPECT_NEAR(double(clamped.opticalDepth - depth), 0.0, 1e-15);

    const TransferFunction clear({{0, 1, 0, 0}, {1, 0, 1, 1}}, {{0, 0.0}, {1, 0.0}}, 1.0);
    OracleAccumulator none;
    OracleIntegrator(clear).addSegment(10.0, 0, 1, none);
    EXPECT_EQ(none.opticalDepth, 0.0L);
    for (long double c : none.rgb)
        EXPECT_EQ(c, 0.0L);
}

// ---------------------------------------------------------------------------------------------------
// Geometry and whole images

TetMesh withConstantField(TetMesh mesh, double value) {
    mesh.pointFields.clear();
    addPointField(mesh, "scalar", constantFunction(value));
    return mesh;
}

// An orthographic camera looking down -z whose 16 x 16 pixel centres land exactly on x, y = (k - 3) / 8,
// k = 0..15 (all binary fractions, so rays lie exactly on the grid's edges and face planes).
// Derivation: u = (2i + 1) / 16 - 1 and x = 0.5625 + u with half width 1.
Camera gridAlignedOrthoCamera() {
    ViewSpec v;
    v.eye = {0.5625, 0.5625, 5};
    v.target = {0.5625, 0.5625, 0};
    v.up = {0, 1, 0};
    v.projection = Projection::Orthographic;
    v.orthoHeight = 2.0;
    return Camera(v, 16, 16);
}

TEST(OracleClip, SingleTetFaceOnEveryPixelHasTheAnalyticChord) {
    // The unit corner tet seen along -z: the chord at (x, y) has length 1 - x - y. The half-open rule
    // (tet_ray_clip.h) keeps rays in the planes x = 0 and y = 0 and drops those on the slanted face.
    const TetMesh mesh = withConstantField(singleTetrahedron(), 1.0);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(0.3, 0.6, 0.9, 0.4, 0.25);
    const Camera camera = gridAlignedOrthoCamera();
    OracleRenderer renderer(mesh, scalar, tf, camera);
    const Image image = renderer.render();
    const long double tau = extinctionOf(0.4, 0.25);
    int covered = 0;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            const Ray ray = camera.pixelRay(i, j);
            const double x = ray.origin.x, y = ray.origin.y;
            const double chord = (x >= 0 && y >= 0 && x + y < 1) ? 1 - x - y : 0;
            const long double a = -std::expm1(-tau * chord);
            const float *px = image.pixel(i, j);
            EXPECT_NEAR(px[3], double(a), kImageTolerance) << i << "," << j;
            EXPECT_NEAR(px[0], double(0.3L * a), kImageTolerance) << i << "," << j;
            EXPECT_NEAR(px[2], double(0.9L * a), kImageTolerance) << i << "," << j;
            const OraclePixel p = renderer.tracePixel(i, j);
            EXPECT_NEAR(p.rgba[3], double(a), kRayTolerance) << i << "," << j;
            covered += chord > 0;
        }
    EXPECT_EQ(covered, 36) << "pixels (x, y) = (a/8, b/8) with a, b >= 0, a + b < 8";
}

TEST(OracleClip, PerspectiveCentreRayThroughTetHasAnalyticChord) {
    // Eye above (0.2, 0.1): the centre pixel of an odd-sized image looks exactly along -z (u = v = 0),
    // so the chord is 1 - 0.2 - 0.1 = 0.7; the field is linear (s = z) through a linear colour map.
    const TetMesh mesh = singleTetrahedron({Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}, {0, 0, 0, 1});
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf({{0, 0, 0, 0}, {1, 1, 0.5, 0.25}}, {{0, 0.5}, {1, 0.5}}, 0.5);
    ViewSpec v;
    v.eye = {0.2, 0.1, 3};
    v.target = {0.2, 0.1, 0};
    v.fovYDeg = 40;
    const Camera camera(v, 9, 9);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    const OraclePixel p = renderer.tracePixel(4, 4);
    ASSERT_EQ(p.segments.size(), 1u);
    EXPECT_NEAR(p.segments[0].tEnter, 3 - 0.7, 1e-15);
    EXPECT_NEAR(p.segments[0].tExit, 3.0, 1e-15);
    EXPECT_NEAR(p.segments[0].sEnter, 0.7, 1e-15);
    EXPECT_NEAR(p.segments[0].sExit, 0.0, 1e-15);
    // s = 0.7 - t along the chord (t from the entry): red = integral_0^L (0.7 - t) tau e^{-tau t} dt.
    const long double tau = extinctionOf(0.5, 0.5), L = 0.7L, e = std::exp(-tau * L);
    const long double red = 0.7L * (1 - e) - ((1 - e) / tau - L * e);
    EXPECT_NEAR(p.rgba[0], double(red), kRayTolerance);
    EXPECT_NEAR(p.rgba[1], double(0.5L * red), kRayTolerance);
    EXPECT_NEAR(p.rgba[3], double(1 - e), kRayTolerance);
}

// The box [0,1]^3 as a 2 x 2 x 2 grid of 5- or 6-split cubes (optionally renumbered): rays at x, y in
// multiples of 1/8 run along interior face planes (x = 1/2), interior edges (x = y = 1/2), face diagonals
// and through vertices. Every covered pixel must have exactly the slab value, pixels outside exactly 0.
void expectSlabImage(const TetMesh &grid) {
    const TetMesh mesh = withConstantField(grid, 2.0);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(0.9, 0.4, 0.1, 0.35, 0.4);
    const Camera camera = gridAlignedOrthoCamera();
    OracleRenderer renderer(mesh, scalar, tf, camera);
    OracleStats stats;
    const Image image = renderer.render({}, &stats);
    EXPECT_EQ(stats.tetsWithoutMarginGuarantee, 0u);
    const long double a = -std::expm1(-extinctionOf(0.35, 0.4));
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            const Ray ray = camera.pixelRay(i, j);
            // Half-open coverage [0, 1) x [0, 1): the rule of the shift by eps (1, eps, eps^2).
            const bool inside = ray.origin.x >= 0 && ray.origin.x < 1 && ray.origin.y >= 0 && ray.origin.y < 1;
            const OraclePixel p = renderer.tracePixel(i, j);
            double chord = 0;
            for (const OracleSegment &s : p.segments)
                chord += s.tExit - s.tEnter;
            EXPECT_EQ(chord, inside ? 1.0 : 0.0) << "pixel " << i << "," << j << " at " << ray.origin.x << ","
                                                 << ray.origin.y << ": chords must tile the path exactly";
            for (size_t k = 1; k < p.segments.size(); ++k)
                EXPECT_EQ(p.segments[k].tEnter, p.segments[k - 1].tExit) << "gap or overlap at " << i << "," << j;
            const float *px = image.pixel(i, j);
            EXPECT_NEAR(px[3], inside ? double(a) : 0.0, kImageTolerance) << i << "," << j;
            EXPECT_NEAR(px[0], inside ? double(0.9L * a) : 0.0, kImageTolerance) << i << "," << j;
            EXPECT_NEAR(p.rgba[3], inside ? double(a) : 0.0, kRayTolerance) << i << "," << j;
        }
}

TEST(OracleSlab, SixSplitCubesEveryCoveredPixelIncludingEdgesAndVerticesHasTheSlabValue) {
    expectSlabImage(cubeGrid(2, 2, 2, {0, 0, 0}, {0.5, 0.5, 0.5}, CubeSplit::Six));
}

TEST(OracleSlab, FiveSplitCubesEveryCoveredPixelIncludingEdgesAndVerticesHasTheSlabValue) {
    expectSlabImage(cubeGrid(2, 2, 2, {0, 0, 0}, {0.5, 0.5, 0.5}, CubeSplit::Five));
}

TEST(OracleSlab, RenumberedMeshGivesTheSameExactCoverage) {
    expectSlabImage(permuted(cubeGrid(2, 2, 2, {0, 0, 0}, {0.5, 0.5, 0.5}, CubeSplit::Six), 12345));
}

// Ray-box chord for the oblique test, by the textbook slab method.
double boxChord(const Ray &ray, Vec3 lo, Vec3 hi) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (ray.direction[a] == 0) {
            if (ray.origin[a] < lo[a] || ray.origin[a] > hi[a]) return 0;
            continue;
        }
        double ta = (lo[a] - ray.origin[a]) / ray.direction[a], tb = (hi[a] - ray.origin[a]) / ray.direction[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0 ? (t1 - t0) * length(ray.direction) : 0;
}

TEST(OracleSlab, ObliquePerspectiveThroughJitteredGridMatchesTheBoxChordEverywhere) {
    // Interior vertices jittered (boundary kept): faces in general position, seen obliquely in perspective.
    const TetMesh mesh = withConstantField(jitteredGrid(4, 4, 4, 0.03, 7, {-1, -1, -1}, {0.5, 0.5, 0.5}), 1.0);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(1, 1, 1, 0.2, 1.0);
    ViewSpec v;
    v.eye = {2.6, 1.9, 3.1};
    v.target = {0.05, -0.1, 0.02};
    v.up = {0, 1, 0};
    v.fovYDeg = 45;
    const Camera camera(v, 40, 32);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    OracleStats stats;
    const Image image = renderer.render({}, &stats);
    const long double tau = extinctionOf(0.2, 1.0);
    for (int j = 0; j < camera.height(); ++j)
        for (int i = 0; i < camera.width(); ++i) {
            const double chord = boxChord(camera.pixelRay(i, j), {-1, -1, -1}, {1, 1, 1});
            EXPECT_NEAR(image.pixel(i, j)[3], double(-std::expm1(-tau * chord)), kImageTolerance) << i << "," << j;
        }
    // Shared faces give bit-identical crossings; overlaps can only come from edges and vertices, at rounding level.
    EXPECT_LT(stats.maxOverlap, 1e-14);
}

TEST(OracleSlab, EyeInsideTheMeshCountsOnlyWhatIsInFront) {
    const TetMesh mesh = withConstantField(cubeGrid(2, 2, 2, {0, 0, 0}, {0.5, 0.5, 0.5}, CubeSplit::Five), 1.0);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(0.5, 0.5, 0.5, 0.6, 0.3);
    ViewSpec v;
    v.eye = {0.3, 0.4, 0.45};
    v.target = {1.0, 0.4, 0.45};
    v.up = {0, 0, 1};
    v.fovYDeg = 60;
    const Camera camera(v, 9, 9);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    const OraclePixel p = renderer.tracePixel(4, 4); // along +x from the eye: 0.7 of mesh in front
    const long double a = -std::expm1(-extinctionOf(0.6, 0.3) * 0.7L);
    EXPECT_NEAR(p.rgba[3], double(a), kRayTolerance);
    EXPECT_NEAR(p.rgba[0], double(0.5L * a), kRayTolerance);
    ASSERT_FALSE(p.segments.empty());
    EXPECT_EQ(p.segments.front().tEnter, 0.0) << "the first chord starts at the eye";
}

TEST(OracleSlab, GapOfANonConvexMeshContributesNothing) {
    // Two unit corner tets stacked along z with a gap of 1 between them; the ray (0.1, 0.2) crosses
    // chords of 0.7 in each: the result is that of one chord of 1.4.
    TetMesh mesh = singleTetrahedron();
    const TetMesh upper = translated(singleTetrahedron(), {0, 0, 2});
    const Index base = Index(mesh.vertexCount());
    for (size_t k = 0; k < upper.vertexCount(); ++k)
        mesh.addVertex(upper.position(Index(k)));
    for (auto t : upper.tets)
        mesh.tets.push_back({t[0] + base, t[1] + base, t[2] + base, t[3] + base});
    mesh = withConstantField(mesh, 0.0);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(0.25, 0.5, 1.0, 0.45, 0.6);
    ViewSpec v;
    v.eye = {0.1, 0.2, 6};
    v.target = {0.1, 0.2, 0};
    v.projection = Projection::Orthographic;
    v.orthoHeight = 1;
    const Camera camera(v, 1, 1);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    const OraclePixel p = renderer.tracePixel(0, 0);
    ASSERT_EQ(p.segments.size(), 2u);
    const long double a = -std::expm1(-extinctionOf(0.45, 0.6) * 1.4L);
    EXPECT_NEAR(p.rgba[3], double(a), kRayTolerance);
    EXPECT_NEAR(p.rgba[2], double(a), kRayTolerance);
}

TEST(OracleImage, OpacityZeroGivesExactlyTheEmptyBackground) {
    const TetMesh mesh = cubeGrid(3, 3, 3, {-1, -1, -1}, {0.7, 0.7, 0.7});
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf({{scalar.lo, 1, 0, 0}, {scalar.hi, 0, 1, 1}}, {{scalar.lo, 0}, {scalar.hi, 0}}, 0.1);
    const Camera camera(autoFrameView(mesh.bounds(), 30, 20, 1, 24, 24), 24, 24);
    const Image image = OracleRenderer(mesh, scalar, tf, camera).render();
    for (float v : image.rgba)
        ASSERT_EQ(v, 0.0f);
}

TEST(OracleImage, EmptyMeshGivesTheEmptyBackground) {
    const TetMesh mesh;
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(1, 1, 1, 1, 1);
    const Image image = OracleRenderer(mesh, scalar, tf, Camera(ViewSpec{}, 5, 3)).render();
    ASSERT_EQ(image.rgba.size(), 5u * 3u * 4u);
    for (float v : image.rgba)
        ASSERT_EQ(v, 0.0f);
}

TEST(OracleImage, LinearFieldImageIsIndependentOfThreadCountAndMatchesBruteForce) {
    // s = x + 2y + 3z (exact under barycentric interpolation) through piecewise-linear maps.
    const TetMesh mesh = cubeGrid(3, 3, 3, {-1, -1, -1}, {0.7, 0.7, 0.7});
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf({{scalar.lo, 0.1, 0.2, 0.9}, {0.0, 0.9, 0.9, 0.9}, {scalar.hi, 0.8, 0.1, 0.1}},
                              {{scalar.lo, 0.0}, {0.5, 0.3}, {scalar.hi, 0.9}}, 0.5);
    ViewSpec v;
    v.eye = {0.3, -0.2, 4};
    v.target = {0.3, -0.2, 0};
    v.projection = Projection::Orthographic;
    v.orthoHeight = 2.6;
    const Camera camera(v, 20, 20);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    OracleOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const Image a = renderer.render(one), b = renderer.render(two);
    ASSERT_EQ(a.rgba, b.rgba);
    // Along -z the scalar is linear in t: s(z) = x + 2y + 3z with z from 1.1 down to -1.
    for (int j = 0; j < 20; j += 3)
        for (int i = 0; i < 20; i += 3) {
            const Ray ray = camera.pixelRay(i, j);
            const double x = ray.origin.x, y = ray.origin.y;
            if (!(x > -1 && x < 1.1 && y > -1 && y < 1.1)) continue;
            long double ref[4];
            bruteForce(tf, 2.1, x + 2 * y + 3 * 1.1, x + 2 * y - 3, 200000, ref);
            for (int c = 0; c < 4; ++c)
                EXPECT_NEAR(a.pixel(i, j)[c], double(ref[c]), kImageTolerance) << i << "," << j;
        }
}

TEST(OracleImage, CellDataIsConstantPerTetrahedron) {
    // Two cubes side by side along z with cell values 0 and 1; opacity picks only value 1.
    TetMesh mesh = cubeGrid(1, 1, 2, {0, 0, 0}, {1, 1, 0.5}, CubeSplit::Six);
    Field cells;
    cells.name = "part";
    cells.association = FieldAssociation::Cell;
    for (size_t t = 0; t < mesh.tetCount(); ++t)
        cells.values.push_back(t < 6 ? 0.0 : 1.0);
    mesh.cellFields.push_back(cells);
    const ScalarBinding scalar = bindScalar(mesh, "part");
    const TransferFunction tf({{0, 1, 1, 1}}, {{0, 0.0}, {0.5, 0.0}, {0.5, 0.5}, {1, 0.5}}, 1.0);
    ViewSpec v;
    v.eye = {0.3, 0.6, 3};
    v.target = {0.3, 0.6, 0};
    v.projection = Projection::Orthographic;
    v.orthoHeight = 1e-3;
    // The renderer keeps a reference to its camera (which must outlive it: a temporary here was a stack use after
    // scope, found by AddressSanitizer).
    const Camera camera(v, 1, 1);
    OracleRenderer renderer(mesh, scalar, tf, camera);
    const long double a = -std::expm1(-extinctionOf(0.5, 1.0) * 0.5L);
    EXPECT_NEAR(renderer.tracePixel(0, 0).rgba[3], double(a), kRayTolerance);
}

TEST(OracleRenderer, RejectsInvertedTetrahedraAndMismatchedScalars) {
    TetMesh mesh = singleTetrahedron();
    std::swap(mesh.tets[0][1], mesh.tets[0][2]);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const TransferFunction tf = constantTf(1, 1, 1, 0.5, 1);
    const Camera camera(ViewSpec{}, 4, 4);
    try {
        OracleRenderer renderer(mesh, scalar, tf, camera);
        FAIL() << "an inverted tetrahedron must be refused";
    } catch (const std::invalid_argument &e) {
        EXPECT_NE(std::string(e.what()).find("tetrahedron 0 is inverted"), std::string::npos) << e.what();
    }
    const TetMesh good = singleTetrahedron();
    ScalarBinding shortScalar = bindScalar(good, "");
    shortScalar.values.pop_back();
    try {
        OracleRenderer renderer(good, shortScalar, tf, camera);
        FAIL() << "a scalar of the wrong size must be refused";
    } catch (const std::invalid_argument &e) {
        EXPECT_NE(std::string(e.what()).find("has 3 values, the mesh needs 4"), std::string::npos) << e.what();
    }
}

// ---------------------------------------------------------------------------------------------------
// Command line

TEST(OracleCli, WritesTheReferenceExrOfASmallMesh) {
    const std::string out = test::tempDir() + "/tet.exr";
    const std::string view = test::writeTempFile(
        "view.json",
        R"({"eye":[0.25,0.25,4],"target":[0.25,0.25,0],"up":[0,1,0],"projection":"orthographic","height":1.5})");
    const std::string tf = test::writeTempFile(
        "tf.json",
        R"({"RGBPoints":[0,1,0.5,0.25, 3,1,0.5,0.25],"Points":[0,0.4,0.5,0, 3,0.4,0.5,0],"unit_distance":0.5})");
    const test::CommandResult r = test::runTetscan("oracle '" + test::testData("oracle/unit_tet.vtk") + "' --view '" +
                                                   view + "' --tf '" + tf + "' --size 15x15 -o '" + out + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_TRUE(std::filesystem::exists(out));
    const Image image = readImage(out);
    ASSERT_EQ(image.width, 15);
    ASSERT_EQ(image.height, 15);
    // The centre pixel looks along -z at (0.25, 0.25): chord 0.5 through the unit corner tetrahedron.
    const long double a = -std::expm1(-extinctionOf(0.4, 0.5) * 0.5L);
    EXPECT_NEAR(image.pixel(7, 7)[3], double(a), kImageTolerance);
    EXPECT_NEAR(image.pixel(7, 7)[1], double(0.5L * a), kImageTolerance);
    EXPECT_EQ(image.pixel(0, 0)[3], 0.0f);
}

TEST(OracleCli, RefusesAnInvalidMeshWithExitOneNamingTheProblem) {
    const std::string out = test::tempDir() + "/bad.exr";
    const std::string mesh = test::testData("oracle/overlapping_tets.vtk");
    const test::CommandResult r = test::runTetscan("oracle '" + mesh + "' --size 8x8 -o '" + out + "'");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find(mesh + ": invalid mesh"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("overlap"), std::string::npos) << "the problem must be named: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(OracleCli, RefusesANonExrOutputWithExitTwo) {
    const test::CommandResult r =
        test::runTetscan("oracle '" + test::testData("oracle/unit_tet.vtk") + "' -o '" + test::tempDir() + "/x.png'");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("writes float EXR only"), std::string::npos) << r.err;
}

TEST(OracleCli, BluntFinAtLowResolutionCoversTheFin) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const std::string out = test::tempDir() + "/fin.exr";
    const test::CommandResult r = test::runTetscan("oracle '" + test::sharedData("bluntfin/bluntfin_tets.vtk") +
                                                   "' --size 24x24 --quiet -o '" + out + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Image image = readImage(out);
    int covered = 0;
    for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) {
            const float *px = image.pixel(i, j);
            for (int c = 0; c < 3; ++c)
                EXPECT_LE(px[c], px[3] + 1e-6f) << "premultiplied colour exceeds alpha";
            covered += px[3] > 0;
        }
    EXPECT_GT(covered, 24 * 24 / 10) << "the auto-framed fin must cover part of the image";
}

} // namespace
} // namespace tetscan

// The render check's exact ray (fuzz/fuzz_exact_ray.h, docs/fuzzing.md "The exact ray"): chords traced in
// rational arithmetic, ties flagged and perturbed as production perturbs them, and on the findings that needed
// it, production equal to the exact path where the oracle's double clip, or its shifted rays, are not.
#include "fuzz/fuzz_exact_ray.h"
#include "fuzz/fuzz_render_check.h"
#include "mesh/validation/mesh_repair.h"
#include "test_support.h"

#include <gtest/gtest.h>

namespace tetscan {
namespace {

// The corner tet (0,0,0), (1,0,0), (0,1,0), (0,0,1) with the point field s = x + 2 y + 4 z, seen
// orthographically straight down -z from `eye` in a 1x1 image: the pixel's ray starts at the eye itself.
Scene cornerTetScene(Vec3 eye) {
    Scene scene;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) scene.mesh.addVertex(p);
    scene.mesh.tets.push_back({0, 1, 2, 3});
    Field field;
    field.name = "s";
    field.values = {0, 1, 2, 4};
    scene.mesh.pointFields.push_back(field);
    scene.scalar = bindScalar(scene.mesh, "");
    scene.camera.emplace(orthographicView(eye, {eye.x, eye.y, 0}, {0, 1, 0}, 1.0), 1, 1);
    scene.tf.emplace(std::vector<ColorPoint>{{0, 0.1, 0.5, 0.9}, {4, 0.9, 0.2, 0.1}},
                     std::vector<OpacityPoint>{{0, 0.2}, {4, 0.7}}, 0.5);
    return scene;
}

TEST(FuzzExactRay, ChordOfOneTetIsItsExactEntryAndExit) {
    const Scene scene = cornerTetScene({0.25, 0.25, 5});
    const FuzzExactPath path = fuzzExactPath(scene, 0, 0);
    EXPECT_FALSE(path.tie);
    ASSERT_EQ(path.chords.size(), 1u);
    // In through x + y + z = 1 at z = 1/2 (t = 4.5), out through z = 0 (t = 5).
    EXPECT_EQ(path.chords[0].tEnter, 4.5);
    EXPECT_EQ(path.chords[0].tExit, 5.0);
    EXPECT_EQ(path.chords[0].sEnter, 0.25 + 0.5 + 2.0);
    EXPECT_EQ(path.chords[0].sExit, 0.75);
    OracleAccumulator acc;
    OracleIntegrator(*scene.tf).addSegment(0.5, 2.75, 0.75, acc);
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(path.rgba[size_t(ch)], double(float(double(acc.rgb[ch])))) << ch;
    EXPECT_EQ(path.rgba[3], double(float(double(acc.alpha()))));
    // A ray that misses the tet: no chord, no tie, nothing integrated.
    const FuzzExactPath miss = fuzzExactPath(cornerTetScene({0.75, 0.75, 5}), 0, 0);
    EXPECT_FALSE(miss.tie);
    EXPECT_TRUE(miss.chords.empty());
    EXPECT_EQ(miss.rgba, (std::array<double, 4>{0, 0, 0, 0}));
}

TEST(FuzzExactRay, RaysInAFacePlaneOrThroughAnEdgeAreTies) {
    // In the plane x = 0 of a face.
    EXPECT_TRUE(fuzzExactPath(cornerTetScene({0, 0.25, 5}), 0, 0).tie);
    // Along the edge x = y = 0.
    EXPECT_TRUE(fuzzExactPath(cornerTetScene({0, 0, 5}), 0, 0).tie);
    // In through the edge x = y = 0 at z = 1/2, seen along (1, 1, 0): the entry zeroes two weights.
    Scene side = cornerTetScene({0, 0, 5});
    side.camera.emplace(orthographicView({-2, -2, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 1.0), 1, 1);
    const FuzzExactPath throughEdge = fuzzExactPath(side, 0, 0);
    EXPECT_EQ(throughEdge.chords.size(), 1u);
    EXPECT_TRUE(throughEdge.tie);
    // Beside that edge, in through the face y = 0: no tie.
    side.camera.emplace(orthographicView({-1.9, -2, 0.5}, {0.1, 0, 0.5}, {0, 0, 1}, 1.0), 1, 1);
    EXPECT_EQ(fuzzExactPath(side, 0, 0).chords.size(), 1u);
    EXPECT_FALSE(fuzzExactPath(side, 0, 0).tie);
}

// The perturbation's second term: two tets (cell values 1 and 2) share a face in the plane y = 0, and an orthographic
// ray straight down -z runs in that plane. Moving the pixel point by e to the right keeps it there; the e^2 term
// moves it down the image (py + e^2), to y < 0, into the lower tet. The exact path takes that tet, and production
// agrees.
TEST(FuzzExactRay, TheSecondOrderPerturbationDecidesARayInAPlaneThroughTheImagesXAxis) {
    Scene scene;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 0, 1}, Vec3{0, 1, 0}, Vec3{0, -1, 0}}) scene.mesh.addVertex(p);
    scene.mesh.tets.push_back({0, 1, 2, 3}); // y >= 0
    scene.mesh.tets.push_back({0, 2, 1, 4}); // y <= 0
    Field field;
    field.name = "c";
    field.association = FieldAssociation::Cell;
    field.values = {1, 2};
    scene.mesh.cellFields.push_back(field);
    repairForRendering(scene.mesh);
    scene.scalar = bindScalar(scene.mesh, "");
    scene.camera.emplace(orthographicView({0.25, 0, 5}, {0.25, 0, 0}, {0, 1, 0}, 1.0), 1, 1);
    scene.tf.emplace(std::vector<ColorPoint>{{1, 0.9, 0.1, 0.1}, {2, 0.1, 0.1, 0.9}},
                     std::vector<OpacityPoint>{{1, 0.5}, {2, 0.5}}, 0.5);
    const FuzzExactPath exact = fuzzExactPath(scene, 0, 0);
    EXPECT_TRUE(exact.tie);
    ASSERT_EQ(exact.chords.size(), 1u);
    EXPECT_EQ(exact.chords[0].sEnter, 2.0); // the lower tet's cell value
    const FrameSetup frame = setUpFrame(scene);
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator("accurate", *scene.tf);
    ScanlineRenderer renderer(*scene.camera, *integrator, true, frame.sceneRadius);
    Image production(1, 1);
    renderer.render(frame.triangles, {0, 0, 1, 1}, production);
    std::array<double, 4> p;
    for (int ch = 0; ch < 4; ++ch) p[size_t(ch)] = production.pixel(0, 0)[ch];
    EXPECT_GT(p[3], 0.1);
    EXPECT_LE(fuzzExactPathDifference(exact, p), 1e-6);
}

// A render regression's decoded case and production's value at pixel (i, j).
struct RegressionPixel {
    FuzzRenderCase c;
    std::array<double, 4> production;
};
RegressionPixel productionPixel(const std::string &regression, int i, int j) {
    RegressionPixel r{decodeFuzzRenderCase(test::readFile(std::string(TETSCAN_SOURCE_DIR) + "/fuzz/regressions/render/" +
                                                          regression)),
                      {}};
    const Scene &scene = r.c.scene;
    const FrameSetup frame = setUpFrame(scene);
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator("accurate", *scene.tf);
    ScanlineRenderer renderer(*scene.camera, *integrator, r.c.cellField, frame.sceneRadius);
    Image production(scene.camera->width(), scene.camera->height());
    renderer.render(frame.triangles, {0, 0, production.width, production.height}, production);
    for (int ch = 0; ch < 4; ++ch) r.production[size_t(ch)] = production.pixel(i, j)[ch];
    return r;
}

// The finding of 22 December 2026 (docs/fuzzing.md): a perspective ray along the main diagonal of a
// jittered six-split grid with cell data crosses a face it is nearly parallel to in the middle of its chord.
// The oracle's double clip keeps it in one tet; the exact path switches, and production is that path.
TEST(FuzzExactRay, ProductionIsTheExactPathWhereTheOraclesDoubleClipIsNot) {
    const RegressionPixel r =
        productionPixel("perspective-main-diagonal-ray-crossing-a-nearly-parallel-face-mid-chord-cell-data", 3, 3);
    const Scene &scene = r.c.scene;
    const std::array<double, 4> &p = r.production;

    const FuzzExactPath exact = fuzzExactPath(scene, 3, 3);
    ASSERT_FALSE(exact.tie);
    const OracleRenderer oracle(scene.mesh, scene.scalar, *scene.tf, *scene.camera);
    const OraclePixel traced = oracle.traceRay(scene.camera->rayAt(3.5, 3.5));
    ASSERT_GE(exact.chords.size(), 2u);
    ASSERT_FALSE(traced.segments.empty());
    // Both enter the same tet at the same depth; the exact path leaves it well before the oracle's does.
    EXPECT_EQ(exact.chords[0].tet, traced.segments[0].tet);
    EXPECT_NEAR(exact.chords[0].tEnter, traced.segments[0].tEnter, 1e-9 * traced.segments[0].tEnter);
    EXPECT_LT(exact.chords[0].tExit, traced.segments[0].tExit - 1);
    EXPECT_LE(fuzzExactPathDifference(exact, p), 1e-6);
    EXPECT_GT(fuzzExactPathDifference(exact, {traced.rgba[0], traced.rgba[1], traced.rgba[2], traced.rgba[3]}), 1e-3);
    // And the check refuses production moved off the exact path by more than the tolerance in any channel.
    for (int ch = 0; ch < 4; ++ch)
        for (double delta : {2 * kFuzzOracleTolerance, -2 * kFuzzOracleTolerance}) {
            std::array<double, 4> q = p;
            q[size_t(ch)] += delta;
            EXPECT_GT(fuzzExactPathDifference(exact, q), kFuzzOracleTolerance) << ch << " " << delta;
        }
}

// The finding of 22 December 2026 that made the exact path perturb ties (docs/fuzzing.md): an unjittered 3x3x3
// six-split grid with cell data seen in perspective along its main diagonal, where pixel (2, 2)'s ray runs exactly
// through grid edges. The oracle's rays shifted by (+-1e-7, +-1e-10) pixel all miss production's value by 0.0058
// or more; the exact path, perturbed as production perturbs a tie (the point moved by (e, e^2)), is production's
// value; and moved by twice the tolerance in any channel, production would not match it.
TEST(FuzzExactRay, ATieIsDecidedByProductionsPerturbation) {
    const RegressionPixel r = productionPixel("perspective-main-diagonal-ray-through-grid-edges-cell-data-tie", 2, 2);
    const Scene &scene = r.c.scene;
    const std::array<double, 4> &p = r.production;

    const FuzzExactPath exact = fuzzExactPath(scene, 2, 2);
    ASSERT_TRUE(exact.tie);
    EXPECT_LE(fuzzExactPathDifference(exact, p), 1e-6);
    const OracleRenderer oracle(scene.mesh, scene.scalar, *scene.tf, *scene.camera);
    double nearest = INFINITY;
    for (double sx : {1.0, -1.0})
        for (double sy : {1.0, -1.0}) {
            const OraclePixel o = oracle.traceRay(scene.camera->rayAt(2.5 + sx * kTieShiftX, 2.5 + sy * kTieShiftY));
            double d = 0;
            for (int ch = 0; ch < 4; ++ch) d = std::max(d, std::fabs(double(float(o.rgba[ch])) - p[size_t(ch)]));
            nearest = std::min(nearest, d);
        }
    EXPECT_GT(nearest, 1e-3);
    for (int ch = 0; ch < 4; ++ch)
        for (double delta : {2 * kFuzzOracleTolerance, -2 * kFuzzOracleTolerance}) {
            std::array<double, 4> q = p;
            q[size_t(ch)] += delta;
            EXPECT_GT(fuzzExactPathDifference(exact, q), kFuzzOracleTolerance) << ch << " " << delta;
        }
}

} // namespace
} // namespace tetscan

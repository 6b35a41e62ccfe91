// Skipping work and threads (issue 8): early ray termination, transfer-function culling, view culling and
// several threads per rank, each checked for what it promises: the same bits (threads, culling away from
// the range ends), or a stated worst-case error (termination), and the work it saves (counts in the stats).
#include "mesh/mesh_generators.h"
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "render/opacity_culling.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

namespace tetscan {
namespace {

double maxDifference(const Image &a, const Image &b) {
    EXPECT_EQ(a.rgba.size(), b.rgba.size());
    double m = 0;
    for (size_t k = 0; k < a.rgba.size(); ++k) m = std::max(m, std::fabs(double(a.rgba[k]) - double(b.rgba[k])));
    return m;
}

bool sameBits(const Image &a, const Image &b) {
    return a.rgba.size() == b.rgba.size() && std::equal(a.rgba.begin(), a.rgba.end(), b.rgba.begin(), [](float x, float y) {
               return std::memcmp(&x, &y, sizeof(float)) == 0;
           });
}

struct TestScene {
    Scene scene;
    FrameSetup frame;
};

// A jittered 6 x 5 x 4 grid with the linear field x + 2y + 3z (range 0 .. 30 over the box [0,6]x[0,5]x[0,4]).
TestScene makeScene(const ViewSpec &view, int size, std::vector<OpacityPoint> opacity, double unitDistance = 1.0) {
    TestScene t;
    t.scene.mesh = jitteredGrid(6, 5, 4, 0.02, 7);
    t.scene.scalar = bindScalar(t.scene.mesh, "");
    t.scene.camera.emplace(view, size, size);
    t.scene.tf.emplace(std::vector<ColorPoint>{{0, 0.1, 0.2, 0.9}, {15, 0.9, 0.9, 0.9}, {30, 0.9, 0.1, 0.1}},
                       std::move(opacity), unitDistance);
    t.frame = setUpFrame(t.scene);
    return t;
}

ViewSpec outsideView() {
    ViewSpec v;
    v.eye = {-6, 12, 15};
    v.target = {3, 2.5, 2};
    v.fovYDeg = 35;
    return v;
}

ViewSpec insideView() {
    ViewSpec v;
    v.eye = {1.3, 1.1, 0.9}; // inside the low-scalar corner of the grid
    v.target = {5, 4, 3};
    v.fovYDeg = 70;
    return v;
}

Image renderWith(const TestScene &t, const std::vector<RenderTriangle> &tris, ScanlineOptions options,
                 RenderStats *stats = nullptr, const std::string &integratorName = "accurate") {
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator(integratorName, *t.scene.tf);
    const ScanlineRenderer renderer(*t.scene.camera, *integrator, false, t.frame.sceneRadius, options);
    Image image(t.scene.camera->width(), t.scene.camera->height());
    const RenderStats s = renderer.render(tris, {0, 0, image.width, image.height}, image);
    if (stats) *stats = s;
    return image;
}

ScanlineOptions exact(int threads = 1) {
    ScanlineOptions o;
    o.terminationTransmittance = 0;
    o.threads = threads;
    return o;
}

// ---------------------------------------------------------------------------------------------------------
TEST(Threads, ImageIsTheSameBitsForAnyThreadCount) {
    for (const ViewSpec &view : {outsideView(), insideView()}) {
        const TestScene t = makeScene(view, 61, {{0, 0.05}, {30, 0.4}});
        RenderStats one;
        const Image reference = renderWith(t, t.frame.triangles, exact(1), &one);
        EXPECT_GT(one.fragments, 10000u);
        for (int threads : {2, 3, 7}) {
            RenderStats many;
            const Image image = renderWith(t, t.frame.triangles, exact(threads), &many);
            EXPECT_TRUE(sameBits(reference, image)) << threads << " threads, max difference "
                                                    << maxDifference(reference, image);
            EXPECT_EQ(many.threads, threads);
            EXPECT_EQ(many.fragments, one.fragments);
            EXPECT_EQ(many.spans, one.spans);
            EXPECT_EQ(many.pixels, one.pixels);
            EXPECT_EQ(many.brokenChains, 0u);
            EXPECT_GT(many.renderCpuSeconds, 0.0);
        }
    }
}

TEST(Threads, MoreThreadsThanRowsAndTinyRegions) {
    const TestScene t = makeScene(outsideView(), 5, {{0, 0.2}, {30, 0.9}});
    const Image reference = renderWith(t, t.frame.triangles, exact(1));
    EXPECT_TRUE(sameBits(reference, renderWith(t, t.frame.triangles, exact(16))));
}

// ---------------------------------------------------------------------------------------------------------
// Early termination: a thick, nearly opaque block. Whatever is skipped adds at most the transmittance left
// (below the threshold) to any channel, so the difference from the full integral is below the threshold.
TEST(EarlyTermination, ErrorIsBelowTheThresholdAndWorkIsSkipped) {
    const TestScene t = makeScene(outsideView(), 48, {{0, 0.6}, {30, 0.95}}, 0.25);
    RenderStats fullStats;
    const Image full = renderWith(t, t.frame.triangles, exact(), &fullStats);
    EXPECT_EQ(fullStats.terminated, 0u);
    EXPECT_EQ(fullStats.segmentsSkipped, 0u);
    double previousError = 0;
    for (double threshold : {1e-6, 1e-4, 1e-2, 0.2}) {
        ScanlineOptions o = exact();
        o.terminationTransmittance = threshold;
        RenderStats s;
        const Image early = renderWith(t, t.frame.triangles, o, &s);
        const double error = maxDifference(full, early);
        // Below the threshold in double; both images are stored as float, each value rounded by at most half
        // an ulp of 1 (2^-25), hence the 2^-24.
        EXPECT_LT(error, threshold + std::ldexp(1.0, -24)) << threshold;
        EXPECT_GT(s.terminated, 0u) << threshold;
        EXPECT_GT(s.segmentsSkipped, 0u) << threshold;
        EXPECT_GE(error, previousError) << threshold; // a higher threshold skips a superset
        previousError = error;
    }
    EXPECT_GT(previousError, 1e-3); // it really did drop something at 0.2
}

TEST(EarlyTermination, DefaultStaysWithinTheOracleBound) {
    const TestScene t = makeScene(outsideView(), 32, {{0, 0.6}, {30, 0.95}}, 0.25);
    RenderStats s;
    const Image image = renderWith(t, t.frame.triangles, ScanlineOptions{}, &s);
    EXPECT_GT(s.terminated, 0u);
    const Image oracle = renderOracle(t.scene);
    EXPECT_LT(maxDifference(image, oracle), 1e-4);
}

TEST(EarlyTermination, ZeroThresholdIntegratesEverything) {
    // Transmittance never reaches 0 with a finite extinction, so threshold 0 never stops a pixel.
    const TestScene t = makeScene(insideView(), 24, {{0, 1}, {30, 1}});
    RenderStats s;
    renderWith(t, t.frame.triangles, exact(), &s);
    EXPECT_EQ(s.terminated, 0u);
    EXPECT_EQ(s.segmentsSkipped, 0u);
}

// ---------------------------------------------------------------------------------------------------------
TEST(OpacityCulling, MaxOpacityOnAnInterval) {
    const TransferFunction tf({{0, 1, 1, 1}}, {{0, 0}, {10, 0}, {10, 0.5}, {20, 0.1}, {30, 0}}, 1);
    EXPECT_EQ(maxOpacityOn(tf, -5, 9.5), 0.0);
    EXPECT_EQ(maxOpacityOn(tf, 2, 10), 0.5);  // the step at 10 counts at the range's end
    EXPECT_EQ(maxOpacityOn(tf, 12, 28), 0.5 + (0.1 - 0.5) * 0.2); // linear: the larger end
    EXPECT_EQ(maxOpacityOn(tf, 5, 25), 0.5);  // a control point inside
    EXPECT_EQ(maxOpacityOn(tf, 30, 99), 0.0); // constant beyond the last point
    EXPECT_EQ(maxOpacityOn(tf, 25, 25), tf.opacity(25));
}

// Opacity zero below s = 14.5: tets entirely below are culled; the render is the same bits, from outside
// and from an eye inside the culled region (which then sees the visible sub-mesh from outside it).
TEST(OpacityCulling, DropsTransparentTetsWithoutChangingTheImage) {
    for (const ViewSpec &view : {outsideView(), insideView()}) {
        const TestScene t = makeScene(view, 57, {{0, 0}, {14.5, 0}, {30, 0.8}});
        CullCounts counts;
        const std::vector<RenderTriangle> kept = cullByOpacity(t.frame.triangles, t.frame.ranges, *t.scene.tf, &counts);
        EXPECT_GT(counts.tetsCulled, t.scene.mesh.tetCount() / 4);
        EXPECT_LT(counts.tetsCulled, t.scene.mesh.tetCount());
        EXPECT_GT(counts.facesDropped, 0u);
        EXPECT_GT(counts.facesMadeBoundary, 0u);
        EXPECT_EQ(kept.size() + counts.facesDropped, t.frame.triangles.size());
        RenderStats all, culled;
        const Image reference = renderWith(t, t.frame.triangles, exact(), &all);
        const Image image = renderWith(t, kept, exact(), &culled);
        EXPECT_TRUE(sameBits(reference, image)) << "max difference " << maxDifference(reference, image);
        EXPECT_EQ(culled.brokenChains, 0u);
        EXPECT_LT(culled.fragments, all.fragments);
        EXPECT_LT(culled.triangles, all.triangles);
    }
}

TEST(OpacityCulling, AgreesWithTheOracleForTheMidpointIntegratorToo) {
    // The midpoint integrator samples inside segments: culling must not change which samples are taken.
    const TestScene t = makeScene(outsideView(), 40, {{0, 0}, {14.5, 0}, {30, 0.8}});
    const std::vector<RenderTriangle> kept = cullByOpacity(t.frame.triangles, t.frame.ranges, *t.scene.tf);
    EXPECT_TRUE(sameBits(renderWith(t, t.frame.triangles, exact(), nullptr, "midpoint"),
                         renderWith(t, kept, exact(), nullptr, "midpoint")));
    EXPECT_LT(maxDifference(renderWith(t, kept, ScanlineOptions{}), renderOracle(t.scene)), 1e-4);
}

TEST(OpacityCulling, RecomputedForANewTransferFunctionWithoutTheMesh) {
    TestScene t = makeScene(outsideView(), 33, {{0, 0}, {14.5, 0}, {30, 0.8}});
    const size_t firstKept = cullByOpacity(t.frame.triangles, t.frame.ranges, *t.scene.tf).size();
    // A new map that hides the top instead: only the face list and the ranges are needed. The colours are copied
    // first: emplace destroys the old map before it constructs the new one (AddressSanitizer found the read).
    const std::vector<ColorPoint> colors = t.scene.tf->colorPoints();
    t.scene.tf.emplace(colors, std::vector<OpacityPoint>{{0, 0.7}, {20, 0}, {30, 0}}, 1.0);
    CullCounts counts;
    const std::vector<RenderTriangle> kept = cullByOpacity(t.frame.triangles, t.frame.ranges, *t.scene.tf, &counts);
    EXPECT_NE(kept.size(), firstKept);
    EXPECT_GT(counts.tetsCulled, 0u);
    EXPECT_TRUE(sameBits(renderWith(t, t.frame.triangles, exact()), renderWith(t, kept, exact())));
    // Everything transparent: no face is left, and the image is empty.
    t.scene.tf.emplace(colors, std::vector<OpacityPoint>{{0, 0}, {30, 0}}, 1.0);
    EXPECT_TRUE(cullByOpacity(t.frame.triangles, t.frame.ranges, *t.scene.tf).empty());
}

TEST(OpacityCulling, CellDataUsesTheCellValue) {
    TetMesh mesh = cubeGrid(2, 1, 1);
    Field cells;
    cells.name = "c";
    cells.association = FieldAssociation::Cell;
    cells.components = 1;
    for (size_t k = 0; k < mesh.tetCount(); ++k) cells.values.push_back(k < 5 ? 1.0 : 3.0);
    mesh.cellFields.push_back(cells);
    const ScalarBinding scalar = bindScalar(mesh, "c");
    ASSERT_EQ(scalar.association, FieldAssociation::Cell);
    const TetScalarRanges ranges = tetScalarRanges(mesh, scalar);
    EXPECT_EQ(ranges.lo[0], 1.0);
    EXPECT_EQ(ranges.hi[9], 3.0);
    const TransferFunction tf({{0, 1, 1, 1}}, {{0, 0}, {2, 0}, {4, 1}}, 1);
    Scene scene;
    scene.mesh = mesh;
    scene.scalar = scalar;
    const FrameSetup frame = setUpFrame(scene);
    CullCounts counts;
    cullByOpacity(frame.triangles, ranges, tf, &counts);
    EXPECT_EQ(counts.tetsCulled, 5u);
}

// ---------------------------------------------------------------------------------------------------------
// View culling: a zoomed view sees a few columns of the grid; faces outside the frustum never enter a
// bucket, and a region sees only faces that can reach it.
TEST(ViewCulling, OffScreenFacesNeverEnterTheBuckets) {
    ViewSpec zoomed = outsideView();
    zoomed.fovYDeg = 4;
    const TestScene t = makeScene(zoomed, 40, {{0, 0.1}, {30, 0.5}});
    RenderStats s;
    renderWith(t, t.frame.triangles, exact(), &s);
    EXPECT_GT(s.fragments, 0u);
    EXPECT_LT(s.triangles * 4, t.frame.triangles.size());

    const TestScene wide = makeScene(outsideView(), 40, {{0, 0.1}, {30, 0.5}});
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator("accurate", *wide.scene.tf);
    const ScanlineRenderer renderer(*wide.scene.camera, *integrator, false, wide.frame.sceneRadius, exact());
    Image image(40, 40);
    const RenderStats whole = renderer.render(wide.frame.triangles, {0, 0, 40, 40}, image);
    const RenderStats leftColumns = renderer.render(wide.frame.triangles, {0, 0, 8, 40}, image);
    EXPECT_LT(leftColumns.triangles, whole.triangles);
}

// ---------------------------------------------------------------------------------------------------------
TEST(SkippingCli, OptionsAreCheckedAndReported) {
    const std::string mesh = TETSCAN_SOURCE_DIR "/data/default-scene.vtk";
    const std::string out = test::tempDir() + "/skip.png";
    auto bad = test::runTetscan("render " + mesh + " -o " + out + " --size 16x16 --termination 0.9");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("--termination"), std::string::npos) << bad.err;
    bad = test::runTetscan("render " + mesh + " -o " + out + " --size 16x16 --threads -1");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("--threads"), std::string::npos) << bad.err;

    const std::string stats = test::tempDir() + "/skip.json";
    const auto ok = test::runTetscan("render " + mesh + " -o " + out +
                                     " --size 24x24 --quiet --threads 2 --termination 0.01 --stats " + stats);
    ASSERT_EQ(ok.exitCode, 0) << ok.err;
    const std::string json = test::readFile(stats);
    EXPECT_NE(json.find("\"threads\": 2"), std::string::npos) << json;
    EXPECT_NE(json.find("\"termination\": 0.01"), std::string::npos) << json;
    EXPECT_NE(json.find("\"culled\""), std::string::npos) << json;
}

} // namespace
} // namespace tetscan

// Rendering properties (issue 6, "Properties"; SPEC sections 4 and 5; docs/testing.md). For random valid
// meshes (jittered grids) and deliberate degenerate variants (zero-volume, repeated-vertex and inverted tets
// that the repair handles, nearly flat tets, duplicated-vertex lattices, vertices exactly on pixel centres),
// and random views (perspective and orthographic, eye outside and inside):
//   - the image is the same bits for any P and scheme: each region rendered by renderTile from only the
//     faces the exchange routes to it, composed, equals one full render;
//   - it matches the oracle within SPEC section 4's bound for the accurate integrator, 1e-4 per channel;
//   - it is unchanged, within that bound, by permuting vertex and tet order, by translating mesh and camera
//     together, and by splitting one tet into four at an interior point (field interpolated linearly).
//
// Why "within the bound" and not bit for bit for the three transformations: each changes the arithmetic, not
// the integral. Permuting renumbers vertices, so a face's corners come in another order (RenderTriangle keeps
// ascending vertex ids) and its barycentric sums round differently, and face ids (the tie-breaking key) change;
// translating changes every coordinate's rounding; splitting adds crossings, so one segment's integral becomes
// a sum of pieces. The bound is the one every image must meet against the exact integral anyway.
#include "property_support.h"

#include "fuzz/fuzz_exact_ray.h"
#include "mesh/validation/mesh_repair.h"
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "scene/integrator.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>

namespace tetscan {
namespace {

// SPEC section 4: the accurate integrator agrees with the exact integral to 1e-4 per channel on every pixel.
// The error budget behind it (tests/oracle_comparison_test.cpp) is about 1e-7, so 1e-4 leaves no room for a
// real defect such as a lost or doubled crossing (which changes a pixel by a whole segment's contribution).
constexpr double kAccurateBound = 1e-4;

struct Frame {
    Scene scene;
    FrameSetup setup;
    std::unique_ptr<SegmentIntegrator> integrator;
};

// A render-ready scene: repaired mesh, default field, the given view and transfer function.
std::unique_ptr<Frame> makeFrame(TetMesh mesh, const ViewSpec &view, int width, int height, const TransferFunction &tf) {
    auto f = std::make_unique<Frame>();
    repairForRendering(mesh);
    f->scene.mesh = std::move(mesh);
    f->scene.scalar = bindScalar(f->scene.mesh, "");
    f->scene.camera.emplace(view, width, height);
    f->scene.tf.emplace(tf);
    f->setup = setUpFrame(f->scene);
    f->integrator = makeIntegrator(kDefaultIntegrator, *f->scene.tf);
    return f;
}

Image renderFull(const Frame &f, RenderStats *stats = nullptr) {
    const ScanlineRenderer renderer(*f.scene.camera, *f.integrator, false, f.setup.sceneRadius);
    Image image(f.scene.camera->width(), f.scene.camera->height());
    const RenderStats s = renderer.render(f.setup.triangles, {0, 0, image.width, image.height}, image);
    if (stats) *stats = s;
    return image;
}

struct Difference {
    double max = 0;
    int i = -1, j = -1, channel = -1;
    std::string describe(const Image &a, const Image &b) const {
        std::ostringstream os;
        os.precision(9);
        os << "max difference " << max << " at pixel (" << i << ", " << j << ") channel " << channel;
        if (i >= 0) os << ": " << a.pixel(i, j)[channel] << " vs " << b.pixel(i, j)[channel];
        return os.str();
    }
};

Difference difference(const Image &a, const Image &b) {
    Difference d;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i)
            for (int c = 0; c < 4; ++c) {
                const double e = std::fabs(double(a.pixel(i, j)[c]) - double(b.pixel(i, j)[c]));
                if (!(e <= d.max)) d.max = e, d.i = i, d.j = j, d.channel = c; // NaN counts as the worst
            }
    return d;
}

// What `image` must be within the bound of, per pixel: the oracle's ray, and where the image differs from that by
// more, the exact path of the pixel's own ray (exactPathReference, fuzz/fuzz_exact_ray.h; docs/fuzzing.md "The exact
// ray"): traced in rationals, and where the ray runs exactly through an edge or in a face plane (a tie, common on
// aligned meshes, where cell data jump) perturbed as the renderer perturbs it. The oracle integrates closed
// tetrahedra, so on such a tie it sees both sides at once.
Image referenceFor(const Frame &f, const Image &image, const Image &oracle) {
    return exactPathReference(f.scene, image, oracle, kAccurateBound);
}

// A random case: mesh, image size, view and a transfer function over the field's range (the default ramp,
// its opacity scaled by a random unit distance so images range from faint to nearly opaque).
struct Case {
    test::MeshCase mesh;
    int width = 1, height = 1;
    ViewSpec view;
    std::unique_ptr<TransferFunction> tf;
};

Case drawCase() {
    Case c;
    c.mesh = test::drawMesh();
    if (c.mesh.kind == test::MeshKind::Aligned) {
        // Powers of two, so that test::alignedView puts vertices exactly on pixel centres.
        c.width = *rc::gen::element(8, 16);
        c.height = *rc::gen::element(8, 16);
    } else {
        c.width = *rc::gen::inRange(4, 25);
        c.height = *rc::gen::inRange(4, 25);
    }
    c.view = test::drawView(c.mesh, c.width, c.height);
    TetMesh repaired = c.mesh.mesh;
    repairForRendering(repaired);
    const ScalarBinding scalar = bindScalar(repaired, "");
    const double unit = defaultUnitDistance(repaired) * *rc::gen::element(0.25, 1.0, 4.0);
    c.tf = std::make_unique<TransferFunction>(
        defaultTransferFunction(scalar.lo, scalar.hi > scalar.lo ? scalar.hi : scalar.lo + 1, unit));
    return c;
}

void assertWithinBound(const Image &a, const Image &b, const char *what) {
    const Difference d = difference(a, b);
    if (!(d.max <= kAccurateBound)) RC_FAIL(std::string(what) + ": " + d.describe(a, b));
    RC_CLASSIFY(d.max == 0, "bit-exact");
}

// Renders every region from only the faces the exchange routes to its rank, and composes the tiles.
Image renderDistributed(const Frame &f, Scheme scheme, int parts, const WorkCoefficients &k, const std::vector<int> &owner) {
    const Camera &camera = *f.scene.camera;
    const int width = camera.width(), height = camera.height();
    const TriangleSetup setup(camera, f.setup.sceneRadius);
    const test::FaceBoxList faces = test::faceBoxesOf(setup, f.setup.triangles, width, height);
    const std::vector<Region> regions = test::partitionOf(scheme, faces, width, height, parts, k);
    const test::Routing routing = scheme == Scheme::Horizontal
                                      ? test::routeDirect(scheme, faces, regions, height)
                                      : test::routeStoreAndForward(faces, owner, width, height, parts, k);
    const ScanlineRenderer renderer(camera, *f.integrator, false, f.setup.sceneRadius);
    Image composed(width, height);
    for (size_t rank = 0; rank < routing.regions.size(); ++rank) {
        const Region &r = routing.regions[rank];
        if (r.empty()) continue;
        std::vector<RenderTriangle> mine;
        for (uint32_t i : routing.faces[rank]) mine.push_back(f.setup.triangles[i]);
        Image tile(r.x1 - r.x0, r.y1 - r.y0);
        renderer.renderTile(mine, r, tile);
        for (int y = r.y0; y < r.y1; ++y)
            std::memcpy(composed.pixel(r.x0, y), tile.pixel(0, y - r.y0), size_t(r.x1 - r.x0) * 4 * sizeof(float));
    }
    return composed;
}

TETSCAN_PROP(RenderProperty, ImageIsTheSameBitsForAnyRankCountAndScheme, 60) {
    const Case c = drawCase();
    const auto f = makeFrame(c.mesh.mesh, c.view, c.width, c.height, *c.tf);
    const Image full = renderFull(*f);
    const int parts = *rc::gen::inRange(1, 65);
    const WorkCoefficients k{1, double(*rc::gen::inRange(0, 3)), double(*rc::gen::inRange(0, 3)) / 4};
    std::vector<int> owner;
    for (size_t i = 0; i < f->setup.triangles.size(); ++i) owner.push_back(*rc::gen::inRange(0, parts));
    for (const Scheme scheme : {Scheme::Horizontal, Scheme::Recursive}) {
        const Image parallel = renderDistributed(*f, scheme, parts, k, owner);
        size_t differing = 0;
        for (size_t v = 0; v < full.rgba.size(); ++v)
            differing += std::memcmp(&full.rgba[v], &parallel.rgba[v], sizeof(float)) != 0;
        if (differing)
            RC_FAIL(std::string(schemeName(scheme)) + " with P = " + std::to_string(parts) + ": " +
                    std::to_string(differing) + " channel values differ; " + difference(full, parallel).describe(full, parallel));
    }
    RC_TAG(c.mesh.kind);
}

TETSCAN_PROP(RenderProperty, MatchesTheOracleWithinTheBound, 40) {
    const Case c = drawCase();
    const auto f = makeFrame(c.mesh.mesh, c.view, c.width, c.height, *c.tf);
    RenderStats stats;
    const Image image = renderFull(*f, &stats);
    for (float v : image.rgba) RC_ASSERT(std::isfinite(v));
    for (size_t p = 3; p < image.rgba.size(); p += 4) RC_ASSERT(image.rgba[p] >= 0.0f && image.rgba[p] <= 1.0f);
    RC_ASSERT(stats.brokenChains == 0u);
    OracleOptions options;
    options.threads = 1;
    // Aligned meshes put pixel centres exactly on edges and face planes (ties): see referenceFor.
    const Image oracle = referenceFor(*f, image, renderOracle(f->scene, options));
    const Difference d = difference(image, oracle);
    if (!(d.max <= kAccurateBound)) RC_FAIL("against the oracle: " + d.describe(image, oracle));
    RC_TAG(c.mesh.kind);
}

TETSCAN_PROP(RenderProperty, PermutingVerticesAndTetrahedraChangesNothingBeyondTheBound, 40) {
    const Case c = drawCase();
    const uint64_t seed = uint64_t(*rc::gen::inRange(0, 1 << 30));
    const auto a = makeFrame(c.mesh.mesh, c.view, c.width, c.height, *c.tf);
    const auto b = makeFrame(permuted(c.mesh.mesh, seed), c.view, c.width, c.height, *c.tf);
    assertWithinBound(renderFull(*a), renderFull(*b), "permuted");
}

TETSCAN_PROP(RenderProperty, TranslatingMeshAndCameraTogetherChangesNothingBeyondTheBound, 40) {
    const Case c = drawCase();
    const Vec3 offset{*rc::gen::inRange(-64, 65) * 0.75, *rc::gen::inRange(-64, 65) * 0.75, *rc::gen::inRange(-64, 65) * 0.75};
    ViewSpec moved = c.view;
    moved.eye += offset;
    moved.target += offset;
    const auto a = makeFrame(c.mesh.mesh, c.view, c.width, c.height, *c.tf);
    const auto b = makeFrame(translated(c.mesh.mesh, offset), moved, c.width, c.height, *c.tf);
    assertWithinBound(renderFull(*a), renderFull(*b), "translated");
}

// Tet t of a repaired (positively oriented) mesh replaced by the four tets that join an interior point to its
// faces. Replacing corner k by the point c = sum w_m p_m scales the determinant by w_k > 0, so all four stay
// positive; the point's value is the same combination of the corner values, so the linear field inside t,
// and hence the integral along every ray, is unchanged.
TetMesh splitTet(TetMesh mesh, size_t t, const std::array<int, 4> &weights) {
    const std::array<Index, 4> tet = mesh.tets[t];
    const double total = weights[0] + weights[1] + weights[2] + weights[3];
    Vec3 c{0, 0, 0};
    double s = 0;
    std::vector<double> &values = mesh.pointFields[0].values;
    for (int k = 0; k < 4; ++k) {
        const double w = weights[size_t(k)] / total;
        c += mesh.position(tet[size_t(k)]) * w;
        s += values[tet[size_t(k)]] * w;
    }
    mesh.addVertex(c);
    values.push_back(s);
    const Index centre = Index(mesh.vertexCount() - 1);
    for (int k = 0; k < 4; ++k) {
        std::array<Index, 4> piece = tet;
        piece[size_t(k)] = centre;
        if (k == 0) mesh.tets[t] = piece;
        else mesh.tets.push_back(piece);
    }
    return mesh;
}

TETSCAN_PROP(RenderProperty, SplittingATetAtAnInteriorPointChangesNothingBeyondTheBound, 40) {
    const Case c = drawCase();
    TetMesh repaired = c.mesh.mesh;
    repairForRendering(repaired);
    const size_t t = size_t(*rc::gen::inRange(0, int(repaired.tetCount())));
    const std::array<int, 4> weights{*rc::gen::inRange(1, 9), *rc::gen::inRange(1, 9), *rc::gen::inRange(1, 9),
                                     *rc::gen::inRange(1, 9)};
    const auto a = makeFrame(repaired, c.view, c.width, c.height, *c.tf);
    const auto b = makeFrame(splitTet(repaired, t, weights), c.view, c.width, c.height, *c.tf);
    assertWithinBound(renderFull(*a), renderFull(*b), "split");
}

// ---------------------------------------------------------------------------------------------------
// Shrunk counterexamples of the properties above, as literal tests (docs/testing.md; findings in the report).

TransferFunction defaultTfFor(const TetMesh &mesh, double unitScale) {
    TetMesh repaired = mesh;
    repairForRendering(repaired);
    const ScalarBinding scalar = bindScalar(repaired, "");
    return defaultTransferFunction(scalar.lo, scalar.hi, defaultUnitDistance(repaired) * unitScale);
}

void expectWithinBound(const Image &a, const Image &b, const std::string &what) {
    const Difference d = difference(a, b);
    EXPECT_LE(d.max, kAccurateBound) << what << ": " << d.describe(a, b);
}

// MatchesTheOracleWithinTheBound: a unit cube (6-split) seen orthographically along -z with every vertex on a
// pixel centre. Pixel (2, 1) looks exactly along the cube's edge x = y = 0, inside the boundary faces x = 0
// and y = 0: the oracle counts the closed chord (opacity 0.9994), the renderer's top-left rule leaves a
// bottom-left silhouette corner uncovered (0).
TEST(RenderRegression, RayAlongABoundaryEdgeAgreesWithItsExactPerturbedPath) {
    const TetMesh mesh = cubeGrid(1, 1, 1, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six, LinearFunction{{-1, -1, -1}, 0});
    const auto f = makeFrame(mesh, test::alignedView(16, 8, -2, 1), 16, 8, defaultTfFor(mesh, 0.25));
    const Image image = renderFull(*f);
    // The closed-chord oracle sees 0.9994 at pixel (2, 1); the perturbed ray sees one side, which is the contract.
    const Image oracle = renderOracle(f->scene);
    EXPECT_GT(difference(image, oracle).max, 0.5);
    EXPECT_TRUE(fuzzExactPath(f->scene, 2, 1).tie);
    expectWithinBound(image, referenceFor(*f, image, oracle), "against the oracle and the exact perturbed paths");
}

// PermutingVerticesAndTetrahedra...: two cubes with separate vertex copies (coincident faces between them),
// the eye inside the third tet. Renumbering changes which of two coincident faces sorts first.
TEST(RenderRegression, DuplicatedVertexLatticeIsUnchangedByPermutation) {
    const TetMesh mesh = test::duplicatedPerCube(
        jitteredGrid(2, 1, 1, 0.0, 0, {-2, -2, -2}, {0.5, 0.5, 0.75}, CubeSplit::Five, LinearFunction{{-1, -1, -1}, 0}),
        CubeSplit::Five);
    const ViewSpec view = test::viewOf(mesh, true, 21, -39, Projection::Perspective, {0, 1, 0}, 2, 41, 2);
    const TransferFunction tf = defaultTfFor(mesh, 0.25);
    const auto a = makeFrame(mesh, view, 4, 5, tf);
    const auto b = makeFrame(permuted(mesh, 505), view, 4, 5, tf);
    RenderStats sa, sb;
    const Image ia = renderFull(*a, &sa), ib = renderFull(*b, &sb);
    expectWithinBound(ia, ib, "permuted");
    expectWithinBound(ia, renderOracle(a->scene), "original against the oracle");
    expectWithinBound(ib, renderOracle(b->scene), "permuted against the oracle");
    EXPECT_EQ(sa.brokenChains, 0u);
    EXPECT_EQ(sb.brokenChains, 0u);
}

// TranslatingMeshAndCamera...: two stacked cubes with separate vertex copies, the eye inside the fifth tet,
// everything moved by (-48, -30, -48).
TEST(RenderRegression, DuplicatedVertexLatticeIsUnchangedByTranslation) {
    const TetMesh mesh = test::duplicatedPerCube(
        jitteredGrid(1, 1, 2, 0.0, 0, {-2, -2, -2}, {1, 0.5, 0.5}, CubeSplit::Six, LinearFunction{{-1, -1, -1}, 0}),
        CubeSplit::Six);
    const ViewSpec view = test::viewOf(mesh, true, 18, -63, Projection::Perspective, {0, 1, 0}, 4, 42, 2);
    const Vec3 offset{-48, -30, -48};
    ViewSpec moved = view;
    moved.eye += offset;
    moved.target += offset;
    const TransferFunction tf = defaultTfFor(mesh, 1.0);
    const auto a = makeFrame(mesh, view, 4, 9, tf);
    const auto b = makeFrame(translated(mesh, offset), moved, 4, 9, tf);
    RenderStats sa, sb;
    const Image ia = renderFull(*a, &sa), ib = renderFull(*b, &sb);
    expectWithinBound(ia, ib, "translated");
    expectWithinBound(ia, renderOracle(a->scene), "original against the oracle");
    expectWithinBound(ib, renderOracle(b->scene), "translated against the oracle");
    EXPECT_EQ(sa.brokenChains, 0u);
    EXPECT_EQ(sb.brokenChains, 0u);
}

} // namespace
} // namespace tetscan

// Production renderer against the oracle, pixel by pixel (issue 4, "Production against oracle"): every
// dataset in ../shared/data and generated meshes, four views each (outside perspective, orthographic along an
// axis, a close-up with the eye inside the mesh, a grazing view), two transfer functions. The accurate
// integrator must be within 1e-4 per channel on every pixel; the midpoint integrator's error is reported.
//
// Tolerance: SPEC section 4 promises 1e-4 for `accurate`. Its parts: the integrator's own bound (1e-7 of the
// pixel's opacity, docs/integrators.md), the oracle's (about 1e-7, docs/oracle.md), float storage of the
// image (6e-8 relative) and the double-precision interpolation of depths and scalars (~1e-12 relative): the
// sum is three orders below 1e-4, so any failure here is a real defect, not noise.
#include "mesh/mesh_generators.h"
#include "mesh/mesh_reader.h"
#include "mesh/validation/mesh_repair.h"
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"
#include "test_support.h"

#include <cmath>
#include <cstdio>
#include <memory>

namespace tetscan {
namespace {

constexpr double kAccurateTolerance = 1e-4;

struct Comparison {
    double maxError = 0, rmsError = 0;
    int worstI = -1, worstJ = -1, worstChannel = -1;
    uint64_t brokenChains = 0;
};

Comparison compare(const Image &a, const Image &b) {
    Comparison c;
    double sum2 = 0;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i)
            for (int ch = 0; ch < 4; ++ch) {
                const double d = std::fabs(double(a.pixel(i, j)[ch]) - double(b.pixel(i, j)[ch]));
                sum2 += d * d;
                if (d > c.maxError) c.maxError = d, c.worstI = i, c.worstJ = j, c.worstChannel = ch;
            }
    c.rmsError = std::sqrt(sum2 / double(a.rgba.size()));
    return c;
}

Image renderProduction(const Scene &scene, const std::string &integratorName, uint64_t *brokenChains) {
    const FrameSetup frame = setUpFrame(scene);
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator(integratorName, *scene.tf);
    ScanlineRenderer renderer(*scene.camera, *integrator, scene.scalar.association == FieldAssociation::Cell,
                              frame.sceneRadius);
    Image image(scene.camera->width(), scene.camera->height());
    const RenderStats stats = renderer.render(frame.triangles, {0, 0, image.width, image.height}, image);
    if (brokenChains) *brokenChains = stats.brokenChains;
    return image;
}

// The four views of issue 4 for a mesh, in its own frame.
std::vector<std::pair<std::string, ViewSpec>> fourViews(const TetMesh &mesh) {
    const BBox box = mesh.bounds();
    const Vec3 c = box.center(), e = box.extent();
    const double r = 0.5 * box.diagonal();
    std::vector<std::pair<std::string, ViewSpec>> views;
    ViewSpec outside = autoFrameView(box, 35, 25, 1.0, 1, 1);
    views.push_back({"outside-perspective", outside});
    ViewSpec ortho;
    ortho.eye = c + Vec3{0, 0, 3 * r};
    ortho.target = c;
    ortho.up = {0, 1, 0};
    ortho.projection = Projection::Orthographic;
    ortho.orthoHeight = 1.1 * std::max(e.x, e.y);
    views.push_back({"orthographic-z", ortho});
    // Close-up from inside: the centroid of a tetrahedron near the middle of the list is inside the mesh.
    const auto &tet = mesh.tets[mesh.tets.size() / 2];
    Vec3 inside{};
    for (Index v : tet) inside += mesh.position(v) * 0.25;
    ViewSpec close;
    close.eye = inside;
    close.target = inside + Vec3{0.3 * e.x + 1e-3 * r, -0.2 * e.y, 0.25 * e.z};
    close.up = {0, 0, 1};
    close.fovYDeg = 60;
    views.push_back({"inside-close-up", close});
    // Grazing: orthographic, nearly along +x, tilted by 0.3 degrees, so rays skim faces parallel to x.
    ViewSpec grazing;
    const double tilt = 0.3 * 3.14159265358979 / 180;
    grazing.eye = c - Vec3{std::cos(tilt), std::sin(tilt), 0} * (3 * r);
    grazing.target = c;
    grazing.up = {0, 0, 1};
    grazing.projection = Projection::Orthographic;
    grazing.orthoHeight = 1.05 * std::max(e.y, e.z);
    views.push_back({"grazing", grazing});
    return views;
}

// Two transfer functions over the field range: the default ramp and a banded map with a step and a peak.
std::vector<std::pair<std::string, TransferFunction>> twoTransferFunctions(double lo, double hi, double unit) {
    if (!(hi > lo)) hi = lo + 1;
    const double d = hi - lo;
    std::vector<std::pair<std::string, TransferFunction>> tfs;
    tfs.push_back({"ramp", defaultTransferFunction(lo, hi, unit)});
    tfs.push_back({"bands", TransferFunction({{lo, 0.1, 0.2, 0.9}, {lo + 0.4 * d, 0.9, 0.9, 0.1}, {lo + 0.4 * d, 0.9, 0.1, 0.1}, {hi, 1, 1, 1}},
                                             {{lo, 0.0}, {lo + 0.3 * d, 0.05}, {lo + 0.5 * d, 0.9}, {lo + 0.55 * d, 0.1}, {lo + 0.55 * d, 0.6}, {hi, 0.2}},
                                             0.5 * unit)});
    return tfs;
}

void compareMesh(const std::string &name, TetMesh mesh, int size) {
    repairForRendering(mesh);
    Scene scene;
    scene.mesh = std::move(mesh);
    scene.scalar = bindScalar(scene.mesh, "");
    const double unit = defaultUnitDistance(scene.mesh);
    for (const auto &[viewName, view] : fourViews(scene.mesh)) {
        for (const auto &[tfName, tf] : twoTransferFunctions(scene.scalar.lo, scene.scalar.hi, unit)) {
            scene.camera.emplace(view, size, size, viewName);
            scene.tf.emplace(tf);
            const Image oracle = renderOracle(scene);
            uint64_t broken = 0;
            const Image accurate = renderProduction(scene, "accurate", &broken);
            const Image midpoint = renderProduction(scene, "midpoint", nullptr);
            const Comparison ca = compare(accurate, oracle), cm = compare(midpoint, oracle);
            std::printf("%-12s %-20s %-6s accurate max %.3g rms %.3g | midpoint max %.3g rms %.3g\n", name.c_str(),
                        viewName.c_str(), tfName.c_str(), ca.maxError, ca.rmsError, cm.maxError, cm.rmsError);
            EXPECT_EQ(broken, 0u) << name << " " << viewName;
            EXPECT_LE(ca.maxError, kAccurateTolerance)
                << name << " " << viewName << " " << tfName << ": worst pixel (" << ca.worstI << ", " << ca.worstJ
                << ") channel " << ca.worstChannel;
        }
    }
}

TEST(OracleComparison, GeneratedMeshes) {
    compareMesh("jittered-5", jitteredGrid(4, 4, 3, 0.02, 11, {0, 0, 0}, {1, 0.8, 1.2}, CubeSplit::Five), 40);
    compareMesh("grid-6", cubeGrid(3, 4, 3, {0.5, -1, 2}, {1, 1, 1}, CubeSplit::Six), 40);
    compareMesh("u-shape", nonConvexU(2, {0, 0, 0}, {0.5, 0.5, 0.5}), 40);
}

TEST(OracleComparison, SharedDatasets) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    compareMesh("spx", readMesh(test::sharedData("spx/SPX.OFF")), 40);
    compareMesh("post", readMesh(test::sharedData("vtkdata_post_small/post.vtk")), 40);
    compareMesh("bluntfin", readMesh(test::sharedData("bluntfin/bluntfin_tets.vtk")), 32);
    compareMesh("comb", readMesh(test::sharedData("comb/comb_tets.vtk")), 32);
}

} // namespace
} // namespace tetscan

// Stress suite, hostile views and degenerate scalars (issue 7): field of view near 0 and near 180 degrees,
// images 1x1, 1xN, Nx1, prime sizes and 65536 wide (and the clean error one pixel beyond the limit),
// an all-equal field, NaN scalars (rejected, SPEC section 3 / scene.h bindScalar), duplicate control points,
// opacity 1. Every image is compared with the oracle (kOracleTolerance: renderer promise 1e-4 + oracle 1e-7,
// SPEC section 4) and asserts that no ray lost or doubled a crossing.
#include "mesh/vtk_writer.h"
#include "stress_support.h"

namespace tetscan {
namespace {

using namespace stress;

TetMesh viewMesh() { return jitteredGrid(4, 4, 4, 0.02, 5, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six); }
TransferFunction viewTf() { return smoothTransferFunction(0, 24, 1.0, 0.5); }

// fov near 0: 0.01 degrees from 1.2e4 scene radii away (rays nearly parallel, depths ~5e4 with differences
// of 1); and 1e-5 degrees from close by (a window 1e-6 wide around the lattice vertex near (2, 2, 4): pixel
// pitch ~3e-8, projection precision). The oracle's float margin grows with the eye distance
// (docs/oracle.md), which limits how far the eye may go while its candidate guarantee holds.
TEST(StressView, FieldOfViewNearZero) {
    const TetMesh mesh = viewMesh();
    const Vec3 c{2, 2, 2};
    const Vec3 dir = normalize(Vec3{0.6, 0.5, 1.0});
    const double fov = 0.01, dist = 3.5 / std::tan(fov / 2 * kPi / 180);
    checkAgainstOracle("fov 0.01 deg, eye 4e4 away", makeScene(mesh, perspectiveView(c + dir * dist, c, {0, 1, 0}, fov), 32, 32, viewTf()),
                       kOracleTolerance, kOracleReason);
    checkAgainstOracle("fov 1e-5 deg at a vertex",
                       makeScene(mesh, perspectiveView({2.3, 2.4, 9}, {2, 2, 4}, {0, 1, 0}, 1e-5), 33, 33, viewTf()),
                       kOracleTolerance, kOracleReason);
}

// fov near 180: 179.9 and 179.999 degrees with the eye inside (rays in every forward direction, the
// outermost nearly perpendicular to the view direction) and 170 degrees from outside.
TEST(StressView, FieldOfViewNear180) {
    const TetMesh mesh = viewMesh();
    for (double fov : {179.9, 179.999}) {
        char name[64];
        std::snprintf(name, sizeof name, "fov %g deg, eye inside", fov);
        checkAgainstOracle(name, makeScene(mesh, perspectiveView({1.9, 2.2, 2.1}, {2.5, 2.3, 0}, {0, 1, 0}, fov), 40, 40, viewTf()),
                           kOracleTolerance, kOracleReason);
    }
    checkAgainstOracle("fov 170 deg, eye outside",
                       makeScene(mesh, perspectiveView({2.1, 1.9, 4.3}, {2, 2, 0}, {0, 1, 0}, 170), 40, 40, viewTf()),
                       kOracleTolerance, kOracleReason);
}

// 1x1, 1xN, Nx1 and prime sizes: the aspect ratio and the pixel centres (u = 0 for 1 pixel) change; a
// pixel's value depends only on its own ray.
TEST(StressView, OddImageSizes) {
    const TetMesh mesh = viewMesh();
    const ViewSpec view = perspectiveView({8.1, 6.3, 9.2}, {2, 2, 2}, {0, 1, 0}, 35);
    const int sizes[][2] = {{1, 1}, {1, 37}, {37, 1}, {3, 1}, {31, 37}, {97, 89}, {61, 3}};
    for (const auto &wh : sizes) {
        const std::string name = "size " + std::to_string(wh[0]) + "x" + std::to_string(wh[1]);
        const CaseOutcome out = checkAgainstOracle(name, makeScene(mesh, view, wh[0], wh[1], viewTf()), kOracleTolerance,
                                                   kOracleReason);
        EXPECT_GT(maxAlpha(out.oracle.image), 0.1) << name;
    }
}

// 65536 wide (the documented limit, src/cli/scene_options.cpp) works; one more is refused with a clean
// usage error naming the limit (exit 2).
TEST(StressView, Width65536WorksAndBeyondIsACleanError) {
    const TetMesh mesh = viewMesh();
    const ViewSpec view = perspectiveView({2, 2, 30}, {2, 2, 2}, {0, 1, 0}, 10);
    const CaseOutcome out =
        checkAgainstOracle("size 65536x3", makeScene(mesh, view, 65536, 3, viewTf()), kOracleTolerance, kOracleReason);
    EXPECT_GT(maxAlpha(out.oracle.image), 0.1);

    const std::string dir = test::tempDir();
    writeVtkLegacy(mesh, dir + "/grid.vtk");
    const test::CommandResult ok = test::runTetscan("render " + dir + "/grid.vtk --size 65536x1 -o " + dir + "/wide.exr");
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    const test::CommandResult bad = test::runTetscan("render " + dir + "/grid.vtk --size 65537x1 -o " + dir + "/bad.exr");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("--size 65537x1 is outside 1x1 .. 65536x65536"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::ifstream(dir + "/bad.exr").good()) << "no output file after a refused size";
}

// An all-equal field: the default map over a zero-width range (defaultTransferFunction widens it to
// [s, s + 1], opacity 0 at s: an empty image), and a user map giving the constant a mid opacity: a
// homogeneous medium whose pixels have the closed form A = 1 - (1 - alpha)^(chord / unitDistance).
TEST(StressView, AllEqualField) {
    TetMesh mesh = cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, CubeSplit::Five, constantFunction(0.7));
    const ViewSpec view = orthographicView({1.5, 1.5, 9}, {1.5, 1.5, 0}, {0, 1, 0}, 2.0);
    const Scene empty = makeScene(mesh, view, 24, 24, defaultTransferFunction(0.7, 0.7, 1.0));
    const CaseOutcome a = checkAgainstOracle("all-equal field, default map", empty, kOracleTolerance, kOracleReason);
    // Opacity is 0 at s = 0.7 with slope 1: the interpolated scalar is 0.7 within a few ulps (1e-16), so
    // alpha and the pixel stay below 1e-15 (an exact 0 is not promised for interpolated scalars).
    EXPECT_LE(maxAlpha(a.production.image), 1e-15);
    const TransferFunction tf({{0, 0.2, 0.4, 0.6}, {1, 0.8, 0.6, 0.4}}, {{0, 0.1}, {1, 0.5}}, 1.0);
    const Scene medium = makeScene(mesh, view, 24, 24, tf);
    const CaseOutcome b = checkAgainstOracle("all-equal field, mid opacity", medium, kOracleTolerance, kOracleReason);
    // Every ray crosses the 3-deep box: alpha(0.7) = 0.38, A = 1 - 0.62^3.
    const double expected = 1 - std::pow(1 - 0.38, 3);
    for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) ASSERT_NEAR(b.production.image.pixel(i, j)[3], expected, kOracleTolerance) << i << "," << j;
}

// NaN scalars: the documented policy rejects them (scene.h bindScalar; SPEC section 3 "bad input gets a
// clear error and no output"): render and oracle exit 1 naming the file, the field and the first vertex.
TEST(StressView, NanScalarsAreRejectedThroughTheCli) {
    TetMesh mesh = cubeGrid(2, 2, 2);
    mesh.pointFields[0].values[5] = std::nan("");
    const std::string dir = test::tempDir();
    const std::string path = dir + "/nan.vtk";
    writeVtkLegacy(mesh, path, {VtkEncoding::Ascii});
    for (const char *command : {"render", "oracle"}) {
        const test::CommandResult r =
            test::runTetscan(std::string(command) + " " + path + " --size 8x8 -o " + dir + "/out.exr");
        EXPECT_EQ(r.exitCode, 1) << command << ": " << r.err;
        EXPECT_NE(r.err.find("nan.vtk"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("field \"scalar\" is not finite at vertex 5"), std::string::npos) << r.err;
        EXPECT_FALSE(std::ifstream(dir + "/out.exr").good()) << command << " left an output file";
    }
}

// Duplicate control points (the same point twice, in both maps), steps (two points at one s) at a value
// the linear field takes on a whole plane of faces, and a map whose points all sit at one s.
TEST(StressView, DuplicateControlPoints) {
    const TetMesh mesh = cubeGrid(4, 4, 4, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six, LinearFunction{{0, 0, 1}, 0});
    const ViewSpec view = perspectiveView({7.3, 6.1, 8.2}, {2, 2, 2}, {0, 1, 0}, 40);
    const TransferFunction dup({{0, 0.1, 0.2, 0.9}, {2, 0.9, 0.9, 0.1}, {2, 0.9, 0.9, 0.1}, {4, 1, 0.2, 0.2}},
                               {{0, 0.1}, {1, 0.4}, {1, 0.4}, {2, 0.1}, {2, 0.8}, {4, 0.3}}, 1.0);
    checkAgainstOracle("duplicate points and step at a face plane", makeScene(mesh, view, 40, 40, dup),
                       kOracleTolerance, kOracleReason);
    const TransferFunction onePoint({{2, 0.3, 0.6, 0.9}, {2, 0.9, 0.3, 0.1}}, {{2, 0.2}, {2, 0.7}}, 1.0);
    checkAgainstOracle("all control points at one s", makeScene(mesh, view, 40, 40, onePoint), kOracleTolerance,
                       kOracleReason);
}

// Opacity 1 everywhere: clamped to 1 - 1e-6 (SPEC section 4), so tau = 13.8 per unit distance and every
// covered pixel is nearly opaque after a fraction of a cell; both renderers must agree on the clamp.
TEST(StressView, OpacityOne) {
    const TetMesh mesh = viewMesh();
    const TransferFunction tf({{0, 0.1, 0.2, 0.9}, {24, 0.9, 0.1, 0.1}}, {{0, 1}, {24, 1}}, 1.0);
    const CaseOutcome out = checkAgainstOracle(
        "opacity 1", makeScene(mesh, perspectiveView({8.1, 6.3, 9.2}, {2, 2, 2}, {0, 1, 0}, 35), 40, 40, tf),
        kOracleTolerance, kOracleReason);
    EXPECT_GT(maxAlpha(out.production.image), 0.999);
    const TransferFunction tfThin({{0, 0.1, 0.2, 0.9}, {24, 0.9, 0.1, 0.1}}, {{0, 1}, {24, 1}}, 1e-3);
    checkAgainstOracle("opacity 1, unit distance 1e-3",
                       makeScene(mesh, perspectiveView({8.1, 6.3, 9.2}, {2, 2, 2}, {0, 1, 0}, 35), 40, 40, tfThin),
                       kOracleTolerance, kOracleReason);
}

} // namespace
} // namespace tetscan

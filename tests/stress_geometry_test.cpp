// Stress suite, hostile geometry (issue 7): far from the origin, tiny and huge scales, slivers, needles and
// caps, nearly coplanar neighbours, faces seen edge-on, the eye exactly on a face plane, an edge and a
// vertex, the eye inside the mesh, the near plane through many tetrahedra, and 100,000 thin tetrahedra
// along one line of sight. Every case is compared with the oracle (kOracleTolerance: renderer promise 1e-4
// + oracle 1e-7, SPEC section 4) and asserts that no ray lost or doubled a crossing.
#include "stress_support.h"

#include <sys/resource.h>

namespace tetscan {
namespace {

using namespace stress;

// A 4x4x4 jittered 5-split grid on [0, 4]^3 (boundary stays the box), f = x + 2y + 3z, and an oblique
// perspective view that sees every box face at |cos| >= minBoxCosine (no ray grazes the boundary).
TetMesh baseMesh() { return jitteredGrid(4, 4, 4, 0.02, 77, {0, 0, 0}, {1, 1, 1}, CubeSplit::Five); }
ViewSpec baseView() { return perspectiveView({9.5, 7.1, 8.3}, {2.1, 1.9, 2.2}, {0, 1, 0}, 38); }
constexpr int kBaseSize = 48;
const double kGradientNorm = std::sqrt(1.0 + 4.0 + 9.0); // |grad (x + 2y + 3z)|

ViewSpec transformedView(const ViewSpec &v, Vec3 offset, double scale) {
    ViewSpec w = v;
    w.eye = v.eye * scale + offset;
    w.target = v.target * scale + offset;
    w.orthoHeight = v.orthoHeight * scale;
    return w;
}

// Far from the origin: mesh and camera translated by 1e3, 1e5 and 1e7. Each translated render is compared
// with the oracle and with the untranslated render.
//
// Derived bound against the untranslated render: translating rounds every vertex, the eye and the target to
// the doubles near |offset| + R, so each moves by at most sqrt(3)/2 ulp(M) (M = |offset| + scene extent);
// relative to the eye a vertex moves by at most sqrt(3) ulp(M), and the rounded target turns the rays by at
// most sqrt(3) ulp(M) / D (D: eye-target distance), which moves a point at distance D + R by
// sqrt(3) ulp(M) (D + R) / D. The differences p - eye are exact (Sterbenz: same magnitude), so the
// renderers add only ~1e-15 relative of the scene size. The exact integral then changes by at most
// perturbationLipschitz * displacement, and the two renders add their integrator bounds and float roundings.
TEST(StressGeometry, FarFromOriginEqualsUntranslatedRender) {
    const TetMesh mesh = baseMesh();
    const TransferFunction tf = smoothTransferFunction(0, 24, 1.0, 0.5);
    const Scene base = makeScene(mesh, baseView(), kBaseSize, kBaseSize, tf);
    const ProductionRender reference = renderProduction(base);
    const double cosMin = minBoxCosine(*base.camera, mesh.bounds());
    const double d = length(baseView().target - baseView().eye), r = 0.5 * mesh.bounds().diagonal();
    const double chordMax = mesh.bounds().diagonal();
    for (double magnitude : {1e3, 1e5, 1e7}) {
        const Vec3 offset{magnitude, -0.7 * magnitude, 0.3 * magnitude};
        const Scene far = makeScene(translated(mesh, offset), transformedView(baseView(), offset, 1), kBaseSize,
                                    kBaseSize, tf);
        const double ulp = ulpAt(length(offset) + 2 * chordMax + d);
        const double displacement = std::sqrt(3.0) * ulp * (2 + (d + r) / d);
        const double lipschitz = perturbationLipschitz(tf, kGradientNorm, chordMax, cosMin);
        char name[64];
        std::snprintf(name, sizeof name, "translated %.0e", magnitude);
        const CaseOutcome out = checkAgainstOracle(name, far, kOracleTolerance + lipschitz * displacement,
                                                   kOracleReason + std::string(" + Lipschitz * ulp displacement"));
        char reason[200];
        std::snprintf(reason, sizeof reason, "2 x integrator 1e-7 + 2 float roundings + L %.3g x displacement %.3g",
                      lipschitz, displacement);
        checkAgainstReference(std::string(name) + " vs untranslated", "untranslated", out.production, reference,
                              kSameIntegralTolerance + lipschitz * displacement, reason);
        EXPECT_GT(maxAlpha(out.production.image), 0.3);
    }
}

// Tiny (1e-6) and huge (1e6) scales: mesh, camera and the transfer function's unit distance scaled together,
// so the exact image is unchanged. Scaling rounds each coordinate by at most half an ulp (relative 2^-53):
// the bound is that of FarFromOrigin with displacement sqrt(3) ulp(scene size), i.e. the same-integral
// tolerance plus a negligible term.
TEST(StressGeometry, TinyAndHugeScalesEqualUnscaledRender) {
    const TetMesh mesh = baseMesh();
    const Scene base = makeScene(mesh, baseView(), kBaseSize, kBaseSize, smoothTransferFunction(0, 24, 1.0, 0.5));
    const ProductionRender reference = renderProduction(base);
    const double cosMin = minBoxCosine(*base.camera, mesh.bounds());
    for (double scale : {1e-6, 1e6}) {
        const TransferFunction tf = smoothTransferFunction(0, 24, scale, 0.5);
        const Scene s = makeScene(scaled(mesh, scale), transformedView(baseView(), {0, 0, 0}, scale), kBaseSize,
                                  kBaseSize, tf);
        // In scaled units the Lipschitz constant scales by 1/scale and the displacement by scale.
        const double displacement = std::sqrt(3.0) * ulpAt(20 * scale) * 3;
        const double lipschitz = perturbationLipschitz(tf, kGradientNorm / scale, 7 * scale, cosMin);
        char name[64];
        std::snprintf(name, sizeof name, "scaled %.0e", scale);
        const CaseOutcome out = checkAgainstOracle(name, s, kOracleTolerance, kOracleReason);
        checkAgainstReference(std::string(name) + " vs unscaled", "unscaled", out.production, reference,
                              kSameIntegralTolerance + lipschitz * displacement,
                              "2 x integrator 1e-7 + 2 float roundings + Lipschitz x ulp displacement");
    }
}

// Replaces every vertex coordinate of a unit-spaced cube grid by table[axis][lattice index]: a per-axis
// monotone map is affine inside each cube, so every tet stays positive and the mesh conforming. Thin layers
// make slivers, caps and nearly coplanar neighbours; a thin column in x and y makes needles.
TetMesh remapped(TetMesh mesh, const std::vector<double> &xs, const std::vector<double> &ys,
                 const std::vector<double> &zs) {
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        mesh.x[v] = xs[size_t(std::lround(mesh.x[v]))];
        mesh.y[v] = ys[size_t(std::lround(mesh.y[v]))];
        mesh.z[v] = zs[size_t(std::lround(mesh.z[v]))];
    }
    mesh.pointFields.clear();
    addPointField(mesh, kDefaultFieldName, LinearFunction{{1, 2, 3}, 0});
    return mesh;
}

// Layers of thickness 1e-3 of the cell size: the oracle's float margin (docs/oracle.md) is about 2e-5 of the
// scene here, so its candidate guarantee still holds (checked in checkAgainstOracle).
TEST(StressGeometry, SliversNeedlesCapsAndNearlyCoplanarNeighbours) {
    const std::vector<double> even{0, 1, 2, 3};
    const std::vector<double> thin{0, 1, 1.001, 2};
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const std::string sp = split == CubeSplit::Five ? "5-split " : "6-split ";
        const TetMesh slivers = remapped(cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, split), even, even, thin);
        const TetMesh needles = remapped(cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, split), thin, thin, even);
        for (const auto &[name, mesh] : {std::pair<std::string, const TetMesh &>{"slivers and caps", slivers},
                                         std::pair<std::string, const TetMesh &>{"needles", needles}}) {
            const Scene s = makeScene(mesh, perspectiveView({5.3, 4.1, 6.2}, {1.0, 1.0, 1.0}, {0, 1, 0}, 45), kBaseSize,
                                      kBaseSize, smoothTransferFunction(0, 12, 0.5, 0.6));
            checkAgainstOracle(sp + name + ", oblique", s, kOracleTolerance, kOracleReason);
            // Looking along the thin layer's normal (and across the needles): faces of the thin cells are seen
            // almost edge-on from the side, exactly face-on from here.
            const Scene o = makeScene(mesh, orthographicView({1.03, 0.97, 9}, {1.03, 0.97, 0}, {0, 1, 0}, 2.4),
                                      kBaseSize, kBaseSize, smoothTransferFunction(0, 12, 0.5, 0.6));
            checkAgainstOracle(sp + name + ", along z", o, kOracleTolerance, kOracleReason);
        }
    }
}

// Faces exactly edge-on: orthographic rays parallel to the lattice planes x = k (along y) and to the
// 5/6-split diagonal planes (along (1, 1, 0)), with rays at generic offsets so none lies in a face plane.
TEST(StressGeometry, FacesSeenExactlyEdgeOn) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = cubeGrid(4, 4, 4, {0, 0, 0}, {1, 1, 1}, split);
        const std::string sp = split == CubeSplit::Five ? "5-split " : "6-split ";
        const Scene a = makeScene(mesh, orthographicView({2.013, -9, 1.991}, {2.013, 0, 1.991}, {0, 0, 1}, 3.7), 37,
                                  37, smoothTransferFunction(0, 24, 1.0, 0.4));
        checkAgainstOracle(sp + "edge-on along y", a, kOracleTolerance, kOracleReason);
        const Scene b = makeScene(mesh, orthographicView({-6.01, -5.99, 2.017}, {2, 2, 2.017}, {0, 0, 1}, 3.7), 37,
                                  37, smoothTransferFunction(0, 24, 1.0, 0.4));
        checkAgainstOracle(sp + "edge-on along (1,1,0)", b, kOracleTolerance, kOracleReason);
    }
}

// The eye exactly on a face plane (outside: z = 2 of the lattice; inside: in the 6-split diagonal plane
// x = y), on an interior edge (2, 2, 1.5), on an interior vertex (2, 2, 2) and on a boundary vertex (0, 0, 0)
// looking in; a generic eye inside.
TEST(StressGeometry, EyeOnFacePlaneEdgeVertexAndInside) {
    struct EyeCase {
        const char *name;
        ViewSpec view;
    };
    const EyeCase cases[] = {
        {"eye on plane z=2, outside", perspectiveView({-3, 1.7, 2}, {2, 2.1, 2}, {0, 0, 1}, 50)},
        {"eye in plane x=y, inside", perspectiveView({1.3, 1.3, 2.6}, {3.1, 3.1, 0.4}, {0, 0, 1}, 70)},
        {"eye on edge (2,2,1.5)", perspectiveView({2, 2, 1.5}, {3.7, 2.9, 3.1}, {0, 0, 1}, 80)},
        {"eye on vertex (2,2,2)", perspectiveView({2, 2, 2}, {0.3, 3.6, 3.3}, {0, 0, 1}, 80)},
        {"eye on corner (0,0,0)", perspectiveView({0, 0, 0}, {2.3, 1.9, 2.1}, {0, 0, 1}, 60)},
        {"eye inside", perspectiveView({1.37, 2.61, 1.83}, {3.9, 0.2, 3.1}, {0, 0, 1}, 75)},
    };
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = cubeGrid(4, 4, 4, {0, 0, 0}, {1, 1, 1}, split);
        for (const EyeCase &c : cases) {
            const Scene s = makeScene(mesh, c.view, 40, 40, smoothTransferFunction(0, 24, 1.0, 0.4));
            const CaseOutcome out = checkAgainstOracle(std::string(split == CubeSplit::Five ? "5-split " : "6-split ") +
                                                           c.name,
                                                       s, kOracleTolerance, kOracleReason);
            EXPECT_GT(maxAlpha(out.oracle.image), 0.05) << c.name;
        }
    }
}

// The near plane through many tetrahedra: an orthographic eye inside the mesh starts every ray on the eye
// plane, which cuts through about a thousand tets of this 12^3 grid; once exactly on the lattice plane
// z = 1.5 (crossings at t = 0), once generic.
TEST(StressGeometry, NearPlaneThroughManyTets) {
    const TetMesh mesh = cubeGrid(12, 12, 12, {0, 0, 0}, {0.25, 0.25, 0.25}, CubeSplit::Five);
    const Scene a = makeScene(mesh, orthographicView({1.5, 1.5, 1.5}, {1.5, 1.5, 0}, {0, 1, 0}, 2.7), 48, 48,
                              smoothTransferFunction(0, 18, 0.5, 0.5));
    checkAgainstOracle("ortho eye plane on lattice plane", a, kOracleTolerance, kOracleReason);
    const Scene b = makeScene(mesh, orthographicView({1.43, 1.61, 1.52}, {0.2, 0.4, 0.1}, {0, 1, 0}, 2.9), 48, 48,
                              smoothTransferFunction(0, 18, 0.5, 0.5));
    checkAgainstOracle("ortho eye plane generic", b, kOracleTolerance, kOracleReason);
    const Scene c = makeScene(mesh, perspectiveView({1.43, 1.61, 1.52}, {0.2, 0.4, 0.1}, {0, 1, 0}, 120), 48, 48,
                              smoothTransferFunction(0, 18, 0.5, 0.5));
    checkAgainstOracle("perspective 120 deg inside", c, kOracleTolerance, kOracleReason);
}

// Deep pixels: a 1 x 1 x 40000 column of 6-split cubes (240,000 tets) seen along its axis; every ray of the
// 3x3 image crosses more than 100,000 thin tets. Opacity is low enough that the ray is not saturated
// (optical depth about 2), so every segment counts. The oracle's bound holds up to 10^5 pieces per ray with
// a quadrature error of at most 1e-13 per piece (docs/oracle.md): 1e-8, inside its 1e-7.
TEST(StressGeometry, DeepPixelsWithMoreThan100000TetsAlongOneRay) {
    constexpr int kLayers = 40000;
    const TetMesh mesh = cubeGrid(1, 1, kLayers, {0, 0, 0}, {1, 1, 1.0 / kLayers}, CubeSplit::Six,
                                  LinearFunction{{0.3, 0.2, 1}, 0});
    const Scene s = makeScene(mesh, orthographicView({0.537, 0.419, 2}, {0.537, 0.419, 0}, {0, 1, 0}, 0.3), 3, 3,
                              smoothTransferFunction(0, 1.5, 0.4, 0.6));
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    const CaseOutcome out = checkAgainstOracle("deep pixels, 240000 tets, 1 line of sight", s, kOracleTolerance,
                                               kOracleReason);
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    const OracleRenderer oracle(s.mesh, s.scalar, *s.tf, *s.camera);
    const size_t chords = oracle.tracePixel(1, 1).segments.size();
    std::printf("deep pixel: %zu chords on the centre ray, production %.3f s, oracle %.3f s, max RSS %ld MB\n", chords,
                out.production.seconds, out.oracle.seconds, after.ru_maxrss / 1024);
    EXPECT_GE(chords, 100000u);
    EXPECT_GE(out.production.stats.fragments, 9u * 100000u);
    EXPECT_GT(maxAlpha(out.production.image), 0.5);
}

} // namespace
} // namespace tetscan

// Stress suite, aligned lattices (issue 7): a 4x4x4 cube grid split into 5 and into 6 tetrahedra per cube,
// seen orthographically and in perspective along the axes, a face diagonal and the main diagonal, sized so
// that pixel rays run exactly through projected vertices, along edges and inside face planes: the case
// where ray casters draw dark lines. tests/scanline_renderer_test.cpp checks the same idea against closed
// forms with a measuring integrator; here every image is compared with the oracle through the optical
// model (point data and cell data), and no ray may lose or double a crossing.
//
// Tolerance of every case: kOracleTolerance (renderer promise 1e-4 + oracle 1e-7, SPEC section 4). A lost
// or doubled crossing changes a pixel by the opacity of a whole cell (about 0.1 here), three orders more.
#include "stress_support.h"

namespace tetscan {
namespace {

using namespace stress;

constexpr int kCells = 4; // lattice of 4 x 4 x 4 unit cubes, [0, 4]^3

struct NamedView {
    std::string name;
    ViewSpec view;
    int width, height;
};

const char *splitName(CubeSplit split) { return split == CubeSplit::Five ? "5-split" : "6-split"; }

// Orthographic views along the axes whose pixel centres are the points 1/8 + k/8 of the window: every
// interior lattice line (x = 1, 2, 3), every edge midpoint and every face-diagonal crossing at multiples of
// 1/8 is hit exactly, and no ray lies in a boundary face plane (x = 0 or 4: see BoundaryPlanes below).
// 31 pixels of 1/8 centred on 2: centres at 2 - 31/16 + 1/16 + k/8 = 1/8 + k/8, all exact in binary.
std::vector<NamedView> axisOrthographicViews() {
    const double h = 31.0 / 8.0;
    return {{"ortho -z", orthographicView({2, 2, 10}, {2, 2, 0}, {0, 1, 0}, h), 31, 31},
            {"ortho +z", orthographicView({2, 2, -10}, {2, 2, 0}, {1, 0, 0}, h), 31, 31},
            {"ortho -x", orthographicView({10, 2, 2}, {0, 2, 2}, {0, 1, 0}, h), 31, 31},
            {"ortho +y", orthographicView({2, -10, 2}, {2, 0, 2}, {0, 0, 1}, h), 31, 31}};
}

// Oblique views with many exact ties:
//  - along the face diagonal (1, 1, 0): the 5- and 6-split diagonal faces x - y = c are seen edge-on;
//  - along the main diagonal (1, 1, 1), orthographic and perspective: the centre pixel's ray (u = v = 0)
//    has three bit-identical coordinates, so it runs exactly through the vertices (k, k, k) and along the
//    6-split's shared edges c0-c7;
//  - perspective along -z from an eye on the lattice line x = y = 2: the centre column (u = 0 exactly,
//    odd width) lies in the plane x = 2, the centre row in y = 2, the centre ray along the edge chain
//    x = y = 2, and the diagonal pixels (u = v) in the 6-split's face plane x = y.
std::vector<NamedView> obliqueViews() {
    // Face diagonal: 31 rows of 1/8 centred on z = 2 put the rows at z = 1/8 + k/8, never in the boundary
    // planes z = 0, 4 that these rays run parallel to.
    return {{"ortho face diagonal", orthographicView({-6, -6, 2}, {2, 2, 2}, {0, 0, 1}, 31.0 / 8.0), 31, 31},
            {"ortho main diagonal", orthographicView({-6, -6, -6}, {2, 2, 2}, {0, 1, 0}, 7.0), 33, 33},
            {"persp main diagonal", perspectiveView({-5, -5, -5}, {2, 2, 2}, {0, 1, 0}, 40), 41, 41},
            {"persp axis -z", perspectiveView({2, 2, 10}, {2, 2, 2}, {0, 1, 0}, 2 * std::atan(41.0 / 96.0) * 180 / kPi),
             41, 41},
            {"persp axis -x", perspectiveView({11, 2, 2}, {2, 2, 2}, {0, 0, 1}, 35), 41, 41}};
}

void checkLattice(CubeSplit split, const std::vector<NamedView> &views, bool cellData) {
    TetMesh mesh = cubeGrid(kCells, kCells, kCells, {0, 0, 0}, {1, 1, 1}, split);
    if (cellData) addHashedCellField(mesh, "cellhash");
    for (const NamedView &v : views) {
        // Point data: f = x + 2y + 3z on [0, 24], unit distance 1: about 1.5 of optical depth through the box.
        // Cell data: hashed values in [0, 1): neighbours differ, so a wrong tet shows in the colour.
        const TransferFunction tf = cellData ? smoothTransferFunction(0, 1, 1.0, 0.4) : smoothTransferFunction(0, 24, 1.0, 0.4);
        const Scene scene = makeScene(mesh, v.view, v.width, v.height, tf, cellData ? "cellhash" : "");
        const std::string name = std::string(splitName(split)) + (cellData ? " cell " : " point ") + v.name;
        // Point data is continuous across faces, so a ray inside an interior face plane has one integral:
        // compare with the oracle's own rays. Cell data jumps across faces: such a ray is a tie, which the
        // renderer resolves by its perturbation; where it differs from the oracle, compared with the exact path
        // of its own ray, perturbed alike (checkAgainstOracle's exactWhereItDiffers).
        const CaseOutcome out = checkAgainstOracle(name, scene, kOracleTolerance, kOracleReason, "", cellData);
        EXPECT_GT(maxAlpha(out.oracle.image), 0.1) << name << ": the view must see the lattice";
    }
}

TEST(StressLattice, AxisAlignedOrthographicPointData) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) checkLattice(split, axisOrthographicViews(), false);
}

TEST(StressLattice, AxisAlignedOrthographicCellData) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) checkLattice(split, axisOrthographicViews(), true);
}

TEST(StressLattice, DiagonalAndPerspectivePointData) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) checkLattice(split, obliqueViews(), false);
}

TEST(StressLattice, DiagonalAndPerspectiveCellData) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) checkLattice(split, obliqueViews(), true);
}

// The same lattice renumbered (vertex order, tet order, corner order): ties are broken by face ids, so a
// different numbering exercises different tie orders; the image must still match the oracle.
TEST(StressLattice, RenumberedLatticeMatchesOracle) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = permuted(cubeGrid(kCells, kCells, kCells, {0, 0, 0}, {1, 1, 1}, split), 2024);
        for (const NamedView &v : {axisOrthographicViews()[0], obliqueViews()[1], obliqueViews()[3]}) {
            const Scene scene = makeScene(mesh, v.view, v.width, v.height, smoothTransferFunction(0, 24, 1.0, 0.4));
            checkAgainstOracle(std::string(splitName(split)) + " renumbered " + v.name, scene, kOracleTolerance,
                               kOracleReason);
        }
    }
}

// Rays exactly in the boundary planes x = 0, x = 4, y = 0, y = 4: 41 pixels of 1/8 centred on 2 put the
// centres at -1/2 + k/8. Such a ray runs inside a boundary face, where the integral jumps (docs/oracle.md:
// ill-conditioned); both renderers resolve it by a half-open rule. The production rule is the top-left
// perturbation of the pixel centre by (+eps, +eps^2) in pixel coordinates (x right, y down), so looking
// along -z with up +y it covers x in [0, 4) and y in (0, 4]. The boundary rays are checked against that
// rule: where production differs from the oracle, against the exact path of the ray perturbed alike
// (exactPathReference), and the number of covered boundary rays is counted exactly.
TEST(StressLattice, BoundaryPlanesAreHalfOpen) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = cubeGrid(kCells, kCells, kCells, {0, 0, 0}, {1, 1, 1}, split);
        const TransferFunction tf = smoothTransferFunction(0, 24, 1.0, 0.4);
        const Scene scene = makeScene(mesh, orthographicView({2, 2, 10}, {2, 2, 0}, {0, 1, 0}, 41.0 / 8.0), 41, 41, tf);
        const ProductionRender production = renderProduction(scene);
        const OracleRender oracle = renderReference(scene);
        const Image reference = exactPathReference(scene, production.image, oracle.image, kOracleTolerance);
        // Pixel column i has world x = -1/2 + i/8 (i = 4: x = 0, i = 36: x = 4); row j has y = 4.5 - j/8.
        auto onBoundary = [](int i, int j) { return i == 4 || i == 36 || j == 4 || j == 36; };
        Row row;
        row.caseName = std::string(splitName(split)) + " boundary planes, half-open rule";
        row.width = row.height = 41;
        row.comparedWith = "oracle, else the exact perturbed path";
        row.tolerance = kOracleTolerance;
        row.toleranceReason = kOracleReason + std::string("; rays in boundary planes");
        row.error = imageError(production.image, reference);
        row.brokenChains = production.stats.brokenChains;
        row.productionSeconds = production.seconds;
        int boundaryCovered = 0;
        for (int j = 0; j < 41; ++j)
            for (int i = 0; i < 41; ++i) boundaryCovered += onBoundary(i, j) && production.image.pixel(i, j)[3] > 0;
        // Covered: the column x = 0 with y in (0, 4] (32 rows) and the row y = 4 with x in [0, 4) (32 columns),
        // sharing the pixel (0, 4): 63 pixels. The column x = 4 and the row y = 0 are not covered.
        EXPECT_EQ(boundaryCovered, 63) << row.caseName;
        row.note = std::to_string(boundaryCovered) + " boundary rays covered";
        expectWithin(row);
    }
}

} // namespace
} // namespace tetscan

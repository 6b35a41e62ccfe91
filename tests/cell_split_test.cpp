// Conforming splits (Dompierre et al. 1999): every labelling of a cell's corners that the min-index
// diagonal rule can see, checked for exact filling, orientation and the diagonal each quad face gets;
// then blocks of cells with random global numbering, checked through the face table.
#include "mesh/cell_split.h"
#include "mesh/face_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>
#include <vector>

namespace tetscan {
namespace {

using Triangle = std::array<Index, 3>;

Triangle sorted(Index a, Index b, Index c) {
    Triangle t{a, b, c};
    std::sort(t.begin(), t.end());
    return t;
}

// The two triangles the rule must give the quad (a, b, c, d): cut along the diagonal through its smallest id.
std::set<Triangle> expectedQuadTriangles(Index a, Index b, Index c, Index d) {
    if (std::min(a, c) < std::min(b, d)) return {sorted(a, b, c), sorted(a, c, d)};
    return {sorted(b, c, d), sorted(b, d, a)};
}

// Checks one split cell: positive tets whose volumes add up to `cellVolume6` (6 x the cell's volume;
// with integer-valued corner coordinates the determinants are exact), and each quad face split by the rule.
void checkCell(const TetMesh &mesh, double cellVolume6, const std::vector<std::array<Index, 4>> &quads,
               const std::string &label) {
    double sum = 0;
    std::set<Triangle> faces;
    for (const auto &t : mesh.tets) {
        const double det = orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                             mesh.position(t[3]));
        ASSERT_GT(det, 0) << label;
        sum += det;
        for (int skip = 0; skip < 4; ++skip) {
            Index v[3];
            int n = 0;
            for (int i = 0; i < 4; ++i)
                if (i != skip) v[n++] = t[size_t(i)];
            faces.insert(sorted(v[0], v[1], v[2]));
        }
    }
    ASSERT_EQ(sum, cellVolume6) << label;
    for (const auto &q : quads) {
        std::set<Index> onQuad(q.begin(), q.end());
        std::set<Triangle> got;
        for (const Triangle &f : faces)
            if (onQuad.count(f[0]) && onQuad.count(f[1]) && onQuad.count(f[2])) got.insert(f);
        ASSERT_EQ(got, expectedQuadTriangles(q[0], q[1], q[2], q[3])) << label;
    }
    FaceTableDefects defects;
    FaceTable table = buildFaceTable(mesh, {}, &defects);
    ASSERT_TRUE(defects.ok()) << label;
}

// Builds a mesh whose vertex `label[i]` sits at corner i of `corners`.
TetMesh labelledCell(const std::vector<Vec3> &corners, const std::vector<Index> &label) {
    TetMesh mesh;
    mesh.x.resize(corners.size());
    mesh.y.resize(corners.size());
    mesh.z.resize(corners.size());
    for (size_t i = 0; i < corners.size(); ++i) {
        mesh.x[label[i]] = corners[i].x;
        mesh.y[label[i]] = corners[i].y;
        mesh.z[label[i]] = corners[i].z;
    }
    return mesh;
}

std::string labelText(const std::vector<Index> &label) {
    std::string s = "labels";
    for (Index l : label) s += " " + std::to_string(l);
    return s;
}

TEST(CellSplit, EveryHexahedronLabellingFillsTheCellAndFollowsTheRule) {
    // VTK_HEXAHEDRON corners of the unit cube; its 6 faces as (a, b, c, d) in cyclic order.
    const std::vector<Vec3> corners = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                       {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    std::vector<Index> label(8);
    std::iota(label.begin(), label.end(), 0);
    int configurations = 0, fiveTets = 0;
    do {
        TetMesh mesh = labelledCell(corners, label);
        const size_t made = splitHexahedron({label[0], label[1], label[2], label[3], label[4], label[5], label[6],
                                             label[7]},
                                            mesh);
        ASSERT_EQ(made, mesh.tetCount());
        ASSERT_TRUE(made == 5 || made == 6) << labelText(label);
        fiveTets += made == 5;
        std::vector<std::array<Index, 4>> quads;
        for (const auto &f : kFaces) quads.push_back({label[f[0]], label[f[1]], label[f[2]], label[f[3]]});
        checkCell(mesh, 6.0, quads, labelText(label));
        ++configurations;
    } while (std::next_permutation(label.begin(), label.end()));
    EXPECT_EQ(configurations, 40320);
    // 5 tetrahedra exactly when no face at the corner opposite the smallest id is cut through that corner:
    // for each of the 8 positions of the smallest id, 1 of the 8 diagonal patterns there.
    EXPECT_GT(fiveTets, 0);
    EXPECT_LT(fiveTets, configurations);
}

TEST(CellSplit, EveryWedgeLabellingFillsTheCellAndFollowsTheRule) {
    // VTK_WEDGE at vtkWedge's parametric coordinates, so (0,1,2) faces (3,4,5).
    const std::vector<Vec3> corners = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
    const int kQuads[3][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
    std::vector<Index> label(6);
    std::iota(label.begin(), label.end(), 0);
    int configurations = 0;
    do {
        TetMesh mesh = labelledCell(corners, label);
        ASSERT_EQ(splitWedge({label[0], label[1], label[2], label[3], label[4], label[5]}, mesh), 3u);
        std::vector<std::array<Index, 4>> quads;
        for (const auto &f : kQuads) quads.push_back({label[f[0]], label[f[1]], label[f[2]], label[f[3]]});
        checkCell(mesh, 3.0, quads, labelText(label));
        ++configurations;
    } while (std::next_permutation(label.begin(), label.end()));
    EXPECT_EQ(configurations, 720);
}

TEST(CellSplit, EveryPyramidLabellingFillsTheCellAndFollowsTheRule) {
    // VTK_PYRAMID: base counter-clockwise seen from the apex; 6 x volume = 6 * (4 * 2 / 3) = 16.
    const std::vector<Vec3> corners = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 1, 2}};
    std::vector<Index> label(5);
    std::iota(label.begin(), label.end(), 0);
    int configurations = 0;
    do {
        TetMesh mesh = labelledCell(corners, label);
        ASSERT_EQ(splitPyramid({label[0], label[1], label[2], label[3], label[4]}, mesh), 2u);
        checkCell(mesh, 16.0, {{label[0], label[1], label[2], label[3]}}, labelText(label));
        ++configurations;
    } while (std::next_permutation(label.begin(), label.end()));
    EXPECT_EQ(configurations, 120);
}

TEST(CellSplit, CollapsedHexahedronEmitsNoDegenerateTetrahedra) {
    // A wedge written as a hexahedron (VTK convention for degenerate cells): corners 2=3 and 6=7.
    TetMesh mesh = labelledCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {0, 1, 2, 3, 4, 5});
    splitHexahedron({0, 1, 2, 2, 3, 4, 5, 5}, mesh);
    double sum = 0;
    for (const auto &t : mesh.tets) {
        EXPECT_EQ(std::set<Index>(t.begin(), t.end()).size(), 4u);
        sum += std::abs(orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                          mesh.position(t[3])));
    }
    EXPECT_EQ(sum, 3.0); // 6 x the wedge's volume 1/2
}

// An n x n x n block of unit hexahedra with a random global numbering.
TetMesh randomlyNumberedBlock(int n, unsigned seed, std::vector<Index> &id) {
    const int m = n + 1;
    id.resize(size_t(m * m * m));
    std::iota(id.begin(), id.end(), 0);
    std::mt19937 rng(seed);
    std::shuffle(id.begin(), id.end(), rng);
    TetMesh mesh;
    mesh.x.resize(id.size());
    mesh.y.resize(id.size());
    mesh.z.resize(id.size());
    for (int k = 0; k < m; ++k)
        for (int j = 0; j < m; ++j)
            for (int i = 0; i < m; ++i) {
                const Index v = id[size_t(i + m * (j + m * k))];
                mesh.x[v] = i;
                mesh.y[v] = j;
                mesh.z[v] = k;
            }
    auto at = [&](int i, int j, int k) { return id[size_t(i + m * (j + m * k))]; };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                splitHexahedron({at(i, j, k), at(i + 1, j, k), at(i + 1, j + 1, k), at(i, j + 1, k), at(i, j, k + 1),
                                 at(i + 1, j, k + 1), at(i + 1, j + 1, k + 1), at(i, j + 1, k + 1)},
                                mesh);
    return mesh;
}

TEST(CellSplit, NeighbouringHexahedraAgreeOnSharedDiagonals) {
    for (unsigned seed = 1; seed <= 200; ++seed) {
        std::vector<Index> id;
        TetMesh mesh = randomlyNumberedBlock(2, seed, id);
        FaceTableDefects defects;
        FaceTable table = buildFaceTable(mesh, {}, &defects);
        ASSERT_EQ(defects.overSharedCount, 0u) << "seed " << seed;
        ASSERT_TRUE(defects.ok()) << "seed " << seed;
        // The outer surface: 6 sides of 2 x 2 quads, 2 triangles each. A crack would add boundary faces.
        ASSERT_EQ(table.boundaryCount(), 24u * 2u) << "seed " << seed;
        double sum = 0;
        for (const auto &t : mesh.tets)
            sum += orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]), mesh.position(t[3]));
        ASSERT_EQ(sum, 6.0 * 8.0) << "seed " << seed;
    }
}

TEST(CellSplit, MixedCellsAgreeOnSharedQuads) {
    // A unit hexahedron with a pyramid on its top face and a wedge on its +x face, random numbering.
    const std::vector<Vec3> corners = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1},
                                       {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0.5, 2}, {2, 0, 0}, {2, 0, 1}};
    std::vector<Index> label(corners.size());
    std::iota(label.begin(), label.end(), 0);
    for (unsigned seed = 1; seed <= 200; ++seed) {
        std::mt19937 rng(seed);
        std::shuffle(label.begin(), label.end(), rng);
        TetMesh mesh = labelledCell(corners, label);
        auto L = [&](int i) { return label[size_t(i)]; };
        splitHexahedron({L(0), L(1), L(2), L(3), L(4), L(5), L(6), L(7)}, mesh);
        splitPyramid({L(4), L(5), L(6), L(7), L(8)}, mesh);
        // Wedge (1, 9, 2) below (5, 10, 6): its quad (2, 0, 3, 5) is the hexahedron's face (2, 1, 5, 6).
        splitWedge({L(1), L(9), L(2), L(5), L(10), L(6)}, mesh);
        FaceTableDefects defects;
        std::vector<int8_t> signs;
        for (const auto &t : mesh.tets)
            signs.push_back(orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                              mesh.position(t[3])) > 0
                                ? 1
                                : -1);
        FaceTable table = buildFaceTable(mesh, signs, &defects);
        ASSERT_TRUE(defects.ok()) << "seed " << seed;
        // Outer surface: hexahedron 4 free sides (8 triangles), pyramid 4 triangles, wedge 2 triangles + 2
        // free quads (4 triangles) = 18.
        ASSERT_EQ(table.boundaryCount(), 18u) << "seed " << seed;
    }
}

} // namespace
} // namespace tetscan

// Face table: sides decided combinatorially from orientation signs (src/mesh/face_table.h).
#include "mesh/face_table.h"
#include "mesh/validation/exact_geometry.h"
#include "mesh/validation/face_counts.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace tetscan {
namespace {

Vec3 centroid(const TetMesh &m, size_t t) {
    Vec3 c;
    for (Index v : m.tets[t]) c += m.position(v);
    return c * 0.25;
}

// Which side of face f (normal (p1-p0) x (p2-p0) on its ascending vertices) the point lies: +1 above.
int sideOf(const TetMesh &m, const FaceTable &table, size_t f, Vec3 p) {
    const auto &v = table.vertices[f];
    const Vec3 p0 = m.position(v[0]);
    const double d = dot(p - p0, cross(m.position(v[1]) - p0, m.position(v[2]) - p0));
    return d > 0 ? 1 : (d < 0 ? -1 : 0);
}

// Every face: the tet recorded above has its centroid above, the one below below.
void expectSidesMatchGeometry(const TetMesh &m, const FaceTable &table) {
    for (size_t f = 0; f < table.size(); ++f) {
        EXPECT_TRUE(std::is_sorted(table.vertices[f].begin(), table.vertices[f].end()));
        if (table.tetAbove[f] != kOutside) {
            EXPECT_EQ(sideOf(m, table, f, centroid(m, size_t(table.tetAbove[f]))), 1);
        }
        if (table.tetBelow[f] != kOutside) {
            EXPECT_EQ(sideOf(m, table, f, centroid(m, size_t(table.tetBelow[f]))), -1);
        }
    }
}

TetMesh unitTet(bool positive) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) m.addVertex(p);
    m.tets.push_back(positive ? std::array<Index, 4>{0, 1, 2, 3} : std::array<Index, 4>{0, 2, 1, 3});
    return m;
}

TEST(FaceTable, SingleTetHasFourBoundaryFacesWithTheTetInside) {
    for (bool positive : {true, false}) {
        const TetMesh m = unitTet(positive);
        const std::vector<int8_t> signs = exactOrientationSigns(m);
        ASSERT_EQ(signs[0], positive ? 1 : -1);
        FaceTableDefects defects;
        const FaceTable table = buildFaceTable(m, signs, &defects);
        ASSERT_EQ(table.size(), 4u);
        EXPECT_EQ(table.boundaryCount(), 4u);
        EXPECT_TRUE(defects.ok());
        for (size_t f = 0; f < 4; ++f) EXPECT_TRUE(table.tetAbove[f] == 0 || table.tetBelow[f] == 0);
        expectSidesMatchGeometry(m, table);
    }
}

TEST(FaceTable, TwoTetsSharingAFaceAreAboveAndBelowForEveryVertexOrder) {
    TetMesh base;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.3, 1}, Vec3{0.3, 0.2, -1}})
        base.addVertex(p);
    std::array<Index, 4> a = {0, 1, 2, 3};
    std::sort(a.begin(), a.end());
    int tried = 0;
    do {
        std::array<Index, 4> bb = {0, 1, 2, 4};
        do {
            TetMesh m = base;
            m.tets = {a, bb};
            const std::vector<int8_t> signs = exactOrientationSigns(m);
            FaceTableDefects defects;
            const FaceTable table = buildFaceTable(m, signs, &defects);
            ASSERT_EQ(table.size(), 7u);
            ASSERT_EQ(table.boundaryCount(), 6u);
            ASSERT_TRUE(defects.ok());
            expectSidesMatchGeometry(m, table);
            for (size_t f = 0; f < table.size(); ++f)
                if (table.vertices[f] == std::array<Index, 3>{0, 1, 2}) {
                    // Normal (1,0,0)x(0,1,0) = +z: vertex 3 (z = 1) is above, vertex 4 below.
                    EXPECT_EQ(table.tetAbove[f], 0);
                    EXPECT_EQ(table.tetBelow[f], 1);
                }
            ++tried;
        } while (std::next_permutation(bb.begin(), bb.end()));
    } while (std::next_permutation(a.begin(), a.end()));
    EXPECT_EQ(tried, 24 * 24);
}

// One unit cube, split into 5 (bluntfin SOURCE.md recipe, even parity) or 6 tets around the diagonal c0-c7.
TetMesh splitCube(int split) {
    TetMesh m;
    for (int b = 0; b < 8; ++b) m.addVertex({double(b & 1), double((b >> 1) & 1), double((b >> 2) & 1)});
    if (split == 5)
        m.tets = {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}};
    else
        m.tets = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
    return m;
}

TEST(FaceTable, CubeSplitInFiveAndSixTets) {
    for (int split : {5, 6}) {
        const TetMesh m = splitCube(split);
        const std::vector<int8_t> signs = exactOrientationSigns(m);
        FaceTableDefects defects;
        const FaceTable table = buildFaceTable(m, signs, &defects);
        // 12 boundary triangles (2 per cube face); interior faces = (4 * tets - 12) / 2.
        EXPECT_EQ(table.boundaryCount(), 12u) << split;
        EXPECT_EQ(table.size(), split == 5 ? 16u : 18u) << split;
        EXPECT_TRUE(defects.ok());
        expectSidesMatchGeometry(m, table);
        const FaceCounts counts = countFaces(m.tets);
        EXPECT_EQ(counts.faces, table.size());
        EXPECT_EQ(counts.boundaryFaces, 12u);
    }
}

TEST(FaceTable, ThreeTetsOnOneFaceAreOverShared) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.2, 1}, Vec3{0.2, 0.2, -1},
                   Vec3{0.3, 0.3, 2}})
        m.addVertex(p);
    m.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}};
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, exactOrientationSigns(m), &defects);
    EXPECT_EQ(defects.overSharedCount, 1u);
    ASSERT_EQ(defects.overShared.size(), 1u);
    EXPECT_EQ(table.vertices[defects.overShared[0]], (std::array<Index, 3>{0, 1, 2}));
}

TEST(FaceTable, TwoTetsOnTheSameSideOfAFaceAreReported) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.2, 1}, Vec3{0.25, 0.25, 0.1}})
        m.addVertex(p);
    m.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}};
    FaceTableDefects defects;
    buildFaceTable(m, exactOrientationSigns(m), &defects);
    EXPECT_EQ(defects.sameSideCount, 1u);
    EXPECT_EQ(defects.overSharedCount, 0u);
}

} // namespace
} // namespace tetscan

// ZSweep .off reader: hand-written files, the real SPX mesh (counts, scalar range, mixed orientation,
// volume, conformity), and every bad-input case with its message.
#include "core/error.h"
#include "mesh/face_table.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>

namespace tetscan {
namespace {

void expectInputError(const std::string &content, const std::string &where, const std::string &what) {
    test::expectInputError([&] { readZSweepOff(content, "bad.off", {}); }, "bad.off:" + where + ": ", what);
}


TEST(ZSweepOffReader, ReadsASingleTetrahedronWithItsScalar) {
    const std::string path = test::testData("off/tet.off");
    TetMesh mesh = readZSweepOff(test::readFile(path), path, {});
    ASSERT_EQ(mesh.vertexCount(), 4u);
    ASSERT_EQ(mesh.tetCount(), 1u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.x[1], 1.0);
    EXPECT_EQ(mesh.z[3], 1.0);
    ASSERT_EQ(mesh.pointFields.size(), 1u);
    EXPECT_EQ(mesh.pointFields[0].name, "scalar");
    EXPECT_EQ(mesh.pointFields[0].values, (std::vector<double>{0.5, 1.0, 1.5, 2.0}));
    EXPECT_EQ(mesh.source.format, "ZSweep OFF");
    EXPECT_EQ(mesh.source.inputCells, 1u);
}

TEST(ZSweepOffReader, AcceptsCrlfBomCommentsAndBlankLines) {
    const std::string path = test::testData("off/two_tets_crlf_bom.off");
    TetMesh mesh = readZSweepOff(test::readFile(path), path, {});
    ASSERT_EQ(mesh.vertexCount(), 5u);
    ASSERT_EQ(mesh.tetCount(), 2u);
    EXPECT_EQ(mesh.tets[1], (std::array<Index, 4>{0, 2, 1, 4}));
    EXPECT_EQ(mesh.z[4], -1.0);
    EXPECT_EQ(mesh.pointFields[0].values[4], 5.0);
}

TEST(ZSweepOffReader, ReadsSpxWithItsPublishedFacts) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const std::string path = test::sharedData("spx/SPX.OFF");
    const std::string content = test::readFile(path);
    const auto start = std::chrono::steady_clock::now();
    TetMesh mesh = readZSweepOff(content, path, {});
    std::printf("SPX.OFF parsed in %.4f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    EXPECT_EQ(mesh.vertexCount(), 2896u);
    ASSERT_EQ(mesh.tetCount(), 12936u);
    const auto range = std::minmax_element(mesh.pointFields[0].values.begin(), mesh.pointFields[0].values.end());
    EXPECT_EQ(*range.first, 0.2);
    EXPECT_EQ(*range.second, 1.0);
    size_t negative = 0, positive = 0;
    double volume = 0;
    std::vector<int8_t> signs;
    for (const auto &t : mesh.tets) {
        const double d = orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                           mesh.position(t[3]));
        negative += d < 0;
        positive += d > 0;
        volume += std::abs(d) / 6;
        signs.push_back(d < 0 ? -1 : 1);
    }
    EXPECT_EQ(negative, 12924u);
    EXPECT_EQ(positive, 12u);
    EXPECT_NEAR(volume, 118.382, 5e-4); // SOURCE.md prints 6 significant digits
    FaceTableDefects defects;
    FaceTable table = buildFaceTable(mesh, signs, &defects);
    EXPECT_EQ(table.size(), 27252u);
    EXPECT_EQ(table.boundaryCount(), 2760u);
    EXPECT_TRUE(defects.ok());
}

TEST(ZSweepOffReader, RejectsBadInput) {
    const std::string tet = "0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n";
    expectInputError("", "line 1", "empty file");
    expectInputError("  \n\n", "line 3", "empty file");
    expectInputError("4\n", "line 2", "unexpected end of file, expected tetrahedron count");
    // Header counts larger than the data: rejected before reading, from the bytes left.
    expectInputError("40\n1\n" + tet + "0 1 2 3\n", "line 3", "header says 40 vertices and 1 tetrahedra, which need at least 327 bytes, but only 40 remain");
    expectInputError("4\n2\n" + tet + "0 1 2 3\n# the second tetrahedron is missing\n", "line 9",
                     "tetrahedron 1 has 0 vertex indices, expected 4");
    // Absurd counts.
    expectInputError("2147483648\n1\n", "line 1", "vertex count 2147483648 exceeds the limit 2147483647");
    expectInputError("-4\n1\n", "line 1", "vertex count is negative: -4");
    expectInputError("4\n99999999999999999999\n", "line 2", "tetrahedron count is out of range");
    expectInputError("4\n1000000\n" + tet, "line 3", "header says 4 vertices and 1000000 tetrahedra");
    // Truncated mid-record.
    expectInputError("4\n1\n" + tet + "0 1 2 # cut off\n", "line 7", "tetrahedron 0 has 3 vertex indices, expected 4");
    expectInputError("4\n1\n0 0 0 1\n1 0 0\n0 1 0 1\n0 0 1 1\n0 1 2 3 # padding\n", "line 4",
                     "vertex 1 has 3 values, expected 4 (x y z scalar)");
    expectInputError("4\n1\n0 0 0 1 7\n1 0 0 1\n0 1 0 1\n0 0 1 1\n0 1 2 3\n", "line 3", "vertex 0 has more than 4 values");
    // Indices out of range or negative.
    expectInputError("4\n1\n" + tet + "0 1 2 4\n", "line 7", "vertex index 4 of tetrahedron 0 is out of range [0, 4)");
    expectInputError("4\n1\n" + tet + "0 -1 2 3\n", "line 7", "vertex index -1 of tetrahedron 0 is out of range");
    // NaN/Inf coordinates; non-numeric tokens.
    expectInputError("4\n1\n0 nan 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n0 1 2 3\n", "line 3", "the y of a vertex is not finite");
    expectInputError("4\n1\n0 0 inf 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n0 1 2 3\n", "line 3", "the z of a vertex is not finite");
    expectInputError("4\n1\n0 0 0 1\n1 x 0 1\n0 1 0 1\n0 0 1 1\n0 1 2 3\n", "line 4",
                     "expected a number for the y of a vertex, got \"x\"");
    expectInputError("four\n1\n", "line 1", "expected an integer for vertex count, got \"four\"");
    expectInputError("4\n1\n" + tet + "0 1 2 3.5\n", "line 7", "expected an integer for vertex index, got \"3.5\"");
    // Data beyond the counts (wrong counts the other way) and a Princeton OFF header.
    expectInputError("4\n1\n" + tet + "0 1 2 3\n0 1 2 3\n", "line 8", "unexpected data after the last of 1 tetrahedra");
    expectInputError("OFF\n4 1 0\n", "line 1", "expected an integer for vertex count, got \"OFF\"");
    expectInputError("4 1 0\n", "line 1", "unexpected token after the tetrahedron count");
}

TEST(ZSweepOffReader, RespectsTheLimits) {
    ReadLimits limits;
    limits.maxCells = 1;
    try {
        readZSweepOff("4\n2\n", "small.off", limits);
        FAIL();
    } catch (const InputError &e) {
        EXPECT_STREQ(e.what(), "small.off:line 2: tetrahedron count 2 exceeds the limit 1");
    }
}

} // namespace
} // namespace tetscan

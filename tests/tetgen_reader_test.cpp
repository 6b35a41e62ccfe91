// TetGen .node/.ele reader: both entry files, numbering bases, attributes and regions, 10-node tets,
// CRLF/BOM, and bad input with its messages.
#include "core/error.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace tetscan {
namespace {

TEST(TetGenReader, ReadsNodeAndEleGivenEitherName) {
    for (const char *entry : {"tetgen/cube.node", "tetgen/cube.ele"}) {
        const std::string path = test::testData(entry);
        TetMesh mesh = readTetGen(test::readFile(path), path, test::readFile, {});
        ASSERT_EQ(mesh.vertexCount(), 5u) << entry;
        ASSERT_EQ(mesh.tetCount(), 2u);
        EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
        EXPECT_EQ(mesh.tets[1], (std::array<Index, 4>{0, 2, 1, 4}));
        EXPECT_EQ(mesh.z[4], -1.0);
        ASSERT_EQ(mesh.pointFields.size(), 1u);
        EXPECT_EQ(mesh.pointFields[0].name, "attribute0");
        EXPECT_EQ(mesh.pointFields[0].values[2], 30.0);
        ASSERT_EQ(mesh.cellFields.size(), 1u);
        EXPECT_EQ(mesh.cellFields[0].name, "region");
        EXPECT_EQ(mesh.cellFields[0].association, FieldAssociation::Cell);
        EXPECT_EQ(mesh.cellFields[0].values, (std::vector<double>{7, 8}));
        EXPECT_EQ(mesh.source.format, "TetGen");
    }
}

TEST(TetGenReader, ReadsZeroBasedTenNodeTetrahedraWithCrlfAndBom) {
    const std::string path = test::testData("tetgen/quadratic.node");
    TetMesh mesh = readTetGen(test::readFile(path), path, test::readFile, {});
    ASSERT_EQ(mesh.tetCount(), 1u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.x[1], 1.0);
    EXPECT_TRUE(mesh.pointFields.empty());
}

// Bad input: the .node and .ele content come from a map, so each case names its own files.
void expectInputError(const std::string &node, const std::string &ele, const std::string &where,
                      const std::string &what) {
    std::map<std::string, std::string> files{{"m.node", node}, {"m.ele", ele}};
    FileLoader loader = [&](const std::string &p) {
        if (!files.count(p)) throw InputError(p, "", "no such file");
        return files[p];
    };
    try {
        readTetGen(node, "m.node", loader, {});
        FAIL() << "no InputError; expected " << what;
    } catch (const InputError &e) {
        EXPECT_NE(std::string(e.what()).find(where + ": "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

TEST(TetGenReader, RejectsBadInput) {
    const std::string node = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
    const std::string ele = "1 4 0\n1 1 2 3 4\n";
    expectInputError("", ele, "m.node:line 1", "empty file");
    expectInputError(node, "", "m.ele:line 1", "empty file");
    expectInputError("40 3 0 0\n1 0 0 0\n", ele, "m.node:line 2", "header says 40 points of 4 values");
    expectInputError(node, "9 4 0\n1 1 2 3 4\n", "m.ele:line 2", "header says 9 tetrahedra of 5 values");
    expectInputError("2147483648 3 0 0\n", ele, "m.node:line 1", "point count 2147483648 exceeds the limit");
    expectInputError("-1 3 0 0\n", ele, "m.node:line 1", "point count is negative: -1");
    expectInputError("4 2 0 0\n", ele, "m.node:line 1", "dimension is 2, only 3 is supported");
    expectInputError(node, "1 8 0\n1 1 2 3 4 1 2 3 4\n", "m.ele:line 1", "nodes per tetrahedron is 8, expected 4 or 10");
    expectInputError("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1\n4 0 0 1 # padding\n", ele, "m.node:line 4",
                     "point row 2 has 3 values, expected 4");
    expectInputError(node, "1 4 0\n1 1 2 3 # padding the row\n", "m.ele:line 2", "tetrahedron row 0 has 4 values, expected 5");
    expectInputError(node, "1 4 0\n1 1 2 3 5\n", "m.ele:line 2", "point index 5 in tetrahedron 1 is out of range [1, 5)");
    expectInputError(node, "1 4 0\n1 1 -2 3 4\n", "m.ele:line 2", "point index -2 in tetrahedron 1 is out of range");
    expectInputError(node, "1 4 0\n1 0 2 3 4\n", "m.ele:line 2", "point index 0 in tetrahedron 1 of a 1-based mesh");
    expectInputError("4 3 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 0\n4 0 0 1\n", ele, "m.node:line 3",
                     "point index 0 in a 1-based file");
    expectInputError("4 3 0 0\n1 0 0 0\n2 1 nan 0\n3 0 1 0\n4 0 0 1\n", ele, "m.node:line 3", "the y of a point is not finite");
    expectInputError("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 one 0\n4 0 0 1\n", ele, "m.node:line 4",
                     "expected a number for the y of a point, got \"one\"");
    expectInputError(node + "5 1 1 1\n", ele, "m.node:line 6", "unexpected data after the last of 4 points");
    expectInputError(node, "", "m.ele:line 1", "empty file");
    try {
        readTetGen(node, "lonely.node", [](const std::string &p) -> std::string { throw InputError(p, "", "no such file"); }, {});
        FAIL();
    } catch (const InputError &e) {
        EXPECT_STREQ(e.what(), "lonely.ele: no such file");
    }
}

} // namespace
} // namespace tetscan

// Gmsh reader: the same mixed mesh in MSH 2.2 and 4.1, ASCII and binary, both byte orders (written by
// tools/make_test_meshes.py), and bad input with its messages.
#include "core/error.h"
#include "mesh/face_table.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace tetscan {
namespace {

void expectInputError(const std::string &content, const std::string &where, const std::string &what) {
    test::expectInputError([&] { readGmsh(content, "bad.msh", {}); }, "bad.msh:" + where, what);
}

const Field *findIn(const std::vector<Field> &fields, const std::string &name) {
    for (const Field &f : fields)
        if (f.name == name) return &f;
    return nullptr;
}

TEST(GmshReader, ReadsTheMixedMeshInEveryEncoding) {
    for (const char *name : {"mesh22_ascii.msh", "mesh22_binary.msh", "mesh22_binary_be.msh", "mesh41_ascii.msh",
                             "mesh41_binary.msh", "mesh41_binary_be.msh"}) {
        SCOPED_TRACE(name);
        const std::string path = test::testData(std::string("gmsh/") + name);
        TetMesh mesh = readGmsh(test::readFile(path), path, {});
        ASSERT_EQ(mesh.vertexCount(), 15u);
        // Hexahedron 5 or 6, prism 3, pyramid 2, tetrahedron 1; the triangle is skipped.
        EXPECT_EQ(mesh.source.inputCells, 4u);
        double volume = 0;
        std::vector<int8_t> signs;
        for (const auto &t : mesh.tets) {
            const double d = orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                               mesh.position(t[3]));
            EXPECT_GT(d, 0); // Gmsh's corner orders equal VTK's, so positive cells give positive tets
            volume += d / 6;
            signs.push_back(1);
        }
        // 1 (hexahedron) + 1/2 (prism) + 1/3 (pyramid) + 1/6 (tetrahedron) = 2. The dets are small integers
        // (exact); only the divisions by 6 round, one ulp each over 11 tetrahedra.
        EXPECT_NEAR(volume, 2.0, 16 * 2.2e-16 * 2.0);
        FaceTableDefects defects;
        FaceTable table = buildFaceTable(mesh, signs, &defects);
        EXPECT_TRUE(defects.ok());
        // Outer surface: hexahedron 4 free sides (8), pyramid 4, prism 2 triangles + 2 quads (6), tetrahedron 4.
        EXPECT_EQ(table.boundaryCount(), 22u);
        // Nodes were written in reverse order with sparse tags; the file order is kept.
        EXPECT_EQ(mesh.x[0], 5.0);
        EXPECT_EQ(mesh.z[0], 6.0);
        const Field *temperature = findIn(mesh.pointFields, "temperature");
        ASSERT_NE(temperature, nullptr);
        for (size_t v = 0; v < mesh.vertexCount(); ++v)
            EXPECT_EQ(temperature->values[v], mesh.x[v] + 2 * mesh.y[v] + 3 * mesh.z[v]);
        const Field *velocity = findIn(mesh.cellFields, "velocity");
        ASSERT_NE(velocity, nullptr);
        ASSERT_EQ(velocity->components, 3);
        ASSERT_EQ(velocity->count(), mesh.tetCount());
        // The last tetrahedron is element 5's; the first ones are the hexahedron's (element 2).
        EXPECT_EQ(velocity->values[3 * (mesh.tetCount() - 1)], 5.0);
        EXPECT_EQ(velocity->values[0], 2.0);
        EXPECT_EQ(velocity->values[2], 1.0);
    }
}


const std::string kHeader22 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
const std::string kNodes22 = "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n";

TEST(GmshReader, AcceptsCrlfAndBom) {
    std::string text = "\xEF\xBB\xBF" + kHeader22 + kNodes22 + "$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n";
    std::string crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    TetMesh mesh = readGmsh(crlf, "crlf.msh", {});
    ASSERT_EQ(mesh.tetCount(), 1u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
}

TEST(GmshReader, RejectsBadInput) {
    const std::string tet = "$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n";
    expectInputError("", "line 1", "empty file: expected $MeshFormat");
    expectInputError("$Mesh\n", "line 1", "not a Gmsh file: expected $MeshFormat");
    expectInputError("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", "line 2", "MSH version 3.000000 is not supported");
    expectInputError("$MeshFormat\n2.2 0 4\n$EndMeshFormat\n", "line 2", "data size 4 is not supported");
    // Counts larger than the data, absurd counts, negative counts.
    expectInputError(kHeader22 + "$Nodes\n400\n1 0 0 0\n$EndNodes\n", "line 5",
                     "node count 400 needs at least 3200 bytes, but only");
    expectInputError(kHeader22 + "$Nodes\n2147483648\n", "line 5", "node count 2147483648 exceeds the limit");
    expectInputError(kHeader22 + "$Nodes\n-5\n", "line 5", "node count is negative: -5");
    expectInputError(kHeader22 + kNodes22 + "$Elements\n9000\n1 4 0 1 2 3 4\n$EndElements\n", "line 12",
                     "element count 9000 needs at least 54000 bytes");
    // Truncated mid-record.
    expectInputError(kHeader22 + "$Nodes\n2\n1 0 0 0\n2 1 0   \n", "line 8", "unexpected end of file, expected z of a node");
    // Node tags out of range (not in $Nodes), negative, 0 (tags are 1-based); duplicate tags.
    expectInputError(kHeader22 + kNodes22 + "$Elements\n1\n1 4 0 1 2 3 9\n$EndElements\n", "line 13",
                     "element 1 uses node tag 9, which is not in $Nodes");
    expectInputError(kHeader22 + kNodes22 + "$Elements\n1\n1 4 0 1 2 -3 4\n$EndElements\n", "line 13",
                     "node tag -3 in element 1");
    expectInputError(kHeader22 + "$Nodes\n1\n0 0 0 0\n$EndNodes\n" + tet, "line 6", "node tag 0 (tags start at 1)");
    expectInputError(kHeader22 + "$Nodes\n2\n1 0 0 0\n1 1 0 0\n$EndNodes\n", "line 8", "node tag 1 appears twice in $Nodes");
    // NaN/Inf coordinates, non-numeric tokens, unknown element types.
    expectInputError(kHeader22 + "$Nodes\n1\n1 0 inf 0\n$EndNodes\n", "line 6", "node 1 has a non-finite coordinate");
    expectInputError(kHeader22 + "$Nodes\n1\n1 0 zero 0\n$EndNodes\n", "line 6",
                     "expected a number for y of a node, got \"zero\"");
    expectInputError(kHeader22 + kNodes22 + "$Elements\n1\n1 77 0 1 2 3 4\n$EndElements\n", "line 13",
                     "unknown element type 77");
    // Wrong number of values in a data section.
    expectInputError(kHeader22 + kNodes22 + tet + "$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n5\n1 0\n$EndNodeData\n",
                     "line 23", "$NodeData has 5 values, more than the 4 nodes");
    expectInputError(kHeader22 + kNodes22 + tet + "$NodeData\n1\n\"t\"\n1\n0\n3\n0\n2\n1\n1 0 0\n$EndNodeData\n",
                     "line 23", "a field has 2 components; Gmsh allows 1, 3 or 9");
    expectInputError(kHeader22 + kNodes22 + tet + "$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n2\n1 0\n2 0 7\n$EndNodeData\n",
                     "line 25", "expected $EndNodeData, got \"7\"");
    expectInputError(kHeader22 + kNodes22 + tet + "$ElementData\n1\n\"e\"\n1\n0\n3\n0\n1\n1\n8 0\n$EndElementData\n",
                     "line 24", "$ElementData refers to tag 8, which is not in $Elements");
    // Missing sections, unclosed sections.
    expectInputError(kHeader22 + tet, "line 4", "$Elements before $Nodes");
    expectInputError(kHeader22 + kNodes22, "line 11", "no $Elements section");
    expectInputError(kHeader22 + "$Comments\nhello\n", "line 4", "section $Comments has no $EndComments");

    // Binary: a byte-order int that is not 1, a truncated block, counts beyond the bytes left.
    expectInputError(std::string("$MeshFormat\n2.2 1 8\n\x02\0\0\0\n$EndMeshFormat\n", 40), "byte 20",
                     "the binary byte-order int is neither 1 little-endian nor 1 big-endian");
    const std::string bin22 = test::readFile(test::testData("gmsh/mesh22_binary.msh"));
    const size_t nodesAt = bin22.find("$Nodes\n15\n") + 7;
    expectInputError(bin22.substr(0, nodesAt + 100), "byte " + std::to_string(nodesAt + 2),
                     "node count 15 needs at least 420 bytes, but only 98 remain");
    const size_t elementsAt = bin22.find("$Elements\n5\n") + 12;
    expectInputError(bin22.substr(0, elementsAt + 70), "byte " + std::to_string(elementsAt + 48),
                     "element block: 1 entries of 44 bytes need more than the 22 bytes left");
    std::string many = bin22;
    many.replace(many.find("$Nodes\n15\n"), 10, "$Nodes\n900000\n");
    expectInputError(many, "byte", "node count 900000 needs at least 25200000 bytes");
    const std::string bin41 = test::readFile(test::testData("gmsh/mesh41_binary.msh"));
    std::string hugeBlock = bin41;
    const size_t elements41At = bin41.find("$Elements\n") + 10;
    // The first element block's count (after 4 size_t and 3 int) set to 2^62.
    const uint64_t huge = uint64_t(1) << 62;
    hugeBlock.replace(elements41At + 32 + 12, 8, std::string(reinterpret_cast<const char *>(&huge), 8));
    expectInputError(hugeBlock, "byte", "element blocks hold more elements than the 5 in the $Elements header");
}

} // namespace
} // namespace tetscan

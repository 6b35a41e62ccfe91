// VTK legacy reader: ASCII and BINARY files, any section order, the 5.1 cell layout, quadratic and
// split cells, the real datasets, and every kind of bad input (the message names file, line/byte, problem).
#include "core/error.h"
#include "core/vec3.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace tetscan {
namespace {

const std::string kTwoTets = R"(# vtk DataFile Version 3.0
two tetrahedra
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 5 float
0 0 0  1 0 0  0 1 0
0 0 1  1 1 1
CELLS 2 10
4 0 1 2 3
4 1 2 3 4
CELL_TYPES 2
10
10
POINT_DATA 5
SCALARS temperature double 1
LOOKUP_TABLE default
0 1 2 3 6
)";

// Expects readVtkLegacy to throw an InputError whose message is "name:where: ..." and contains `what`.
void expectError(const std::string &content, const std::string &where, const std::string &what) {
    try {
        readVtkLegacy(content, "bad.vtk", ReadLimits{});
        ADD_FAILURE() << "no error; expected " << what;
    } catch (const InputError &e) {
        EXPECT_EQ(e.file(), "bad.vtk");
        EXPECT_EQ(e.where(), where) << e.what();
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

// The two-tet mesh of tests/data/vtk/two_tets_*.vtk, in any encoding.
void expectTwoTets(const TetMesh &mesh, bool withVelocityAndMaterial) {
    ASSERT_EQ(mesh.vertexCount(), 5u);
    ASSERT_EQ(mesh.tetCount(), 2u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.tets[1], (std::array<Index, 4>{1, 2, 3, 4}));
    EXPECT_EQ(mesh.position(4).x, 1.0);
    EXPECT_EQ(mesh.position(3).z, 1.0);
    const Field *t = mesh.findField("");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->name, "temperature");
    ASSERT_EQ(t->count(), 5u);
    for (Index v = 0; v < 5; ++v) {
        Vec3 p = mesh.position(v);
        EXPECT_DOUBLE_EQ(t->values[v], p.x + 2 * p.y + 3 * p.z);
    }
    if (!withVelocityAndMaterial) return;
    const Field *vel = mesh.findField("velocity");
    ASSERT_NE(vel, nullptr);
    EXPECT_EQ(vel->components, 3);
    EXPECT_DOUBLE_EQ(vel->scalar(4), std::sqrt(1.0 + 1.0 + 4.0));
    const Field *mat = mesh.findField("material");
    ASSERT_NE(mat, nullptr);
    EXPECT_EQ(mat->association, FieldAssociation::Cell);
    EXPECT_EQ(mat->values, (std::vector<double>{7, 9}));
}

bool hasNote(const TetMesh &mesh, const std::string &text) {
    for (const std::string &n : mesh.source.notes)
        if (n.find(text) != std::string::npos) return true;
    return false;
}

TEST(VtkLegacyReader, ReadsAsciiFile) {
    TetMesh mesh = readMesh(test::testData("vtk/two_tets_ascii.vtk"));
    expectTwoTets(mesh, true);
    EXPECT_EQ(mesh.source.format, "VTK legacy");
    EXPECT_EQ(mesh.source.encoding, "ASCII");
    EXPECT_EQ(mesh.source.inputCells, 2u);
    EXPECT_FALSE(mesh.source.gzipped);
}

TEST(VtkLegacyReader, ReadsBigEndianBinaryFile) {
    TetMesh mesh = readMesh(test::testData("vtk/two_tets_binary.vtk"));
    expectTwoTets(mesh, true);
    EXPECT_EQ(mesh.source.encoding, "BINARY big-endian");
    EXPECT_EQ(mesh.pointFields[0].sourceType, "double");
}

TEST(VtkLegacyReader, ReadsFieldBlockBeforePoints) {
    TetMesh mesh = readMesh(test::testData("vtk/two_tets_binary_field_first.vtk"));
    expectTwoTets(mesh, true);
    EXPECT_TRUE(hasNote(mesh, "FIELD block before POINTS"));
    EXPECT_TRUE(hasNote(mesh, "TimeValue (1 x 1 double) = 2.5"));
}

TEST(VtkLegacyReader, ReadsVtk51OffsetsConnectivityLayout) {
    TetMesh mesh = readMesh(test::testData("vtk/two_tets_binary_51.vtk"));
    expectTwoTets(mesh, false);
    EXPECT_TRUE(hasNote(mesh, "VTK 5.1 cell layout"));
    EXPECT_TRUE(hasNote(mesh, "file version 5.1"));
}

TEST(VtkLegacyReader, ReadsVtk51LayoutInAscii) {
    std::string s = test::replaced(kTwoTets, "CELLS 2 10\n4 0 1 2 3\n4 1 2 3 4\n",
                             "CELLS 3 8\nOFFSETS vtktypeint64\n0 4 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 1 2 3 4\n");
    expectTwoTets(readVtkLegacy(s, "a.vtk", {}), false);
}

TEST(VtkLegacyReader, AcceptsSectionsInAnyOrderAndSkipsUnusedAttributes) {
    TetMesh mesh = readMesh(test::testData("vtk/all_sections_ascii.vtk"));
    ASSERT_EQ(mesh.tetCount(), 2u);
    // The first SCALARS array is the default field even though NORMALS and FIELD arrays came first.
    ASSERT_EQ(mesh.pointFields.size(), 4u);
    EXPECT_EQ(mesh.pointFields[0].name, "temperature");
    EXPECT_EQ(mesh.pointFields[0].values, (std::vector<double>{-5, 0, 5, 10, 15}));
    EXPECT_EQ(mesh.pointFields[1].name, "normals");
    EXPECT_EQ(mesh.pointFields[2].name, "pressure kPa"); // %20 decoded
    EXPECT_EQ(mesh.pointFields[2].values, (std::vector<double>{10, 20, 30, 40, 250}));
    EXPECT_EQ(mesh.pointFields[3].name, "pair");
    EXPECT_EQ(mesh.pointFields[3].components, 2);
    EXPECT_EQ(mesh.pointFields[3].values[9], 10.0);
    ASSERT_EQ(mesh.cellFields.size(), 2u);
    EXPECT_EQ(mesh.cellFields[0].name, "material");
    EXPECT_EQ(mesh.cellFields[1].name, "id");
    EXPECT_EQ(mesh.cellFields[1].values, (std::vector<double>{100, 200}));
    for (const char *skipped : {"TEXTURE_COORDINATES uv", "LOOKUP_TABLE custom", "TENSORS stress", "COLOR_SCALARS rgb"})
        EXPECT_TRUE(hasNote(mesh, std::string("skipped ") + skipped)) << skipped;
    EXPECT_TRUE(hasNote(mesh, "Names with spaces (1 x 2 float) = 1 2"));
}

TEST(VtkLegacyReader, QuadraticTetraUsesItsCornerNodes) {
    TetMesh mesh = readMesh(test::testData("vtk/quadratic_tetra_ascii.vtk"));
    ASSERT_EQ(mesh.tetCount(), 1u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.vertexCount(), 10u);
    EXPECT_TRUE(hasNote(mesh, "4 corner nodes of 1 quadratic"));
}

// Hexahedron, voxel, wedge and pyramid go through cell_split.h: each cell's tetrahedra are positively
// oriented and fill exactly its volume, and the cell field is repeated for each of them.
TEST(VtkLegacyReader, SplitsHexahedraVoxelsWedgesAndPyramids) {
    TetMesh mesh = readMesh(test::testData("vtk/mixed_cells_ascii.vtk"));
    EXPECT_EQ(mesh.source.inputCells, 5u);
    const Field *id = mesh.findField("cellId");
    ASSERT_NE(id, nullptr);
    ASSERT_EQ(id->count(), mesh.tetCount());
    std::map<int, int> tetsPerCell;
    std::map<int, double> volumePerCell;
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        const auto &v = mesh.tets[t];
        double det = orientDeterminant(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3]));
        EXPECT_GT(det, 0) << "tet " << t;
        int cell = int(id->values[t]);
        ++tetsPerCell[cell];
        volumePerCell[cell] += det / 6;
    }
    EXPECT_GE(tetsPerCell[0], 5);
    EXPECT_LE(tetsPerCell[0], 6);
    EXPECT_GE(tetsPerCell[1], 5);
    EXPECT_LE(tetsPerCell[1], 6);
    EXPECT_EQ(tetsPerCell[2], 3);
    EXPECT_EQ(tetsPerCell[3], 2);
    EXPECT_EQ(tetsPerCell[4], 1);
    // Volumes of unit cube, unit voxel, half-cube wedge, unit-base pyramid of height 1, tetra: exact in binary
    // up to the rounding of a few additions (1e-12 is far above it, far below any split error).
    EXPECT_NEAR(volumePerCell[0], 1.0, 1e-12);
    EXPECT_NEAR(volumePerCell[1], 1.0, 1e-12);
    EXPECT_NEAR(volumePerCell[2], 0.5, 1e-12);
    EXPECT_NEAR(volumePerCell[3], 1.0 / 3, 1e-12);
    EXPECT_NEAR(volumePerCell[4], 1.0 / 6, 1e-12);
    EXPECT_TRUE(hasNote(mesh, "split 1 hexahedra, 1 voxels, 1 wedges, 1 pyramids into"));
}

TEST(VtkLegacyReader, AcceptsCrlfLineEndingsAndUtf8Bom) {
    std::string crlf;
    for (char c : kTwoTets) {
        if (c == '\n') crlf += '\r';
        crlf += c;
    }
    expectTwoTets(readVtkLegacy("\xEF\xBB\xBF" + crlf, "crlf.vtk", {}), false);
}

TEST(VtkLegacyReader, AcceptsCrlfHeaderLinesInBinaryFile) {
    std::string bytes = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    // Header lines end with CRLF; the binary data still starts right after each LF.
    std::string converted;
    size_t lineStart = 0;
    for (const char *header : {"# vtk DataFile Version 3.0\n", "tetscan binary test\n", "BINARY\n", "DATASET UNSTRUCTURED_GRID\n"}) {
        ASSERT_EQ(bytes.compare(lineStart, std::strlen(header), header), 0);
        converted += std::string(header, std::strlen(header) - 1) + "\r\n";
        lineStart += std::strlen(header);
    }
    converted += bytes.substr(lineStart);
    expectTwoTets(readVtkLegacy(converted, "crlf.vtk", {}), true);
}

TEST(VtkLegacyReader, ReadsGzippedFile) {
    TetMesh mesh = readMesh(test::testData("vtk/two_tets_ascii.vtk.gz"));
    expectTwoTets(mesh, true);
    EXPECT_TRUE(mesh.source.gzipped);
}

TEST(VtkLegacyReader, RejectsEmptyFile) {
    expectError("", "line 1", "the file is empty");
    expectError("\xEF\xBB\xBF", "line 1", "the file is empty");
}

TEST(VtkLegacyReader, RejectsOtherHeadersAndDatasets) {
    expectError("hello\n", "line 1", "first line must start with \"# vtk DataFile Version\"");
    expectError(test::replaced(kTwoTets, "ASCII", "TEXT"), "line 3", "expected ASCII or BINARY");
    expectError(test::replaced(kTwoTets, "UNSTRUCTURED_GRID", "POLYDATA"), "line 4", "DATASET POLYDATA is not supported");
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS 5 bit"), "line 5", "data type bit is not supported");
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS 5 quaternion"), "line 5", "unknown data type \"quaternion\"");
    expectError(kTwoTets + "BOGUS 1\n", "line 18", "unknown keyword \"BOGUS\"");
}

TEST(VtkLegacyReader, RejectsHeaderCountsLargerThanTheData) {
    // ASCII: the sixth point runs into the next keyword.
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS 6 float"), "line 8",
                "expected a number for point coordinate, got \"CELLS\"");
    // ASCII at the end of the file.
    expectError(test::replaced(kTwoTets, "0 1 2 3 6\n", "0 1 2 3\n"), "line 18", "unexpected end of file, expected SCALARS value");
    // BINARY: checked against the bytes left before reading.
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    std::string more = test::replaced(bin, "POINTS 5 float", "POINTS 50 float");
    expectError(more, "byte " + std::to_string(more.find("POINTS 50 float\n") + 16), "file is truncated: POINTS needs 600 bytes");
}

TEST(VtkLegacyReader, RejectsAbsurdCountsBeforeAllocating) {
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS 2147483648 float"), "line 5",
                "point count 2147483648 exceeds the limit 2147483647");
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS -5 float"), "line 5", "point count is negative: -5");
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS 99999999999999999999 float"), "line 5", "out of range");
    // Within the limits but far more than the file can hold: rejected without allocating 16 GB.
    expectError(test::replaced(kTwoTets, "CELLS 2 10", "CELLS 2 2000000000"), "line 8",
                "declares 2000000000 values but the rest of the file holds at most");
    expectError(test::replaced(kTwoTets, "CELLS 2 10", "CELLS 2147483648 10"), "line 8", "cell count 2147483648 exceeds the limit");
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    std::string huge = test::replaced(bin, "CELLS 2 10", "CELLS 2 2000000000");
    expectError(huge, "byte " + std::to_string(huge.find("CELLS 2 2000000000\n") + 19),
                "file is truncated: CELLS needs 8000000000 bytes");
}

TEST(VtkLegacyReader, RejectsByteCountsThatOverflow) {
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary_field_first.vtk"));
    // 2^30 components x 2^33 tuples x 8 bytes = 2^66.
    expectError(test::replaced(bin, "TimeValue 1 1 double", "TimeValue 1073741824 8589934592 double"), "line 6",
                "overflow a 64-bit byte count");
    // 2^33 x 2^33 values overflow before the type size is applied.
    expectError(test::replaced(kTwoTets, "POINT_DATA 5\n", "FIELD f 1\na 8589934592 8589934592 float\nPOINT_DATA 5\n"), "line 15",
                "components x tuples overflows");
}

TEST(VtkLegacyReader, RejectsTruncatedFiles) {
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    size_t cells = bin.find("CELLS 2 10\n") + 11;
    expectError(bin.substr(0, cells + 13), "byte " + std::to_string(cells), "file is truncated: CELLS needs 40 bytes, 13 remain");
    // ASCII: a count larger than the text left is caught before reading; a cut inside the last record after.
    expectError(kTwoTets.substr(0, kTwoTets.find("4 1 2") + 4), "line 8",
                "CELLS declares 10 values but the rest of the file holds at most 8");
    expectError(kTwoTets.substr(0, kTwoTets.find("3 6\n") + 2), "line 17", "unexpected end of file, expected SCALARS value");
    expectError(kTwoTets.substr(0, kTwoTets.find("CELL_TYPES")), "", "the file has no cell types");
}

TEST(VtkLegacyReader, RejectsIndicesOutOfRangeOrNegative) {
    expectError(test::replaced(kTwoTets, "4 1 2 3 4", "4 1 2 3 5"), "line 10", "cell 1 refers to point 5, but there are only 5 points");
    expectError(test::replaced(kTwoTets, "4 1 2 3 4", "4 1 -2 3 4"), "line 10", "cell 1 refers to point -2, a negative index");
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    size_t data = bin.find("CELLS 2 10\n") + 11;
    std::string bad = bin;
    bad[data + 4 * 9 + 3] = 9; // the last index of cell 1 (big-endian int32) becomes 9
    expectError(bad, "byte " + std::to_string(data + 36), "cell 1 refers to point 9, but there are only 5 points");
    // CELLS before POINTS: checked once the points are known.
    std::string late = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nCELLS 1 5\n4 0 1 2 7\n"
                       "CELL_TYPES 1\n10\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n";
    expectError(late, "line 6", "cell 0 refers to point 7, but there are only 4 points");
}

TEST(VtkLegacyReader, RejectsNonFiniteCoordinates) {
    expectError(test::replaced(kTwoTets, "0 0 1  1 1 1", "0 0 1  nan 1 1"), "line 7", "point coordinate is not finite");
    expectError(test::replaced(kTwoTets, "0 0 1  1 1 1", "0 0 1  1 inf 1"), "line 7", "point coordinate is not finite");
    std::string bin = test::readFile(test::testData("vtk/two_tets_binary.vtk"));
    size_t data = bin.find("POINTS 5 float\n") + 15;
    std::string bad = bin;
    const char nanBits[4] = {'\x7f', '\xc0', 0, 0}; // big-endian float NaN
    std::memcpy(&bad[data + 4 * 4], nanBits, 4);    // y of point 1
    expectError(bad, "byte " + std::to_string(data + 16), "coordinate 1 of point 1 is not finite");
}

TEST(VtkLegacyReader, RejectsNonNumericTokens) {
    expectError(test::replaced(kTwoTets, "0 1 0\n", "0 one 0\n"), "line 6", "expected a number for point coordinate, got \"one\"");
    expectError(test::replaced(kTwoTets, "4 0 1 2 3", "4 0 1 x 3"), "line 9", "expected an integer for point index, got \"x\"");
    expectError(test::replaced(kTwoTets, "POINTS 5 float", "POINTS five float"), "line 5",
                "expected an integer for the point count, got \"five\"");
}

TEST(VtkLegacyReader, RejectsCellTypesThatCannotBecomeTetrahedra) {
    expectError(test::replaced(kTwoTets, "10\n10\n", "10\n99\n"), "line 12", "cell 1 has unknown VTK cell type 99");
    expectError(test::replaced(test::replaced(test::replaced(kTwoTets, "10\n10\n", "10\n5\n"), "4 1 2 3 4", "3 1 2 3"), "CELLS 2 10", "CELLS 2 9"),
                "line 12",
                "cell 1 has VTK type 5 (triangle), which cannot be split into tetrahedra");
    expectError(test::replaced(kTwoTets, "10\n10\n", "10\n300\n"), "line 13", "cell type 1 is 300, outside [0, 255]");
    expectError(test::replaced(kTwoTets, "CELLS 2 10\n4 0 1 2 3", "CELLS 2 9\n3 0 1 2"), "line 9",
                "cell 0 (tetra) has 3 points, expected 4");
    expectError(test::replaced(kTwoTets, "CELL_TYPES 2\n10\n10\n", "CELL_TYPES 1\n10\n"), "line 12",
                "there are 1 cell types but 2 cells");
}

TEST(VtkLegacyReader, RejectsWrongNumberOfScalars) {
    expectError(test::replaced(kTwoTets, "POINT_DATA 5\nSCALARS temperature double 1\nLOOKUP_TABLE default\n0 1 2 3 6",
                         "POINT_DATA 4\nSCALARS temperature double 1\nLOOKUP_TABLE default\n0 1 2 3"),
                "line 17", "array \"temperature\" has 4 values but there are 5 points");
    expectError(kTwoTets + "CELL_DATA 3\nSCALARS m int\nLOOKUP_TABLE default\n1 2 3\n", "line 21",
                "array \"m\" has 3 values but there are 2 cells");
    expectError(test::replaced(kTwoTets, "0 1 2 3 6", "0 1 2 3 6 7"), "line 17", "unknown keyword \"7\"");
}

TEST(VtkLegacyReader, RejectsInconsistentCellLists) {
    expectError(test::replaced(kTwoTets, "CELLS 2 10", "CELLS 2 11"), "line 10", "the cell list size is 11 but the 2 cells use 10");
    expectError(test::replaced(kTwoTets, "CELLS 2 10\n4 0 1 2 3", "CELLS 2 10\n9 0 1 2 3"), "line 9",
                "cell 0 has 9 points; the cell list size leaves room for 8");
}

TEST(VtkLegacyReader, ReadsPostWithFieldFirst) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh mesh = readMesh(test::sharedData("vtkdata_post_small/post.vtk"));
    EXPECT_EQ(mesh.vertexCount(), 2288u);
    EXPECT_EQ(mesh.tetCount(), 8750u);
    const Field *p = mesh.findField("");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->name, "Pressure");
    auto [lo, hi] = std::minmax_element(p->values.begin(), p->values.end());
    // SOURCE.md gives the range to 6 significant digits.
    EXPECT_NEAR(*lo, 0.355368, 5e-7);
    EXPECT_NEAR(*hi, 1.64124, 5e-6);
    EXPECT_TRUE(hasNote(mesh, "FIELD block before POINTS"));
    EXPECT_TRUE(hasNote(mesh, "Properties (4 x 1 float) = 1 1 1000 46"));
    EXPECT_EQ(mesh.source.encoding, "BINARY big-endian");
}

TEST(VtkLegacyReader, ReadsBluntFin) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh mesh = readMesh(test::sharedData("bluntfin/bluntfin_tets.vtk"));
    EXPECT_EQ(mesh.vertexCount(), 40960u);
    EXPECT_EQ(mesh.tetCount(), 187395u);
    const Field *d = mesh.findField("");
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->name, "Density");
    auto [lo, hi] = std::minmax_element(d->values.begin(), d->values.end());
    // SOURCE.md gives 4-5 significant digits.
    EXPECT_NEAR(*lo, 0.1926, 5e-5);
    EXPECT_NEAR(*hi, 4.9775, 5e-5);
    const Field *m = mesh.findField("Momentum");
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->components, 3);
    double maxMagnitude = 0;
    for (size_t i = 0; i < m->count(); ++i) maxMagnitude = std::max(maxMagnitude, m->scalar(i));
    EXPECT_NEAR(maxMagnitude, 6.25568, 5e-5);
    ASSERT_NE(mesh.findField("StagnationEnergy"), nullptr);
    BBox b = mesh.bounds();
    EXPECT_NEAR(b.lo.x, -7.81575, 5e-5);
    EXPECT_NEAR(b.hi.x, 14.3622, 5e-4);
}

TEST(VtkLegacyReader, ReadsComb) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh mesh = readMesh(test::sharedData("comb/comb_tets.vtk"));
    EXPECT_EQ(mesh.vertexCount(), 47025u);
    EXPECT_EQ(mesh.tetCount(), 215040u);
    const Field *d = mesh.findField("");
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->name, "Density");
    auto [lo, hi] = std::minmax_element(d->values.begin(), d->values.end());
    EXPECT_NEAR(*lo, 0.197813, 5e-7);
    EXPECT_NEAR(*hi, 0.710419, 5e-7);
}

} // namespace
} // namespace tetscan

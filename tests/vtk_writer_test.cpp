// Tests of the VTK legacy writer: the exact ASCII layout, the big-endian binary layout, exact round trips
// through the project's reader (readMesh) in both encodings, atomic writes, and rejected meshes.
#include "core/error.h"
#include "mesh/mesh_generators.h"
#include "mesh/mesh_reader.h"
#include "mesh/vtk_writer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

using namespace tetscan;
namespace fs = std::filesystem;

namespace {

Field makeField(const std::string &name, FieldAssociation association, int components, size_t entities, double scale) {
    Field f;
    f.name = name;
    f.association = association;
    f.components = components;
    for (size_t i = 0; i < entities * size_t(components); ++i)
        f.values.push_back(scale * std::sin(double(i) * 0.7 + 0.1) * std::pow(10.0, double(i % 7) - 3));
    return f;
}

// A mesh exercising every field kind: SCALARS, VECTORS, FIELD arrays of 2 and 9 components, for points
// and cells, plus awkward values (denormal, huge, negative zero) and a name with a space.
TetMesh richMesh() {
    TetMesh m = jitteredGrid(3, 2, 2, 0.02, 99, {1e5, -2.5, 0.125}, {0.1, 0.3, 0.7});
    const size_t nv = m.vertexCount(), nt = m.tetCount();
    m.pointFields.push_back(makeField("velocity", FieldAssociation::Point, 3, nv, 2.0));
    m.pointFields.push_back(makeField("uv", FieldAssociation::Point, 2, nv, 1.0));
    m.pointFields.push_back(makeField("stress tensor", FieldAssociation::Point, 9, nv, 3.0));
    m.cellFields.push_back(makeField("pressure", FieldAssociation::Cell, 1, nt, 5.0));
    m.cellFields.push_back(makeField("flux", FieldAssociation::Cell, 3, nt, 7.0));
    m.cellFields.push_back(makeField("four", FieldAssociation::Cell, 4, nt, 1.0));
    m.pointFields[0].values[0] = std::numeric_limits<double>::denorm_min();
    m.pointFields[0].values[1] = -0.0;
    m.pointFields[0].values[2] = 1.7976931348623157e308;
    return m;
}

const Field *findIn(const std::vector<Field> &fields, const std::string &name) {
    for (const Field &f : fields)
        if (f.name == name) return &f;
    return nullptr;
}

void expectSameBits(const std::vector<double> &a, const std::vector<double> &b, const std::string &what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i)
        ASSERT_EQ(std::memcmp(&a[i], &b[i], sizeof(double)), 0) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
}

void expectRoundTrip(const TetMesh &original, const TetMesh &read) {
    expectSameBits(original.x, read.x, "x");
    expectSameBits(original.y, read.y, "y");
    expectSameBits(original.z, read.z, "z");
    ASSERT_EQ(original.tets, read.tets);
    ASSERT_EQ(read.pointFields.size(), original.pointFields.size());
    ASSERT_EQ(read.cellFields.size(), original.cellFields.size());
    for (const Field &f : original.pointFields) {
        const Field *g = findIn(read.pointFields, f.name);
        ASSERT_NE(g, nullptr) << "point field '" << f.name << "' missing";
        EXPECT_EQ(g->components, f.components) << f.name;
        EXPECT_EQ(g->association, FieldAssociation::Point);
        expectSameBits(f.values, g->values, f.name);
    }
    for (const Field &f : original.cellFields) {
        const Field *g = findIn(read.cellFields, f.name);
        ASSERT_NE(g, nullptr) << "cell field '" << f.name << "' missing";
        EXPECT_EQ(g->components, f.components) << f.name;
        EXPECT_EQ(g->association, FieldAssociation::Cell);
        expectSameBits(f.values, g->values, f.name);
    }
}

std::string errorMessage(const std::function<void()> &f) {
    try {
        f();
    } catch (const Error &e) {
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
        return e.what();
    }
    return "(no exception)";
}

} // namespace

TEST(VtkWriter, AsciiSingleTetrahedronHasTheLegacyLayout) {
    TetMesh m = singleTetrahedron({Vec3{0, 0, 0}, Vec3{1.5, 0, 0}, Vec3{0, 0.1, 0}, Vec3{0, 0, 1}}, {0, 1, 2, 3}, "s");
    Field cell;
    cell.name = "id";
    cell.association = FieldAssociation::Cell;
    cell.values = {7};
    m.cellFields.push_back(cell);
    VtkWriteOptions options;
    options.encoding = VtkEncoding::Ascii;
    options.title = "two\nlines";
    EXPECT_EQ(vtkLegacyBytes(m, options), "# vtk DataFile Version 3.0\n"
                                          "two lines\n"
                                          "ASCII\n"
                                          "DATASET UNSTRUCTURED_GRID\n"
                                          "POINTS 4 double\n"
                                          "0 0 0\n1.5 0 0\n0 0.1 0\n0 0 1\n"
                                          "CELLS 1 5\n"
                                          "4 0 1 2 3\n"
                                          "CELL_TYPES 1\n"
                                          "10\n"
                                          "POINT_DATA 4\n"
                                          "SCALARS s double 1\nLOOKUP_TABLE default\n"
                                          "0\n1\n2\n3\n"
                                          "CELL_DATA 1\n"
                                          "SCALARS id double 1\nLOOKUP_TABLE default\n"
                                          "7\n");
}

TEST(VtkWriter, BinaryIsBigEndianInt32AndFloat64) {
    TetMesh m = singleTetrahedron({Vec3{0.1, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}, {0, 1, 2, 3}, "s");
    const std::string bytes = vtkLegacyBytes(m);
    const std::string pointsHeader = "BINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n";
    const size_t p = bytes.find(pointsHeader);
    ASSERT_NE(p, std::string::npos);
    // 0.1 is 0x3FB999999999999A; big-endian puts 0x3F first.
    const unsigned char expected[8] = {0x3F, 0xB9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9A};
    EXPECT_EQ(std::memcmp(bytes.data() + p + pointsHeader.size(), expected, 8), 0);
    const size_t afterPoints = p + pointsHeader.size() + 4 * 3 * 8;
    EXPECT_EQ(bytes.substr(afterPoints, 11), "\nCELLS 1 5\n");
    // "4 0 1 2 3" as big-endian int32.
    const unsigned char cells[20] = {0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3};
    EXPECT_EQ(std::memcmp(bytes.data() + afterPoints + 11, cells, 20), 0);
    const size_t afterCells = afterPoints + 11 + 20;
    EXPECT_EQ(bytes.substr(afterCells, 14), "\nCELL_TYPES 1\n");
    const unsigned char type[4] = {0, 0, 0, 10};
    EXPECT_EQ(std::memcmp(bytes.data() + afterCells + 14, type, 4), 0);
    EXPECT_EQ(bytes.substr(afterCells + 18), std::string("\nPOINT_DATA 4\nSCALARS s double 1\nLOOKUP_TABLE default\n") +
                                                 std::string("\0\0\0\0\0\0\0\0"
                                                             "\x3F\xF0\0\0\0\0\0\0"
                                                             "\x40\0\0\0\0\0\0\0"
                                                             "\x40\x08\0\0\0\0\0\0\n",
                                                             33));
}

TEST(VtkWriter, NonScalarFieldsGoToOneFieldBlockAndNamesAreEncoded) {
    TetMesh m = richMesh();
    VtkWriteOptions ascii;
    ascii.encoding = VtkEncoding::Ascii;
    const std::string text = vtkLegacyBytes(m, ascii);
    const std::string nv = std::to_string(m.vertexCount()), nt = std::to_string(m.tetCount());
    EXPECT_NE(text.find("\nPOINT_DATA " + nv + "\nSCALARS scalar double 1\nLOOKUP_TABLE default\n"), std::string::npos);
    EXPECT_NE(text.find("\nVECTORS velocity double\n"), std::string::npos);
    EXPECT_NE(text.find("\nFIELD FieldData 2\nuv 2 " + nv + " double\n"), std::string::npos);
    EXPECT_NE(text.find("\nstress%20tensor 9 " + nv + " double\n"), std::string::npos);
    EXPECT_NE(text.find("\nCELL_DATA " + nt + "\nSCALARS pressure double 1\n"), std::string::npos);
    EXPECT_NE(text.find("\nFIELD FieldData 1\nfour 4 " + nt + " double\n"), std::string::npos);
}

TEST(VtkWriter, AsciiAndBinaryRoundTripBitForBitThroughTheReader) {
    const TetMesh m = richMesh();
    for (VtkEncoding encoding : {VtkEncoding::Ascii, VtkEncoding::Binary}) {
        SCOPED_TRACE(encoding == VtkEncoding::Ascii ? "ASCII" : "BINARY");
        VtkWriteOptions options;
        options.encoding = encoding;
        const std::string path = test::tempDir() + "/rich.vtk";
        writeVtkLegacy(m, path, options);
        TetMesh read = readMesh(path);
        expectRoundTrip(m, read);
        EXPECT_EQ(read.source.format, "VTK legacy");
        EXPECT_EQ(read.pointFields.front().name, "scalar"); // the first SCALARS is the default field
    }
}

TEST(VtkWriter, GeneratedMeshesRoundTrip) {
    for (const TetMesh &m : {cubeGrid(4, 3, 2, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six), nonConvexU(2),
                             permuted(jitteredGrid(4, 4, 4, 0.029, 5), 77), singleTetrahedron()}) {
        const std::string path = test::tempDir() + "/m.vtk";
        writeVtkLegacy(m, path);
        expectRoundTrip(m, readMesh(path));
    }
}

TEST(VtkWriter, WriteReplacesAnExistingFileAndLeavesNoTemporaryFile) {
    const std::string dir = test::tempDir();
    const std::string path = dir + "/scene.vtk";
    { std::ofstream(path) << "old content"; }
    writeVtkLegacy(singleTetrahedron(), path);
    EXPECT_EQ(test::readFile(path), vtkLegacyBytes(singleTetrahedron()));
    size_t entries = 0;
    for (const auto &e : fs::directory_iterator(dir)) {
        ++entries;
        EXPECT_EQ(e.path().filename(), "scene.vtk");
    }
    EXPECT_EQ(entries, 1u);
}

TEST(VtkWriter, UnwritablePathThrowsNamingThePathAndLeavesNothing) {
    const std::string dir = test::tempDir();
    const std::string path = dir + "/missing-folder/out.vtk";
    const std::string message = errorMessage([&] { writeVtkLegacy(singleTetrahedron(), path); });
    EXPECT_EQ(message.rfind(path + ": cannot write VTK file: cannot create " + path + ".tmp.", 0), 0u) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
    EXPECT_TRUE(fs::is_empty(dir));

    // A directory in the way of the final name: the rename fails, the temporary file is removed.
    const std::string blocked = dir + "/blocked.vtk";
    fs::create_directories(blocked + "/inside");
    const std::string renameMessage = errorMessage([&] { writeVtkLegacy(singleTetrahedron(), blocked); });
    EXPECT_EQ(renameMessage.rfind(blocked + ": cannot write VTK file: rename failed: ", 0), 0u) << renameMessage;
    size_t entries = 0;
    for (const auto &e : fs::directory_iterator(dir)) {
        ++entries;
        EXPECT_EQ(e.path().filename(), "blocked.vtk");
    }
    EXPECT_EQ(entries, 1u);
}

TEST(VtkWriter, InconsistentMeshesAreRejected) {
    TetMesh badIndex = singleTetrahedron();
    badIndex.tets[0][2] = 9;
    EXPECT_EQ(errorMessage([&] { vtkLegacyBytes(badIndex); }), "cannot write VTK: tetrahedron 0 uses vertex 9 of 4");

    TetMesh badField = singleTetrahedron();
    badField.pointFields[0].values.pop_back();
    EXPECT_EQ(errorMessage([&] { vtkLegacyBytes(badField); }),
              "cannot write VTK: point field 'scalar' has 3 values for 4 entities with 1 components");

    TetMesh badCell = singleTetrahedron();
    badCell.cellFields.push_back(makeField("v", FieldAssociation::Cell, 3, 2, 1.0));
    EXPECT_EQ(errorMessage([&] { vtkLegacyBytes(badCell); }),
              "cannot write VTK: cell field 'v' has 6 values for 1 entities with 3 components");

    TetMesh badCoords = singleTetrahedron();
    badCoords.z.pop_back();
    EXPECT_EQ(errorMessage([&] { vtkLegacyBytes(badCoords); }), "cannot write VTK: coordinate arrays differ in length");
}

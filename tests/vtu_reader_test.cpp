// VTK XML (.vtu) reader: every encoding written by tools/make_test_vtu.py gives the same mesh, several
// pieces are concatenated, and bad input gets a message naming the file, line/byte and the problem.
#include "core/error.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace tetscan {
namespace {

void expectError(const std::string &content, const std::string &where, const std::string &what) {
    try {
        readVtkXml(content, "bad.vtu", ReadLimits{});
        ADD_FAILURE() << "no error; expected " << what;
    } catch (const InputError &e) {
        EXPECT_EQ(e.file(), "bad.vtu");
        EXPECT_EQ(e.where(), where) << e.what();
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

// The mesh of make_test_vtu.py: two tets, temperature = x + 2y + 3z, velocity = (x, -y, 2z), material 7, 9.
void expectTwoTets(const TetMesh &mesh) {
    ASSERT_EQ(mesh.vertexCount(), 5u);
    ASSERT_EQ(mesh.tetCount(), 2u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.tets[1], (std::array<Index, 4>{1, 2, 3, 4}));
    const Field *t = mesh.findField("");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->name, "temperature"); // named by PointData Scalars=, though velocity comes first in the file
    EXPECT_EQ(t->sourceType, "Float64");
    ASSERT_EQ(t->count(), 5u);
    for (Index v = 0; v < 5; ++v) {
        Vec3 p = mesh.position(v);
        EXPECT_DOUBLE_EQ(t->values[v], p.x + 2 * p.y + 3 * p.z);
    }
    const Field *vel = mesh.findField("velocity");
    ASSERT_NE(vel, nullptr);
    ASSERT_EQ(vel->components, 3);
    EXPECT_EQ(vel->values[3 * 4 + 1], -1.0);
    EXPECT_EQ(vel->values[3 * 3 + 2], 2.0);
    const Field *mat = mesh.findField("material");
    ASSERT_NE(mat, nullptr);
    EXPECT_EQ(mat->association, FieldAssociation::Cell);
    EXPECT_EQ(mat->values, (std::vector<double>{7, 9}));
    EXPECT_EQ(mesh.source.format, "VTK XML");
}

struct Variant {
    const char *file;
    const char *encoding;
};

class VtuEncodings : public ::testing::TestWithParam<Variant> {};

TEST_P(VtuEncodings, ReadsTheSameMesh) {
    TetMesh mesh = readMesh(test::testData(std::string("vtu/") + GetParam().file));
    expectTwoTets(mesh);
    EXPECT_EQ(mesh.source.encoding, GetParam().encoding);
}

INSTANTIATE_TEST_SUITE_P(
    VtuReader, VtuEncodings,
    ::testing::Values(Variant{"two_tets_ascii.vtu", "ascii (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_base64.vtu", "base64 (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_base64_separate_header.vtu", "base64 (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_base64_zlib_uint32.vtu", "base64 zlib (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_base64_zlib_uint64.vtu", "base64 zlib (UInt64 headers, LittleEndian)"},
                      Variant{"two_tets_appended_raw.vtu", "appended raw (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_appended_raw_uint64_bigendian.vtu", "appended raw (UInt64 headers, BigEndian)"},
                      Variant{"two_tets_appended_base64.vtu", "appended base64 (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_appended_raw_zlib.vtu", "appended raw zlib (UInt32 headers, LittleEndian)"},
                      Variant{"two_tets_appended_base64_zlib.vtu", "appended base64 zlib (UInt64 headers, LittleEndian)"},
                      Variant{"two_tets_appended_raw.vtu.gz", "appended raw (UInt32 headers, LittleEndian)"}),
    [](const ::testing::TestParamInfo<Variant> &info) {
        std::string name = info.param.file;
        for (char &c : name)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return name;
    });

TEST(VtuReader, ReadsGzippedFile) {
    TetMesh mesh = readMesh(test::testData("vtu/two_tets_appended_raw.vtu.gz"));
    EXPECT_TRUE(mesh.source.gzipped);
    EXPECT_EQ(mesh.source.path, test::testData("vtu/two_tets_appended_raw.vtu.gz"));
}

TEST(VtuReader, ConcatenatesPieces) {
    TetMesh mesh = readMesh(test::testData("vtu/two_pieces_base64_zlib.vtu"));
    ASSERT_EQ(mesh.vertexCount(), 8u);
    ASSERT_EQ(mesh.tetCount(), 2u);
    EXPECT_EQ(mesh.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(mesh.tets[1], (std::array<Index, 4>{4, 5, 6, 7})); // local 0..3 of piece 2, shifted by 4 points
    EXPECT_EQ(mesh.position(7).x, 1.0);
    const Field *t = mesh.findField("temperature");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->values, (std::vector<double>{0, 1, 2, 3, 1, 2, 3, 6}));
    EXPECT_EQ(mesh.findField("material")->values, (std::vector<double>{7, 9}));
    EXPECT_EQ(mesh.source.notes.front(), "2 pieces concatenated");
}

// A small ASCII file to corrupt in the bad-input tests.
const std::string kAscii = R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">
  <UnstructuredGrid>
    <Piece NumberOfPoints="4" NumberOfCells="1">
      <PointData>
        <DataArray type="Float32" Name="s" format="ascii">0 1 2 3</DataArray>
      </PointData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">
          0 0 0 1 0 0
          0 1 0 0 0 1
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">10</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)";

TEST(VtuReader, ReadsAsciiWithCrlfAndBom) {
    std::string crlf = "\xEF\xBB\xBF";
    for (char c : kAscii) {
        if (c == '\n') crlf += '\r';
        crlf += c;
    }
    TetMesh mesh = readVtkXml(crlf, "crlf.vtu", {});
    EXPECT_EQ(mesh.vertexCount(), 4u);
    EXPECT_EQ(mesh.tetCount(), 1u);
    EXPECT_EQ(mesh.findField("")->values, (std::vector<double>{0, 1, 2, 3}));
}

TEST(VtuReader, RejectsEmptyAndForeignFiles) {
    expectError("", "line 1", "the file is empty");
    expectError("<?xml version=\"1.0\"?>\n<Other/>\n", "line 1", "no <VTKFile> element");
    expectError(test::replaced(kAscii, "UnstructuredGrid\" version", "PolyData\" version"), "line 2",
                "VTKFile type \"PolyData\" is not supported");
    expectError(test::replaced(kAscii, "byte_order=\"LittleEndian\"", "compressor=\"vtkLZ4DataCompressor\""), "line 2",
                "compressor \"vtkLZ4DataCompressor\" is not supported");
    expectError(test::replaced(kAscii, "version=\"1.0\" byte_order", "header_type=\"UInt16\" byte_order"), "line 2",
                "header_type \"UInt16\" is neither UInt32 nor UInt64");
}

TEST(VtuReader, RejectsMalformedXml) {
    expectError(kAscii.substr(0, kAscii.find("</Points>")), "line 8", "unexpected end of file: <Points> is not closed");
    expectError(test::replaced(kAscii, "</Points>", "</Point>"), "line 13", "end tag </Point> does not match <Points> (line 8)");
    expectError(test::replaced(kAscii, "format=\"ascii\">0 1 2 3</DataArray>\n      </PointData>", "format=ascii>0 1 2 3</DataArray>\n      </PointData>"),
                "line 6", "the value of attribute format is not quoted");
}

TEST(VtuReader, RejectsCountsThatDoNotMatchTheArrays) {
    expectError(test::replaced(kAscii, "NumberOfPoints=\"4\"", "NumberOfPoints=\"5\""), "line 12",
                "has 12 values, expected 15");
    expectError(test::replaced(kAscii, ">0 1 2 3</DataArray>\n      </PointData>", ">0 1 2      </DataArray>\n      </PointData>"), "line 6",
                "DataArray \"s\" (line 6) has 3 values, expected 4");
    expectError(test::replaced(kAscii, ">0 1 2 3</DataArray>\n      </PointData>", ">0 1 2 3 4</DataArray>\n      </PointData>"),
                "line 6", "has more than the expected 4 values");
    expectError(test::replaced(kAscii, "Name=\"offsets\" format=\"ascii\">4<", "Name=\"offsets\" format=\"ascii\">3<"), "line 16",
                "the last offset is 3 but connectivity has 4 entries");
}

TEST(VtuReader, RejectsAbsurdCountsBeforeAllocating) {
    expectError(test::replaced(kAscii, "NumberOfPoints=\"4\"", "NumberOfPoints=\"2147483648\""), "line 4",
                "NumberOfPoints 2147483648 exceeds the limit 2147483647");
    expectError(test::replaced(kAscii, "NumberOfCells=\"1\"", "NumberOfCells=\"-1\""), "line 4", "NumberOfCells is negative: -1");
    expectError(test::replaced(kAscii, "NumberOfPoints=\"4\"", "NumberOfPoints=\"100000000\""), "line 9",
                "DataArray (line 9) should hold 300000000 values but its text has room for at most 27");
    // A binary header claiming 4 GB for an array of 5 floats.
    std::string raw = test::readFile(test::testData("vtu/two_tets_appended_raw.vtu"));
    size_t data = raw.find('_', raw.find("<AppendedData")) + 1;
    raw.replace(data, 4, "\xff\xff\xff\xff");
    expectError(raw, "byte " + std::to_string(data), "holds 4294967295 bytes, expected 60");
}

// An appended-raw, zlib, UInt64-header file whose Points array has the compression header `words`.
std::string appendedZlibPoints(const std::vector<uint64_t> &words) {
    std::string xml = "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n"
                      "<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"0\">\n"
                      "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points>\n"
                      "</Piece></UnstructuredGrid>\n<AppendedData encoding=\"raw\">_";
    for (uint64_t w : words) xml.append(reinterpret_cast<const char *>(&w), 8); // little-endian host (x86, ARM)
    return xml + std::string(64, '\0') + "</AppendedData></VTKFile>\n";
}

TEST(VtuReader, RejectsByteCountsThatOverflow) {
    const size_t data = appendedZlibPoints({}).find("raw\">_") + 6;
    // 3 blocks of 2^63 bytes: the uncompressed size overflows 64 bits.
    expectError(appendedZlibPoints({3, uint64_t(1) << 63, 0, 1, 1, 1}), "byte " + std::to_string(data),
                "overflow a 64-bit byte count");
    // 2 blocks: 2^63 + 2^63 overflows in the addition.
    expectError(appendedZlibPoints({2, uint64_t(1) << 63, 0, 1, 1}), "byte " + std::to_string(data),
                "overflow a 64-bit byte count");
    // A sane header whose size does not match the 4 points is rejected before inflating.
    expectError(appendedZlibPoints({1, 32768, 100, 10}), "byte " + std::to_string(data), "holds 100 bytes, expected 96");
    // More blocks than the file could hold.
    expectError(appendedZlibPoints({uint64_t(1) << 40, 16, 0}), "byte " + std::to_string(data),
                "1099511627776 compressed blocks cannot fit");
}

TEST(VtuReader, RejectsTruncatedAndCorruptBinaryData) {
    std::string raw = test::readFile(test::testData("vtu/two_tets_appended_raw.vtu"));
    size_t data = raw.find('_', raw.find("<AppendedData")) + 1;
    const std::string pointsTag = "Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" offset=\"";
    size_t points = raw.find(pointsTag);
    ASSERT_NE(points, std::string::npos);
    size_t pointsData = data + std::stoul(raw.substr(points + pointsTag.size()));
    expectError(raw.substr(0, pointsData + 20), "byte " + std::to_string(pointsData),
                "is truncated: it declares 60 bytes, at most 16 remain");
    expectError(raw.substr(0, data + 10), "line 14",
                "offset " + std::to_string(pointsData - data) + " lies past the end of the appended data (10 bytes)");

    std::string zipped = test::readFile(test::testData("vtu/two_tets_appended_raw_zlib.vtu"));
    size_t zdata = zipped.find('_', zipped.find("<AppendedData")) + 1;
    // The first array's header: 3 words and 4 block sizes (60 bytes in 16-byte blocks), then zlib data.
    std::string corrupt = zipped;
    corrupt[zdata + 7 * 4 + 2] ^= 0x55;
    expectError(corrupt, "byte " + std::to_string(zdata), "zlib block 0 is corrupt");

    std::string b64 = test::readFile(test::testData("vtu/two_tets_base64.vtu"));
    size_t text = b64.find("format=\"binary\">") + 16;
    size_t firstChar = b64.find_first_not_of(" \n", text);
    b64[firstChar + 5] = '*';
    expectError(b64, "byte " + std::to_string(firstChar + 5), "invalid base64 character");
}

TEST(VtuReader, RejectsIndicesOutOfRangeOrNegative) {
    expectError(test::replaced(kAscii, ">0 1 2 3</DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\"",
                         ">0 1 2 4</DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\""),
                "line 15", "DataArray \"connectivity\" (line 15) value 3 is 4, outside [0, 3]");
    expectError(test::replaced(kAscii, ">0 1 2 3</DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\"",
                         ">0 -1 2 3</DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\""),
                "line 15", "value 1 is -1, outside [0, 3]");
    // The same in binary data: named by array and byte.
    std::string raw = test::readFile(test::testData("vtu/two_tets_appended_raw.vtu"));
    size_t at = raw.find("Name=\"connectivity\" format=\"appended\" offset=\"");
    ASSERT_NE(at, std::string::npos);
    size_t offset = std::stoul(raw.substr(at + 46));
    size_t data = raw.find('_', raw.find("<AppendedData")) + 1 + offset;
    raw[data + 4 + 8 * 7] = 42; // connectivity[7] (Int64 after a 4-byte header)
    expectError(raw, "byte " + std::to_string(data), "value 7 is 42, outside [0, 4]");
}

TEST(VtuReader, RejectsNonFiniteCoordinatesAndNonNumericTokens) {
    expectError(test::replaced(kAscii, "0 1 0 0 0 1", "0 1 0 0 nan 1"), "line 9", "coordinate 1 of point 3 is not finite");
    expectError(test::replaced(kAscii, "0 1 0 0 0 1", "0 1 0 0 zero 1"), "line 11",
                "expected a number for array value, got \"zero\"");
}

TEST(VtuReader, RejectsCellsThatCannotBecomeTetrahedra) {
    expectError(test::replaced(kAscii, "format=\"ascii\">10<", "format=\"ascii\">5<"), "line 17",
                "cell 0 has VTK type 5 (triangle), which cannot be split into tetrahedra");
    expectError(test::replaced(kAscii, "format=\"ascii\">10<", "format=\"ascii\">77<"), "line 17",
                "cell 0 has unknown VTK cell type 77");
    expectError(test::replaced(kAscii, "<DataArray type=\"UInt8\" Name=\"types\"",
                         "<DataArray type=\"Int32\" Name=\"faces\" format=\"ascii\">0</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\""),
                "line 14", "polyhedron cells (faces/faceoffsets) cannot be split");
    expectError(test::replaced(kAscii, "type=\"UInt8\" Name=\"types\"", "type=\"Float32\" Name=\"types\""), "line 17",
                "must have an integer type, not Float32");
}

} // namespace
} // namespace tetscan

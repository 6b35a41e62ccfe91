// Format detection, gzip, file loading and dispatch (mesh_reader.h).
#include "core/error.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <zlib.h>

#include <fstream>
#include <sstream>

namespace tetscan {
namespace {

// gzip-wrapped deflate (windowBits 15 + 16, zlib manual) of `data`.
std::string gzipBytes(const std::string &data) {
    z_stream s{};
    EXPECT_EQ(deflateInit2(&s, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&s, uLong(data.size())) + 32, '\0');
    s.next_in = reinterpret_cast<Bytef *>(const_cast<char *>(data.data()));
    s.avail_in = uInt(data.size());
    s.next_out = reinterpret_cast<Bytef *>(&out[0]);
    s.avail_out = uInt(out.size());
    EXPECT_EQ(deflate(&s, Z_FINISH), Z_STREAM_END);
    out.resize(s.total_out);
    deflateEnd(&s);
    return out;
}

// `where` empty: no position expected; "byte *": a byte offset whose value depends on zlib's internals.
template <typename F> void expectInputError(F &&f, const std::string &file, const std::string &where, const std::string &what) {
    try {
        f();
        ADD_FAILURE() << "no error; expected " << what;
    } catch (const InputError &e) {
        EXPECT_EQ(e.file(), file);
        if (where == "byte *")
            EXPECT_EQ(e.where().rfind("byte ", 0), 0u) << e.what();
        else
            EXPECT_EQ(e.where(), where) << e.what();
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

TEST(MeshReader, DetectsFormatByExtensionIgnoringGz) {
    EXPECT_EQ(detectMeshFormat("a.vtk", ""), MeshFormat::VtkLegacy);
    EXPECT_EQ(detectMeshFormat("dir/A.VTK.gz", ""), MeshFormat::VtkLegacy);
    EXPECT_EQ(detectMeshFormat("a.vtu", ""), MeshFormat::VtkXml);
    EXPECT_EQ(detectMeshFormat("a.vtu.GZ", ""), MeshFormat::VtkXml);
    EXPECT_EQ(detectMeshFormat("SPX.OFF", ""), MeshFormat::ZSweepOff);
    EXPECT_EQ(detectMeshFormat("m.node", ""), MeshFormat::TetGen);
    EXPECT_EQ(detectMeshFormat("m.1.ele", ""), MeshFormat::TetGen);
    EXPECT_EQ(detectMeshFormat("m.msh.gz", ""), MeshFormat::Gmsh);
    for (const char *name : {"g.xyz", "g.x", "g.p3d", "bluntfinxyz.bin", "q.q"})
        EXPECT_EQ(detectMeshFormat(name, std::string("\0\0\0\x28", 4)), MeshFormat::Plot3d) << name;
}

TEST(MeshReader, DetectsFormatByContentWhenTheNameSaysNothing) {
    EXPECT_EQ(detectMeshFormat("mesh.dat", "# vtk DataFile Version 3.0\n"), MeshFormat::VtkLegacy);
    EXPECT_EQ(detectMeshFormat("mesh", "\xEF\xBB\xBF# vtk DataFile Version 2.0\r\n"), MeshFormat::VtkLegacy);
    EXPECT_EQ(detectMeshFormat("mesh.xml", "<?xml version=\"1.0\"?>\n<!-- c -->\n<VTKFile type=\"UnstructuredGrid\">"),
              MeshFormat::VtkXml);
    EXPECT_EQ(detectMeshFormat("mesh.txt", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"), MeshFormat::Gmsh);
    EXPECT_EQ(detectMeshFormat("mesh.txt", "2896\n12936\n4.1 0 0 0.2\n"), MeshFormat::ZSweepOff);
    EXPECT_EQ(detectMeshFormat("mesh.txt", "# TetGen nodes\n8 3 0 1\n1 0 0 0 1\n"), MeshFormat::TetGen);
    EXPECT_EQ(detectMeshFormat("mesh.txt", "hello world\n"), MeshFormat::Unknown);
    EXPECT_EQ(detectMeshFormat("mesh.txt", ""), MeshFormat::Unknown);
    // .bin is used for any binary data; a text signature wins over it.
    EXPECT_EQ(detectMeshFormat("mesh.bin", "# vtk DataFile Version 3.0\n"), MeshFormat::VtkLegacy);
}

TEST(MeshReader, MissingFileIsAnInputError) {
    const std::string path = test::tempDir() + "/no_such_mesh.vtk";
    expectInputError([&] { readMesh(path); }, path, "", "cannot open the file");
}

TEST(MeshReader, UnknownFormatListsTheSupportedOnes) {
    const std::string path = test::writeTempFile("mystery.dat", "hello world\n");
    expectInputError([&] { readMesh(path); }, path, "",
                     "unknown mesh format (by name and content); supported: VTK legacy (.vtk), VTK XML (.vtu), ZSweep "
                     "(.off), TetGen (.node/.ele), Gmsh (.msh), PLOT3D");
    const std::string empty = test::writeTempFile("empty.dat", "");
    expectInputError([&] { readMesh(empty); }, empty, "", "the file is empty");
}

TEST(MeshReader, ReadsGzipByContentWhateverTheName) {
    const std::string ascii = test::readFile(test::testData("vtk/two_tets_ascii.vtk"));
    const std::string path = test::writeTempFile("compressed_without_suffix.vtk", gzipBytes(ascii));
    TetMesh mesh = readMesh(path);
    EXPECT_EQ(mesh.tetCount(), 2u);
    EXPECT_TRUE(mesh.source.gzipped);
    EXPECT_EQ(mesh.source.path, path);
    EXPECT_EQ(mesh.source.format, "VTK legacy");
}

TEST(MeshReader, InjectedLoaderMayReturnCompressedBytes) {
    const std::string gz = gzipBytes(test::readFile(test::testData("vtu/two_tets_ascii.vtu")));
    FileLoader loader = [&](const std::string &) { return gz; };
    TetMesh mesh = readMesh("memory/mesh.vtu", loader, ReadLimits{});
    EXPECT_EQ(mesh.tetCount(), 2u);
    EXPECT_TRUE(mesh.source.gzipped);
    EXPECT_EQ(mesh.source.path, "memory/mesh.vtu");
}

TEST(MeshReader, GunzipRoundTripsAndJoinsMembers) {
    const std::string a(100000, 'a'), b = "second member";
    EXPECT_EQ(gunzip(gzipBytes(a), "x.gz", 1 << 20), a);
    EXPECT_EQ(gunzip(gzipBytes(a) + gzipBytes(b), "x.gz", 1 << 20), a + b); // RFC 1952 section 2.2
    EXPECT_EQ(gunzip(gzipBytes(""), "x.gz", 1 << 20), "");
    EXPECT_TRUE(looksGzipped(gzipBytes("x")));
    EXPECT_FALSE(looksGzipped("# vtk"));
    EXPECT_FALSE(looksGzipped("\x1f"));
}

TEST(MeshReader, GunzipRejectsCorruptTruncatedAndOversizedData) {
    std::string gz = gzipBytes(std::string(5000, 'z') + "tail");
    std::string corrupt = gz;
    corrupt[12] = char(0xff); // inside the deflate stream, after the 10-byte header
    corrupt[13] = char(0xff);
    expectInputError([&] { gunzip(corrupt, "c.gz", 1 << 20); }, "c.gz", "byte *", "corrupt gzip data");
    expectInputError([&] { gunzip(gz.substr(0, gz.size() / 2), "t.gz", 1 << 20); }, "t.gz",
                     "byte " + std::to_string(gz.size() / 2), "truncated gzip data");
    expectInputError([&] { gunzip(gz, "big.gz", 1000); }, "big.gz", "byte *",
                     "decompressed data exceeds the limit of 1000 bytes");
}

TEST(MeshReader, LoaderEnforcesTheFileSizeLimit) {
    ReadLimits limits;
    limits.maxFileBytes = 100;
    const std::string big = test::writeTempFile("big.vtk", std::string(101, ' '));
    expectInputError([&] { diskFileLoader(limits)(big); }, big, "", "the file has 101 bytes, over the limit of 100");
    // The limit also holds after decompression.
    const std::string bomb = test::writeTempFile("bomb.vtk.gz", gzipBytes(std::string(10000, ' ')));
    expectInputError([&] { diskFileLoader(limits)(bomb); }, bomb, "byte *",
                     "exceeds the limit of 100 bytes");
}

TEST(MeshReader, DispatchesEachVtkFormat) {
    EXPECT_EQ(readMesh(test::testData("vtk/two_tets_binary.vtk")).source.format, "VTK legacy");
    EXPECT_EQ(readMesh(test::testData("vtu/two_tets_base64_zlib_uint64.vtu")).source.format, "VTK XML");
    TetMesh gz = readMesh(test::testData("vtk/two_tets_ascii.vtk.gz"));
    EXPECT_TRUE(gz.source.gzipped);
    EXPECT_EQ(gz.source.path, test::testData("vtk/two_tets_ascii.vtk.gz"));
}

// A directory is a PLOT3D folder (plot3d_reader.cpp reads it); this checks the dispatch.
TEST(MeshReader, ReadsAPlot3dFolder) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh mesh = readMesh(test::sharedData("bluntfin/plot3d"));
    EXPECT_EQ(mesh.vertexCount(), 40960u);
    EXPECT_EQ(mesh.tetCount(), 187395u);
    EXPECT_EQ(mesh.source.path, test::sharedData("bluntfin/plot3d"));
}

} // namespace
} // namespace tetscan

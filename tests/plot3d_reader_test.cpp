// PLOT3D reader: the real Blunt Fin and Comb grids against the derived tetrahedral files (tet for tet),
// layout detection (byte order, record markers, iblank, precision, multi-grid) on small generated grids,
// and bad input.
#include "core/error.h"
#include "mesh/face_table.h"
#include "mesh/mesh_reader.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

namespace tetscan {
namespace {

FileLoader testLoader() {
    return [](const std::string &path) {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw InputError(path, "", "cannot open");
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
    };
}

uint32_t bigEndian32(const std::string &s, size_t at) {
    const auto *b = reinterpret_cast<const unsigned char *>(s.data() + at);
    return uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | uint32_t(b[3]);
}

// The CELLS block of a big-endian binary VTK legacy file whose cells are all tetrahedra ("4 a b c d").
std::vector<std::array<Index, 4>> vtkTets(const std::string &file) {
    const size_t at = file.find("\nCELLS ");
    EXPECT_NE(at, std::string::npos);
    const size_t lineEnd = file.find('\n', at + 1);
    unsigned long long cells = 0, size = 0;
    EXPECT_EQ(std::sscanf(file.c_str() + at + 7, "%llu %llu", &cells, &size), 2);
    EXPECT_EQ(size, 5 * cells);
    std::vector<std::array<Index, 4>> tets(cells);
    for (size_t c = 0; c < cells; ++c) {
        EXPECT_EQ(bigEndian32(file, lineEnd + 1 + 20 * c), 4u);
        for (size_t k = 0; k < 4; ++k) tets[c][k] = bigEndian32(file, lineEnd + 1 + 20 * c + 4 * (k + 1));
    }
    return tets;
}

const Field *pointField(const TetMesh &m, const std::string &name) {
    for (const Field &f : m.pointFields)
        if (f.name == name) return &f;
    return nullptr;
}

bool hasNoteContaining(const TetMesh &m, const std::string &text) {
    return std::any_of(m.source.notes.begin(), m.source.notes.end(),
                       [&](const std::string &n) { return n.find(text) != std::string::npos; });
}

struct FaceCounts {
    size_t unique = 0, boundary = 0, overShared = 0;
};
// Distinct triangles and how many tetrahedra share each, by sorting the sorted vertex triples.
FaceCounts countFaces(const TetMesh &mesh) {
    std::vector<std::array<Index, 3>> faces;
    faces.reserve(mesh.tetCount() * 4);
    for (const auto &t : mesh.tets)
        for (int skip = 0; skip < 4; ++skip) {
            std::array<Index, 3> f;
            int n = 0;
            for (int i = 0; i < 4; ++i)
                if (i != skip) f[size_t(n++)] = t[size_t(i)];
            std::sort(f.begin(), f.end());
            faces.push_back(f);
        }
    std::sort(faces.begin(), faces.end());
    FaceCounts c;
    for (size_t i = 0; i < faces.size();) {
        size_t j = i;
        while (j < faces.size() && faces[j] == faces[i]) ++j;
        ++c.unique;
        c.boundary += j - i == 1;
        c.overShared += j - i > 2;
        i = j;
    }
    return c;
}

TEST(Plot3dReader, BluntFinDirectoryEqualsTheDerivedTetrahedralFile) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const std::string dir = test::sharedData("bluntfin/plot3d");
    const auto start = std::chrono::steady_clock::now();
    TetMesh mesh = readPlot3d("", dir, testLoader(), {});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("bluntfin plot3d read in %.3f s\n", seconds);
    EXPECT_EQ(mesh.vertexCount(), 40960u);
    ASSERT_EQ(mesh.tetCount(), 187395u);
    EXPECT_EQ(mesh.source.inputCells, 37479u);
    EXPECT_EQ(mesh.source.encoding, "binary big-endian float32, no record markers, no iblank");
    EXPECT_EQ(mesh.tets, vtkTets(test::readFile(test::sharedData("bluntfin/bluntfin_tets.vtk"))));

    FaceTableDefects defects;
    std::vector<int8_t> signs;
    size_t zero = 0;
    for (const auto &t : mesh.tets) {
        const double d = orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                           mesh.position(t[3]));
        EXPECT_GE(d, 0);
        zero += d == 0;
        signs.push_back(d < 0 ? -1 : 1);
    }
    EXPECT_EQ(zero, 77u); // the collapsed grid edge (bluntfin/SOURCE.md)
    // Combinatorial face counts as in SOURCE.md (the face table's precondition excludes the 77 flat tets).
    const FaceCounts counts = countFaces(mesh);
    EXPECT_EQ(counts.unique, 381548u);
    EXPECT_EQ(counts.boundary, 13516u);
    EXPECT_EQ(counts.overShared, 0u);
    buildFaceTable(mesh, signs, &defects);
    EXPECT_EQ(defects.overSharedCount, 0u);

    ASSERT_EQ(mesh.pointFields.size(), 3u);
    EXPECT_EQ(mesh.pointFields[0].name, "Density");
    EXPECT_EQ(mesh.pointFields[1].name, "Momentum");
    EXPECT_EQ(mesh.pointFields[1].components, 3);
    EXPECT_EQ(mesh.pointFields[2].name, "StagnationEnergy");
    const auto range = std::minmax_element(mesh.pointFields[0].values.begin(), mesh.pointFields[0].values.end());
    EXPECT_NEAR(*range.first, 0.1926, 5e-5);  // SOURCE.md prints 4-5 significant digits
    EXPECT_NEAR(*range.second, 4.9775, 5e-5);
    EXPECT_TRUE(hasNoteContaining(mesh, "Mach 2.95 alpha 0 Re 2.1e+06 time 1.3911"));
    EXPECT_TRUE(hasNoteContaining(mesh, "ignored 484 trailing bytes"));
    const BBox b = mesh.bounds();
    EXPECT_NEAR(b.lo.x, -7.81575, 1e-5);
    EXPECT_NEAR(b.hi.y, 8.32756, 1e-5);
}

TEST(Plot3dReader, BluntFinGridFileFindsItsQFile) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const std::string path = test::sharedData("bluntfin/plot3d/bluntfinxyz.bin");
    TetMesh mesh = readPlot3d(test::readFile(path), path, testLoader(), {});
    EXPECT_EQ(mesh.tetCount(), 187395u);
    EXPECT_NE(pointField(mesh, "Density"), nullptr);
    // Given the q file, the grid is found next to it.
    const std::string qPath = test::sharedData("bluntfin/plot3d/bluntfinq.bin");
    TetMesh fromQ = readPlot3d(test::readFile(qPath), qPath, testLoader(), {});
    EXPECT_EQ(fromQ.tets, mesh.tets);
    EXPECT_EQ(fromQ.pointFields[0].values, mesh.pointFields[0].values);
}

TEST(Plot3dReader, CombEqualsTheDerivedFileAndLeavesOutTheZeroEnergy) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh mesh = readPlot3d("", test::sharedData("comb/plot3d"), testLoader(), {});
    EXPECT_EQ(mesh.vertexCount(), 47025u);
    ASSERT_EQ(mesh.tetCount(), 215040u);
    EXPECT_EQ(mesh.tets, vtkTets(test::readFile(test::sharedData("comb/comb_tets.vtk"))));
    ASSERT_EQ(mesh.pointFields.size(), 2u);
    EXPECT_EQ(mesh.pointFields[0].name, "Density");
    EXPECT_EQ(mesh.pointFields[1].name, "Momentum");
    EXPECT_EQ(pointField(mesh, "StagnationEnergy"), nullptr);
    EXPECT_TRUE(hasNoteContaining(mesh, "StagnationEnergy (Q5) is 0 everywhere; left out"));
    const FaceCounts counts = countFaces(mesh);
    EXPECT_EQ(counts.unique, 437888u);
    EXPECT_EQ(counts.boundary, 15616u);
    FaceTableDefects defects;
    FaceTable table = buildFaceTable(mesh, {}, &defects);
    EXPECT_EQ(table.size(), 437888u);
    EXPECT_EQ(table.boundaryCount(), 15616u);
    EXPECT_TRUE(defects.ok());
}

// ---- Small generated grids: a 3 x 2 x 2 grid (2 hexahedra) in every layout. ----

struct GridSpec {
    bool big = true, markers = false, iblank = false, doubles = false, gridCount = false;
    int ni = 3, nj = 2, nk = 2;
};

void put32(std::string &s, uint32_t v, bool big) {
    for (int i = 0; i < 4; ++i) s += char(big ? (v >> (24 - 8 * i)) & 0xff : (v >> (8 * i)) & 0xff);
}
void putReal(std::string &s, double v, const GridSpec &g) {
    if (g.doubles) {
        uint64_t u;
        std::memcpy(&u, &v, 8);
        for (int i = 0; i < 8; ++i) s += char(g.big ? (u >> (56 - 8 * i)) & 0xff : (u >> (8 * i)) & 0xff);
    } else {
        float f = float(v);
        uint32_t u;
        std::memcpy(&u, &f, 4);
        put32(s, u, g.big);
    }
}
std::string record(const std::string &body, const GridSpec &g) {
    if (!g.markers) return body;
    std::string s;
    put32(s, uint32_t(body.size()), g.big);
    s += body;
    put32(s, uint32_t(body.size()), g.big);
    return s;
}
std::string header(const GridSpec &g) {
    std::string s;
    if (g.gridCount) {
        std::string n;
        put32(n, 1, g.big);
        s += record(n, g);
    }
    std::string d;
    put32(d, uint32_t(g.ni), g.big);
    put32(d, uint32_t(g.nj), g.big);
    put32(d, uint32_t(g.nk), g.big);
    return s + record(d, g);
}
// Point (i, j, k) sits at (i, j, k) * (1, 2, 3), with iblank 0 at (0, 0, 0) if iblank is on.
std::string gridFile(const GridSpec &g) {
    std::string body;
    const int n = g.ni * g.nj * g.nk;
    for (int c = 0; c < 3; ++c)
        for (int p = 0; p < n; ++p) {
            const int ijk[3] = {p % g.ni, (p / g.ni) % g.nj, p / (g.ni * g.nj)};
            putReal(body, ijk[c] * (c + 1.0), g);
        }
    if (g.iblank)
        for (int p = 0; p < n; ++p) put32(body, p == 0 ? 0 : 1, g.big);
    return header(g) + record(body, g);
}
// Q1 = 1 + point id, Q2..Q4 = (id, 2 id, 3 id), Q5 = 7 everywhere.
std::string qFile(const GridSpec &g) {
    std::string conditions, body;
    for (double v : {0.5, 10.0, 1e6, 2.0}) putReal(conditions, v, g);
    const int n = g.ni * g.nj * g.nk;
    for (int m = 0; m < 5; ++m)
        for (int p = 0; p < n; ++p) putReal(body, m == 0 ? 1.0 + p : m == 4 ? 7.0 : double(m * p), g);
    return header(g) + record(conditions, g) + record(body, g);
}

TEST(Plot3dReader, DetectsEveryLayout) {
    for (int bits = 0; bits < 32; ++bits) {
        GridSpec g;
        g.big = bits & 1;
        g.markers = bits & 2;
        g.iblank = bits & 4;
        g.doubles = bits & 8;
        g.gridCount = bits & 16;
        const std::string dir = test::tempDir();
        const std::string xyz = dir + "/gridxyz.bin";
        std::ofstream(xyz, std::ios::binary) << gridFile(g);
        std::ofstream(dir + "/gridq.bin", std::ios::binary) << qFile(g);
        SCOPED_TRACE("layout bits " + std::to_string(bits));
        TetMesh mesh = readPlot3d(test::readFile(xyz), xyz, testLoader(), {});
        ASSERT_EQ(mesh.vertexCount(), 12u);
        // Hexahedron (0,0,0) touches the blanked point 0 and is dropped.
        ASSERT_EQ(mesh.tetCount(), g.iblank ? 5u : 10u);
        EXPECT_EQ(mesh.source.encoding.find(g.big ? "big-endian" : "little-endian") != std::string::npos, true);
        EXPECT_EQ(mesh.source.encoding.find(g.markers ? ", Fortran record markers" : "no record markers") !=
                      std::string::npos,
                  true);
        EXPECT_EQ(mesh.source.encoding.find(g.iblank ? ", iblank" : "no iblank") != std::string::npos, true);
        EXPECT_EQ(mesh.source.encoding.find(g.doubles ? "float64" : "float32") != std::string::npos, true);
        EXPECT_DOUBLE_EQ(mesh.x[5], 2.0);
        EXPECT_DOUBLE_EQ(mesh.y[5], 2.0);
        EXPECT_DOUBLE_EQ(mesh.z[11], 3.0);
        ASSERT_EQ(mesh.pointFields.size(), 2u);
        EXPECT_EQ(mesh.pointFields[0].values[11], 12.0);
        EXPECT_EQ(mesh.pointFields[1].values[3 * 11 + 2], 33.0);
        EXPECT_TRUE(hasNoteContaining(mesh, "StagnationEnergy (Q5) is 7 everywhere; left out"));
        EXPECT_TRUE(hasNoteContaining(mesh, "Mach 0.5 alpha 10 Re 1e+06 time 2"));
        for (const auto &t : mesh.tets)
            EXPECT_GT(orientDeterminant(mesh.position(t[0]), mesh.position(t[1]), mesh.position(t[2]),
                                        mesh.position(t[3])),
                      0);
    }
}

TEST(Plot3dReader, ReadsMultiGridFilesAsSeparateBlocks) {
    // Two grids, 3 x 2 x 2 and 2 x 2 x 2, big-endian float32 with a grid-count header, no q file.
    GridSpec a, b;
    b.ni = 2;
    std::string file;
    put32(file, 2, true);
    for (const GridSpec *g : {&a, &b})
        for (int d : {g->ni, g->nj, g->nk}) put32(file, uint32_t(d), true);
    for (const GridSpec *g : {&a, &b}) {
        const std::string single = gridFile(*g);
        file += single.substr(12); // the coordinates without the single-grid header
    }
    const std::string path = test::writeTempFile("twoxyz.bin", file);
    TetMesh mesh = readPlot3d(file, path, testLoader(), {});
    EXPECT_EQ(mesh.vertexCount(), 20u);
    EXPECT_EQ(mesh.tetCount(), 15u);
    EXPECT_EQ(mesh.source.inputCells, 3u);
    EXPECT_EQ(mesh.x[12 + 3], 1.0); // second grid's point (1, 1, 0)
    EXPECT_EQ(mesh.y[12 + 3], 2.0);
    for (size_t t = 10; t < 15; ++t)
        for (Index v : mesh.tets[t]) EXPECT_GE(v, 12u);
    EXPECT_TRUE(hasNoteContaining(mesh, "2 grids, read as separate blocks"));
}

TEST(Plot3dReader, FindsGridAndQByExtension) {
    // grid.x + grid.q: found from the directory, from the grid and from the q file.
    GridSpec g;
    const std::string dir = test::tempDir();
    std::ofstream(dir + "/grid.x", std::ios::binary) << gridFile(g);
    std::ofstream(dir + "/grid.q", std::ios::binary) << qFile(g);
    std::ofstream(dir + "/notes.txt") << "not a grid";
    for (const std::string &entry : {dir, dir + "/grid.x", dir + "/grid.q"}) {
        SCOPED_TRACE(entry);
        const std::string content = entry == dir ? std::string() : test::readFile(entry);
        TetMesh mesh = readPlot3d(content, entry, testLoader(), {});
        EXPECT_EQ(mesh.tetCount(), 10u);
        ASSERT_EQ(mesh.pointFields.size(), 2u);
        EXPECT_EQ(mesh.pointFields[0].values[3], 4.0);
    }
}

TEST(Plot3dReader, GridWithoutQFileHasNoFields) {
    GridSpec g;
    const std::string path = test::writeTempFile("onlyxyz.x", gridFile(g));
    TetMesh mesh = readPlot3d(test::readFile(path), path, testLoader(), {});
    EXPECT_EQ(mesh.tetCount(), 10u);
    EXPECT_TRUE(mesh.pointFields.empty());
    EXPECT_TRUE(hasNoteContaining(mesh, "no q file"));
}

TEST(Plot3dReader, RejectsBadInput) {
    GridSpec g;
    const std::string good = gridFile(g);
    auto readAs = [&](const std::string &content) {
        const std::string path = test::writeTempFile("badxyz.bin", content);
        return [content, path] { readPlot3d(content, path, testLoader(), {}); };
    };
    test::expectInputError(readAs(""), "badxyz.bin:byte 0", "empty file");
    // Truncated mid-record: no layout adds up.
    test::expectInputError(readAs(good.substr(0, good.size() - 3)), "badxyz.bin:byte 0",
                     "matches no 3D whole-format PLOT3D layout");
    // Absurd dimensions (2^31 - 1 cubed; negative) are rejected from the header alone.
    std::string absurd;
    put32(absurd, 0x7fffffff, true);
    put32(absurd, 0x7fffffff, true);
    put32(absurd, 0x7fffffff, true);
    test::expectInputError(readAs(absurd + good.substr(12)), "badxyz.bin:byte 0", "no plausible PLOT3D grid header");
    std::string negative;
    put32(negative, uint32_t(-3), true);
    put32(negative, 2, true);
    put32(negative, 2, true);
    test::expectInputError(readAs(negative + good.substr(12)), "badxyz.bin:byte 0", "no plausible PLOT3D grid header");
    // A NaN coordinate, named by its byte offset: X of point 4 at 12 + 4 * 4.
    std::string nan = good;
    put32(nan, 0, true);
    nan = good.substr(0, 28) + std::string("\x7f\xc0\x00\x00", 4) + good.substr(32);
    test::expectInputError(readAs(nan), "badxyz.bin:byte 28", "X of point 4 is not finite");
    // Record markers that do not frame the record.
    GridSpec m;
    m.markers = true;
    std::string marked = gridFile(m);
    marked[marked.size() - 1] ^= 1;
    test::expectInputError(readAs(marked), "badxyz.bin:byte 20", "Fortran record markers of the grid record are 144 and 145");
    // A q file whose dimensions differ from the grid's.
    const std::string dir = test::tempDir();
    std::ofstream(dir + "/axyz.bin", std::ios::binary) << good;
    GridSpec other;
    other.ni = 4;
    std::ofstream(dir + "/aq.bin", std::ios::binary) << qFile(other);
    test::expectInputError([&] { readPlot3d(good, dir + "/axyz.bin", testLoader(), {}); }, "aq.bin:byte 0",
                     "q file dimensions 4 x 2 x 2 do not match the grid's 3 x 2 x 2");
    // A truncated q file.
    std::string q = qFile(g);
    std::ofstream(dir + "/aq.bin", std::ios::binary) << q.substr(0, q.size() - 8);
    test::expectInputError([&] { readPlot3d(good, dir + "/axyz.bin", testLoader(), {}); }, "aq.bin:byte",
                     "file is truncated");
    // A directory with two grid files.
    std::ofstream(dir + "/bxyz.bin", std::ios::binary) << good;
    test::expectInputError([&] { readPlot3d("", dir, testLoader(), {}); }, dir,
                     "more than one PLOT3D grid file in the directory: axyz.bin, bxyz.bin");
    test::expectInputError([&] { readPlot3d("", test::tempDir(), testLoader(), {}); }, "",
                     "no PLOT3D grid file (a name containing \"xyz\"");
    const std::string lonelyQ = test::writeTempFile("lonely.q", qFile(g));
    test::expectInputError([&] { readPlot3d(test::readFile(lonelyQ), lonelyQ, testLoader(), {}); }, "lonely.q",
                     "this is a PLOT3D q file and no grid file");
    // Over the vertex limit.
    ReadLimits small;
    small.maxVertices = 11;
    test::expectInputError([&] { readPlot3d(good, dir + "/axyz.bin", testLoader(), small); }, "axyz.bin:byte 0",
                     "no plausible PLOT3D grid header");
}

} // namespace
} // namespace tetscan

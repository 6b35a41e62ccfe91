// TetGen .node/.ele (Si, "TetGen, a Delaunay-based quality tetrahedral mesh generator", ACM TOMS 41(2),
// 2015; file formats in the TetGen user manual, section 5.2):
//
//   .node:  nPoints 3 nAttributes hasBoundaryMarker
//           index x y z [attribute ...] [marker]            nPoints rows
//   .ele:   nTetrahedra nodesPerTet(4|10) nAttributes
//           index n0 n1 n2 n3 [n4 .. n9] [attribute ...]    nTetrahedra rows
//
// '#' starts a comment. The first point's index (0 or 1) sets the numbering base of both files;
// point indices must then run consecutively, and in a 1-based file index 0 is an error. Of a 10-node
// tetrahedron only the four corners (written first) are kept. Node attributes become point fields
// "attribute0", "attribute1", ...; the first tetrahedron attribute (TetGen's region number, -A) becomes
// the cell field "region", further ones "region1", ... Boundary markers are boundary markup, like
// Gmsh's surface elements, and are read (checked) but not kept.
#include "mesh/mesh_reader.h"
#include "mesh/text_scanner.h"

#include <filesystem>
#include <string>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

bool endsWith(const std::string &s, const std::string &suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// `path` without ".gz" and without its ".node"/".ele" extension; empty if it has neither.
std::string stem(const std::string &path, bool &isNode, bool &gzipped) {
    std::string p = path;
    gzipped = endsWith(p, ".gz");
    if (gzipped) p.resize(p.size() - 3);
    if (endsWith(p, ".node")) {
        isNode = true;
        return p.substr(0, p.size() - 5);
    }
    if (endsWith(p, ".ele")) {
        isNode = false;
        return p.substr(0, p.size() - 4);
    }
    return {};
}

// The companion file: the same stem with the other extension, compressed like the given one if such a
// file exists, else plain (the loader reports a missing file).
std::string companion(const std::string &base, const char *extension, bool gzipped) {
    std::string plain = base + extension;
    std::error_code ec;
    if (gzipped && fs::is_regular_file(plain + ".gz", ec)) return plain + ".gz";
    if (!gzipped || fs::is_regular_file(plain, ec)) return plain;
    return plain + ".gz";
}

// Bytes the counted rows need at least: each token one character plus a separator.
void checkRowBytes(TextScanner &in, uint64_t rows, uint64_t tokensPerRow, const char *what) {
    const uint64_t minBytes = rows == 0 ? 0 : rows * tokensPerRow * 2 - 1;
    if (minBytes > in.remaining())
        in.fail("header says " + std::to_string(rows) + " " + what + " of " + std::to_string(tokensPerRow) +
                " values, which need at least " + std::to_string(minBytes) + " bytes, but only " +
                std::to_string(in.remaining()) + " remain");
}

void readNodes(std::string_view content, const std::string &path, const ReadLimits &limits, TetMesh &mesh,
               int64_t &base) {
    TextScanner in(content, path);
    in.setCommentChar('#');
    if (in.atEnd()) in.fail("empty file: expected the point count of a TetGen .node file");
    const uint64_t count = in.readCount("point count", limits.maxVertices);
    if (count == 0) in.fail("the .node file has no points (a mesh whose points are in the .ele file is not supported)");
    const int64_t dimension = in.readInt("dimension");
    if (dimension != 3) in.fail("dimension is " + std::to_string(dimension) + ", only 3 is supported");
    const uint64_t attributes = in.readCount("attribute count", 1024);
    const int64_t markers = in.readInt("boundary marker flag");
    if (markers != 0 && markers != 1) in.fail("boundary marker flag must be 0 or 1, got " + std::to_string(markers));
    if (!in.finishLine()) in.fail("unexpected token after the .node header");
    const uint64_t perRow = 4 + attributes + uint64_t(markers);
    checkRowBytes(in, count, perRow, "points");

    mesh.x.resize(count);
    mesh.y.resize(count);
    mesh.z.resize(count);
    std::vector<Field> fields(attributes);
    for (uint64_t a = 0; a < attributes; ++a) {
        fields[a].name = "attribute" + std::to_string(a);
        fields[a].sourceType = "ASCII";
        fields[a].values.resize(count);
    }
    static const char *const kCoordNames[3] = {"the x of a point", "the y of a point", "the z of a point"};
    for (uint64_t p = 0; p < count; ++p) {
        in.skipSpace();
        auto need = [&](uint64_t have) {
            if (!in.lineHasMore())
                in.fail("point row " + std::to_string(p) + " has " + std::to_string(have) + " values, expected " +
                        std::to_string(perRow));
        };
        need(0);
        const int64_t index = in.readInt("point index");
        if (p == 0) {
            if (index != 0 && index != 1) in.fail("the first point index is " + std::to_string(index) + ", expected 0 or 1");
            base = index;
        } else if (index != base + int64_t(p)) {
            if (base == 1 && index == 0) in.fail("point index 0 in a 1-based file (its first point is 1)");
            in.fail("point index " + std::to_string(index) + " out of sequence, expected " +
                    std::to_string(base + int64_t(p)));
        }
        double xyz[3];
        for (int c = 0; c < 3; ++c) {
            need(1 + uint64_t(c));
            xyz[c] = in.readFiniteDouble(kCoordNames[c]);
        }
        mesh.x[p] = xyz[0];
        mesh.y[p] = xyz[1];
        mesh.z[p] = xyz[2];
        for (uint64_t a = 0; a < attributes; ++a) {
            need(4 + a);
            fields[a].values[p] = in.readDouble("a point attribute");
        }
        if (markers) {
            need(4 + attributes);
            in.readInt("boundary marker");
        }
        if (!in.finishLine())
            in.fail("point row " + std::to_string(p) + " has more than " + std::to_string(perRow) + " values");
    }
    if (!in.atEnd()) in.fail("unexpected data after the last of " + std::to_string(count) + " points");
    for (Field &f : fields) mesh.pointFields.push_back(std::move(f));
}

void readElements(std::string_view content, const std::string &path, const ReadLimits &limits, int64_t base,
                  TetMesh &mesh) {
    TextScanner in(content, path);
    in.setCommentChar('#');
    if (in.atEnd()) in.fail("empty file: expected the tetrahedron count of a TetGen .ele file");
    const uint64_t count = in.readCount("tetrahedron count", limits.maxCells);
    const int64_t nodesPerTet = in.readInt("nodes per tetrahedron");
    if (nodesPerTet != 4 && nodesPerTet != 10)
        in.fail("nodes per tetrahedron is " + std::to_string(nodesPerTet) + ", expected 4 or 10");
    const uint64_t attributes = in.readCount("attribute count", 1024);
    if (!in.finishLine()) in.fail("unexpected token after the .ele header");
    const uint64_t perRow = 1 + uint64_t(nodesPerTet) + attributes;
    checkRowBytes(in, count, perRow, "tetrahedra");

    const uint64_t vertexCount = mesh.vertexCount();
    mesh.tets.resize(count);
    std::vector<Field> fields(attributes);
    for (uint64_t a = 0; a < attributes; ++a) {
        fields[a].name = a == 0 ? "region" : "region" + std::to_string(a);
        fields[a].association = FieldAssociation::Cell;
        fields[a].sourceType = "ASCII";
        fields[a].values.resize(count);
    }
    for (uint64_t t = 0; t < count; ++t) {
        in.skipSpace();
        auto need = [&](uint64_t have) {
            if (!in.lineHasMore())
                in.fail("tetrahedron row " + std::to_string(t) + " has " + std::to_string(have) +
                        " values, expected " + std::to_string(perRow));
        };
        need(0);
        const int64_t index = in.readInt("tetrahedron index");
        if (index != base + int64_t(t))
            in.fail("tetrahedron index " + std::to_string(index) + " out of sequence, expected " +
                    std::to_string(base + int64_t(t)));
        for (int64_t c = 0; c < nodesPerTet; ++c) {
            need(1 + uint64_t(c));
            const int64_t node = in.readInt("a point index");
            if (base == 1 && node == 0)
                in.fail("point index 0 in tetrahedron " + std::to_string(index) + " of a 1-based mesh");
            if (node < base || uint64_t(node - base) >= vertexCount)
                in.fail("point index " + std::to_string(node) + " in tetrahedron " + std::to_string(index) +
                        " is out of range [" + std::to_string(base) + ", " +
                        std::to_string(int64_t(vertexCount) + base) + ")");
            if (c < 4) mesh.tets[t][size_t(c)] = Index(node - base);
        }
        for (uint64_t a = 0; a < attributes; ++a) {
            need(1 + uint64_t(nodesPerTet) + a);
            fields[a].values[t] = in.readDouble("a tetrahedron attribute");
        }
        if (!in.finishLine())
            in.fail("tetrahedron row " + std::to_string(t) + " has more than " + std::to_string(perRow) + " values");
    }
    if (!in.atEnd()) in.fail("unexpected data after the last of " + std::to_string(count) + " tetrahedra");
    for (Field &f : fields) mesh.cellFields.push_back(std::move(f));
    mesh.source.inputCells = count;
    if (nodesPerTet == 10) mesh.source.notes.push_back("10-node tetrahedra: kept the 4 corners");
}

} // namespace

TetMesh readTetGen(std::string_view content, const std::string &path, const FileLoader &loader,
                   const ReadLimits &limits) {
    bool isNode = true, gzipped = false;
    const std::string base = stem(path, isNode, gzipped);
    if (base.empty()) throw InputError(path, "", "a TetGen mesh is named NAME.node or NAME.ele");
    const std::string nodePath = isNode ? path : companion(base, ".node", gzipped);
    const std::string elePath = isNode ? companion(base, ".ele", gzipped) : path;
    std::string other = loader(isNode ? elePath : nodePath);

    TetMesh mesh;
    mesh.source.path = nodePath;
    mesh.source.format = "TetGen";
    mesh.source.encoding = "ASCII";
    int64_t indexBase = 0;
    readNodes(isNode ? content : std::string_view(other), nodePath, limits, mesh, indexBase);
    readElements(isNode ? std::string_view(other) : content, elePath, limits, indexBase, mesh);
    mesh.source.notes.push_back(std::string(indexBase == 0 ? "0" : "1") + "-based numbering; elements from " +
                                fs::path(elePath).filename().string());
    return mesh;
}

} // namespace tetscan

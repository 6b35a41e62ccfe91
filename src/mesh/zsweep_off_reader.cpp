// ZSweep/HAVS tetrahedral ".off" (Farias, Mitchell, Silva, "ZSWEEP: an efficient and exact projection
// algorithm for unstructured volume rendering", VVS 2000; format as in ../shared/data/spx/SOURCE.md):
//
//   nVertices
//   nTetrahedra
//   x y z s          nVertices rows; s is a per-vertex scalar, read as the point field "scalar"
//   a b c d          nTetrahedra rows of 0-based vertex indices
//
// Not the Princeton polygon OFF: there is no "OFF" keyword. Decisions (docs/formats-other.md):
// records are one per line and must have exactly four values; blank lines are skipped; '#' starts a
// comment to the end of the line (ZSweep writes none, and '#' cannot start a number, so accepting
// them costs nothing); anything after the last tetrahedron is an error, because it means the counts
// in the header are wrong. Coordinates must be finite; the scalar may be anything (validation reports
// NaN/Inf scalars). Tetrahedra are kept in the file's vertex order (SPX has mixed orientation).
#include "mesh/mesh_reader.h"
#include "mesh/text_scanner.h"

#include <string>

namespace tetscan {

TetMesh readZSweepOff(std::string_view content, const std::string &path, const ReadLimits &limits) {
    TextScanner in(content, path);
    in.setCommentChar('#');
    if (in.atEnd()) in.fail("empty file: expected the vertex count of a ZSweep .off mesh");

    const uint64_t vertexCount = in.readCount("vertex count", limits.maxVertices);
    const uint64_t tetCount = in.readCount("tetrahedron count", limits.maxCells);
    if (!in.finishLine()) in.fail("unexpected token after the tetrahedron count (is this a Princeton OFF file?)");
    // Every row has four tokens of at least one character, three separators and a line end (the
    // last row may omit it): 8 bytes per row is the least the counts can need.
    const uint64_t rows = vertexCount + tetCount;
    const uint64_t minBytes = rows == 0 ? 0 : rows * 8 - 1;
    if (minBytes > in.remaining())
        in.fail("header says " + std::to_string(vertexCount) + " vertices and " + std::to_string(tetCount) +
                " tetrahedra, which need at least " + std::to_string(minBytes) + " bytes, but only " +
                std::to_string(in.remaining()) + " remain");

    TetMesh mesh;
    mesh.source.path = path;
    mesh.source.format = "ZSweep OFF";
    mesh.source.encoding = "ASCII";
    mesh.source.inputCells = tetCount;
    mesh.x.resize(vertexCount);
    mesh.y.resize(vertexCount);
    mesh.z.resize(vertexCount);
    Field scalar;
    scalar.name = "scalar";
    scalar.association = FieldAssociation::Point;
    scalar.sourceType = "ASCII";
    scalar.values.resize(vertexCount);

    static const char *const kVertexNames[4] = {"the x of a vertex", "the y of a vertex", "the z of a vertex",
                                                "the scalar of a vertex"};
    for (uint64_t v = 0; v < vertexCount; ++v) {
        in.skipSpace();
        double values[4];
        for (int c = 0; c < 4; ++c) {
            if (!in.lineHasMore())
                in.fail("vertex " + std::to_string(v) + " has " + std::to_string(c) +
                        " values, expected 4 (x y z scalar)");
            values[c] = c < 3 ? in.readFiniteDouble(kVertexNames[c]) : in.readDouble(kVertexNames[c]);
        }
        if (!in.finishLine()) in.fail("vertex " + std::to_string(v) + " has more than 4 values (x y z scalar)");
        mesh.x[v] = values[0];
        mesh.y[v] = values[1];
        mesh.z[v] = values[2];
        scalar.values[v] = values[3];
    }

    mesh.tets.resize(tetCount);
    for (uint64_t t = 0; t < tetCount; ++t) {
        in.skipSpace();
        for (int c = 0; c < 4; ++c) {
            if (!in.lineHasMore())
                in.fail("tetrahedron " + std::to_string(t) + " has " + std::to_string(c) +
                        " vertex indices, expected 4");
            const long long line = in.line();
            const int64_t index = in.readInt("vertex index");
            if (index < 0 || uint64_t(index) >= vertexCount)
                throw InputError(path, lineWhere(line),
                                 "vertex index " + std::to_string(index) + " of tetrahedron " + std::to_string(t) +
                                     " is out of range [0, " + std::to_string(vertexCount) + ")");
            mesh.tets[t][c] = Index(index);
        }
        if (!in.finishLine()) in.fail("tetrahedron " + std::to_string(t) + " has more than 4 vertex indices");
    }
    if (!in.atEnd())
        in.fail("unexpected data after the last of " + std::to_string(tetCount) +
                " tetrahedra (the header counts are smaller than the data)");
    mesh.pointFields.push_back(std::move(scalar));
    return mesh;
}

} // namespace tetscan

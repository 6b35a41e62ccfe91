// FaceTable: the distinct triangles of a tetrahedral mesh, each with its two incident tetrahedra.
//
// This is what the Scanline Z-buffer renderer consumes (paper, section 2: "the set of distinct
// triangles can be extracted easily from this tetrahedral data set"). A face stores its vertices in
// ascending order (v0 < v1 < v2); its reference normal is n = (p1 - p0) x (p2 - p0). `tetAbove` is the
// tetrahedron on the side n points to, `tetBelow` the one on the other side; kOutside marks the
// exterior. A ray with direction d crossing the face enters tetAbove if dot(d, n) > 0, else tetBelow.
//
// Sides are decided combinatorially from each tetrahedron's orientation sign, so the table is exact
// for any vertex order. Precondition: every tetrahedron has a non-zero orientation sign (repair drops
// zero-volume ones first); `orientationSigns` gives it per tet (+1 or -1), or all +1 when empty.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tetscan {

constexpr int32_t kOutside = -1;

struct FaceTable {
    std::vector<std::array<Index, 3>> vertices; // ascending per face
    std::vector<int32_t> tetAbove;
    std::vector<int32_t> tetBelow;

    size_t size() const { return vertices.size(); }
    bool isBoundary(size_t f) const { return tetAbove[f] == kOutside || tetBelow[f] == kOutside; }
    size_t boundaryCount() const;
};

// Faces that break the two-tets-per-face rule, found while building the table.
struct FaceTableDefects {
    std::vector<size_t> overShared;   // face ids with more than two incident tets
    std::vector<size_t> sameSide;     // face ids whose two tets lie on the same side (overlapping cells)
    uint64_t overSharedCount = 0;
    uint64_t sameSideCount = 0;
    bool ok() const { return overSharedCount == 0 && sameSideCount == 0; }
};

// The most tetrahedra buildFaceTable takes: its occurrence indices 4 t + k are 32-bit (half the memory of
// 64-bit ones, in its two largest arrays). 1,073,741,823.
constexpr size_t kFaceTableMaxTets = size_t(0xFFFFFFFFu) / 4;
// Throws InputError (naming `path`, the count and the limit) when a mesh of `tetCount` tetrahedra is over it.
void requireFaceTableCapacity(size_t tetCount, const std::string &path);

// Builds the table in O(n + largest vertex id) time for meshes without hub vertices (a counting sort of the
// face occurrences by smallest vertex; a bucket of more than a few dozen is sorted in O(m log m)).
// Faces are numbered in order of first appearance (tet 0's faces first), so the result is deterministic.
FaceTable buildFaceTable(const TetMesh &mesh, const std::vector<int8_t> &orientationSigns = {},
                         FaceTableDefects *defects = nullptr);

} // namespace tetscan

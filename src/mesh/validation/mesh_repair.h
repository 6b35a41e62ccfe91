// The repairs applied before rendering (SPEC section 3), with exact orientation predicates (CGAL):
// inverted tetrahedra are re-oriented (two vertices swapped), zero-volume tetrahedra and tetrahedra
// that repeat a vertex are dropped (they contribute nothing), unused vertices are counted and ignored.
// Afterwards every tetrahedron has exactly positive orientation det[p1-p0, p2-p0, p3-p0] > 0.
#pragma once

#include "mesh/tet_mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tetscan {

struct RepairReport {
    uint64_t reoriented = 0;
    uint64_t droppedZeroVolume = 0;
    uint64_t droppedRepeatedVertex = 0;
    uint64_t droppedNonFinite = 0; // tets touching a NaN/Inf vertex (readers reject those; built meshes may not)
    uint64_t unusedVertices = 0;
    std::vector<uint64_t> firstReoriented;   // original tet ids, at most 8
    std::vector<uint64_t> firstDropped;      // original tet ids, at most 8
    bool changed() const { return reoriented || droppedZeroVolume || droppedRepeatedVertex || droppedNonFinite; }
    // One line per kind of repair, e.g. "re-oriented 12,924 inverted tetrahedra (first: 0, 1, 2)".
    std::vector<std::string> messages() const;
};

// Repairs in place; cell fields follow their tetrahedra when some are dropped.
RepairReport repairForRendering(TetMesh &mesh);

} // namespace tetscan

// Distinct faces and boundary faces (faces of exactly one tetrahedron) of a tetrahedron list, by
// incidence alone: no orientation is needed, so it also counts meshes with inverted or zero-volume
// tetrahedra the way their files define them. Used by `tetscan info` and the validator; no CGAL.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tetscan {

struct FaceCounts {
    uint64_t faces = 0;
    uint64_t boundaryFaces = 0;
};

// Tetrahedra that repeat a vertex id are skipped (they are not simplices).
FaceCounts countFaces(const std::vector<std::array<Index, 4>> &tets);

} // namespace tetscan

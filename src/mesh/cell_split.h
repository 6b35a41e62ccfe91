// Conforming splits of hexahedra, wedges and pyramids into tetrahedra.
//
// Neighbouring cells must agree on the diagonal of every shared quadrilateral face; otherwise the
// split mesh has cracks and overlaps. The rule here is Dompierre et al., "How to subdivide pyramids,
// prisms and hexahedra into tetrahedra" (IMR 1999): each quad face is cut along the diagonal through its
// smallest global vertex index, which depends only on the face, so both neighbours agree.
// Vertex order follows VTK (VTK_HEXAHEDRON 12, VTK_WEDGE 13, VTK_PYRAMID 14): the first face
// ((0,1,2,3), (0,1,2), (0,1,2,3)) is counter-clockwise seen from the opposite face or apex, so a
// positively oriented cell yields tetrahedra with det[p1-p0, p2-p0, p3-p0] > 0.
//
// No interior (Steiner) point is ever needed: once the hexahedron is rotated so that its smallest
// index sits at corner 0, the three faces at corner 0 are all cut through it, which leaves only the
// eight configurations of the three faces at corner 6, and each of them splits into 5 or 6 tetrahedra
// (cell_split.cpp gives the construction; tests/cell_split_test.cpp checks all 8! labellings).
// Tetrahedra that would repeat a vertex id (a cell collapsed in the file, e.g. a wedge written as a
// hexahedron) have zero volume and are not emitted.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cstddef>
#include <vector>

namespace tetscan {

// Each appends the tetrahedra of one cell to mesh.tets (vertex ids only; no vertex is added) and
// returns how many it appended, so a reader can repeat a cell field value for each of them.
size_t splitHexahedron(const std::array<Index, 8> &v, TetMesh &mesh);
size_t splitWedge(const std::array<Index, 6> &v, TetMesh &mesh);
size_t splitPyramid(const std::array<Index, 5> &v, TetMesh &mesh);

} // namespace tetscan

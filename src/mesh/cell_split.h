// Conforming splits of hexahedra, wedges and pyramids into tetrahedra.
//
// Neighbouring cells must agree on the diagonal of every shared quadrilateral face; otherwise the
// split mesh has cracks and overlaps. The rule here is Dompierre et al., "How to subdivide pyramids,
// prisms and hexahedra into tetrahedra" (IMR 1999): each quad face is cut along the diagonal through its
// smallest global vertex index, which depends only on the face, so both neighbours agree.
// Vertex order follows VTK (VTK_HEXAHEDRON 12, VTK_WEDGE 13, VTK_PYRAMID 14).
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <vector>

namespace tetscan {

// Appends the tetrahedra of one cell. A hexahedron whose diagonal choices admit no split without an
// interior point gets one at its vertex average: `mesh` receives the new vertex (with point fields
// interpolated) through appendSteinerPoint, so the mesh is passed in.
void splitHexahedron(const std::array<Index, 8> &v, TetMesh &mesh);
void splitWedge(const std::array<Index, 6> &v, TetMesh &mesh);
void splitPyramid(const std::array<Index, 5> &v, TetMesh &mesh);

} // namespace tetscan

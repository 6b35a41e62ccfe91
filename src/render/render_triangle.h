// RenderTriangle: one face of the face table with everything the renderer needs, self-contained so
// that triangles can be distributed and exchanged between ranks without the mesh (paper, section 3:
// "each processor receives a distinct set of N_T / P triangles").
#pragma once

#include "core/vec3.h"
#include "mesh/face_table.h"
#include "scene/scene.h"

#include <cstdint>
#include <vector>

namespace tetscan {

struct RenderTriangle {
    Vec3 p[3];               // positions of the face's vertices (ascending global vertex id)
    double s[3];             // point scalar at each vertex (0 for cell data)
    int32_t tetAbove;        // tet on the side of n = (p1 - p0) x (p2 - p0), or kOutside
    int32_t tetBelow;
    double cellAbove = 0;    // cell scalar of tetAbove / tetBelow (cell data only)
    double cellBelow = 0;
    // Gradient of the linear point field inside tetAbove / tetBelow (zero for cell data or outside): used
    // to extrapolate the field back to the eye when the eye is inside that tetrahedron.
    Vec3 gradAbove, gradBelow;
    uint32_t faceId;         // global face id: the fixed tie-breaking key (SPEC section 5)
};

// One RenderTriangle per face of `faces`, in face order.
std::vector<RenderTriangle> buildRenderTriangles(const TetMesh &mesh, const FaceTable &faces,
                                                 const ScalarBinding &scalar);

} // namespace tetscan

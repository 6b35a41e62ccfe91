// FrameSetup: from a loaded scene to what the renderer consumes: the face table's triangles with their
// field data, and the scene radius that places the near plane. Shared by `tetscan render`, the MPI
// driver and the benchmarks, so that every caller renders exactly the same triangles.
#pragma once

#include "render/opacity_culling.h"
#include "render/render_triangle.h"
#include "scene/scene.h"

#include <vector>

namespace tetscan {

struct FrameSetup {
    std::vector<RenderTriangle> triangles; // every face of the mesh
    TetScalarRanges ranges;                // for cullByOpacity with any transfer function
    size_t boundaryFaces = 0;
    double sceneRadius = 1; // half the mesh's bounding-box diagonal
};

// Builds the face table and one RenderTriangle per face. Throws InputError (naming the mesh) if the mesh
// is not a valid tetrahedral complex: faces shared by more than two tetrahedra or overlapping neighbours.
FrameSetup setUpFrame(const Scene &scene);

} // namespace tetscan

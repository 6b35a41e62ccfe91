#include "render/frame_setup.h"

#include "core/error.h"
#include "mesh/face_table.h"

namespace tetscan {

FrameSetup setUpFrame(const Scene &scene) {
    FaceTableDefects defects;
    const FaceTable faces = buildFaceTable(scene.mesh, {}, &defects);
    if (!defects.ok())
        throw InputError(scene.mesh.source.path, "",
                         "the mesh is not a valid tetrahedral complex (" + std::to_string(defects.overSharedCount) +
                             " faces shared by more than two tetrahedra, " + std::to_string(defects.sameSideCount) +
                             " overlapping neighbours); run `tetscan validate` for details");
    FrameSetup frame;
    frame.triangles = buildRenderTriangles(scene.mesh, faces, scene.scalar);
    frame.ranges = tetScalarRanges(scene.mesh, scene.scalar);
    frame.boundaryFaces = faces.boundaryCount();
    const double diagonal = scene.mesh.bounds().diagonal();
    frame.sceneRadius = diagonal > 0 ? 0.5 * diagonal : 1.0;
    return frame;
}

} // namespace tetscan

#include "render/frame_setup.h"

#include "core/error.h"
#include "mesh/face_table.h"

#include <cmath>
#include <cstdio>

namespace tetscan {

namespace {

std::string scientific(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
}

void checkCoordinateRange(const Scene &scene) {
    const TetMesh &mesh = scene.mesh;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        if (beyondExactRange(mesh.position(Index(v))))
            throw InputError(mesh.source.path, "",
                             "vertex " + std::to_string(v) + " has a coordinate beyond +-" + scientific(kMaxExactCoordinate) +
                                 ", the range in which the renderer's coverage predicates are exact");
    }
    const double size = mesh.bounds().diagonal();
    if (mesh.vertexCount() > 0 && size < kMinExactMeshSize)
        throw InputError(mesh.source.path, "",
                         "the mesh is " + scientific(size) + " across, below " + scientific(kMinExactMeshSize) +
                             ", the smallest size at which the renderer's coverage predicates are exact");
    if (scene.camera) {
        if (beyondExactRange(scene.camera->eye()))
            throw UsageError("the eye has a coordinate beyond +-" + scientific(kMaxExactCoordinate) +
                             ", the range in which the renderer's coverage predicates are exact");
    }
}

} // namespace

FrameSetup setUpFrame(const Scene &scene) {
    checkCoordinateRange(scene);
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

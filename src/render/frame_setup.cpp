#include "render/frame_setup.h"

#include "core/error.h"
#include "mesh/face_table.h"

#include <cmath>
#include <cstdio>

namespace tetscan {

namespace {

// The exact coverage predicates (render/pixel_rays.h) are degree-3 polynomials of coordinate differences
// and camera vectors, scaled by W H <= 2^32; Shewchuk's expansions are exact while no product overflows or
// underflows. Coordinates within 1e90 keep every product below ~1e280, and a scene at least 1e-90 across
// keeps the differences that matter far above the subnormal range (2.2e-308) in a product of three.
constexpr double kMaxCoordinate = 1e90;
constexpr double kMinSceneSize = 1e-90;

std::string scientific(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
}

void checkCoordinateRange(const Scene &scene) {
    const TetMesh &mesh = scene.mesh;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        const Vec3 p = mesh.position(Index(v));
        if (std::fabs(p.x) > kMaxCoordinate || std::fabs(p.y) > kMaxCoordinate || std::fabs(p.z) > kMaxCoordinate)
            throw InputError(mesh.source.path, "",
                             "vertex " + std::to_string(v) + " has a coordinate beyond +-" + scientific(kMaxCoordinate) +
                                 ", the range in which the renderer's coverage predicates are exact");
    }
    const double size = mesh.bounds().diagonal();
    if (mesh.vertexCount() > 0 && size < kMinSceneSize)
        throw InputError(mesh.source.path, "",
                         "the mesh is " + scientific(size) + " across, below " + scientific(kMinSceneSize) +
                             ", the smallest size at which the renderer's coverage predicates are exact");
    if (scene.camera) {
        const Vec3 e = scene.camera->eye();
        if (std::fabs(e.x) > kMaxCoordinate || std::fabs(e.y) > kMaxCoordinate || std::fabs(e.z) > kMaxCoordinate)
            throw UsageError("the eye has a coordinate beyond +-" + scientific(kMaxCoordinate) +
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

// Scene: what a render needs besides the mesh geometry: the scalar bound to the mesh, the camera and
// the transfer function. Built by cli/ from the command line; consumed by render/ and oracle/.
#pragma once

#include "mesh/tet_mesh.h"
#include "scene/camera.h"
#include "scene/transfer_function.h"

#include <optional>
#include <string>
#include <vector>

namespace tetscan {

// The scalar the renderers integrate: per vertex (linear inside each tet) or per cell (constant).
struct ScalarBinding {
    std::string name;
    FieldAssociation association = FieldAssociation::Point;
    std::vector<double> values;
    double lo = 0, hi = 0; // range over all values
};

// Binds field `name` (empty: the default field). A mesh without any field gets a constant 0 point
// field named "(none)". Throws InputError if the named field does not exist or holds NaN or Inf
// (policy: non-finite scalars are rejected, naming the first offending entity; see docs/formats.md).
ScalarBinding bindScalar(const TetMesh &mesh, const std::string &name);

// The default transfer function's unit distance: the mean tetrahedron edge length estimated from the
// volume of the bounding box, so that one cell at full opacity is about as opaque as alpha (ParaView
// picks its "scalar opacity unit distance" from the cell size the same way).
double defaultUnitDistance(const TetMesh &mesh);

struct Scene {
    TetMesh mesh;
    ScalarBinding scalar;
    std::optional<Camera> camera;
    std::optional<TransferFunction> tf;
};

} // namespace tetscan

#include "scene/scene.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace tetscan {

ScalarBinding bindScalar(const TetMesh &mesh, const std::string &name) {
    ScalarBinding b;
    const Field *f = mesh.findField(name);
    if (!f) {
        if (!name.empty()) {
            std::string known;
            for (const Field &g : mesh.pointFields) known += (known.empty() ? "" : ", ") + g.name;
            for (const Field &g : mesh.cellFields) known += (known.empty() ? "" : ", ") + g.name;
            throw InputError(mesh.source.path, "",
                             "no field named \"" + name + "\" (fields: " + (known.empty() ? "none" : known) + ")");
        }
        b.name = "(none)";
        b.association = FieldAssociation::Point;
        b.values.assign(mesh.vertexCount(), 0.0);
        return b;
    }
    b.name = f->name;
    b.association = f->association;
    const size_t n = f->count();
    b.values.resize(n);
    b.lo = std::numeric_limits<double>::infinity();
    b.hi = -b.lo;
    for (size_t i = 0; i < n; ++i) {
        double v = f->scalar(i);
        if (!std::isfinite(v))
            throw InputError(mesh.source.path, "",
                             "field \"" + f->name + "\" is not finite at " +
                                 (f->association == FieldAssociation::Point ? "vertex " : "cell ") + std::to_string(i));
        b.values[i] = v;
        b.lo = std::min(b.lo, v);
        b.hi = std::max(b.hi, v);
    }
    if (n == 0) b.lo = b.hi = 0;
    return b;
}

double defaultUnitDistance(const TetMesh &mesh) {
    BBox box = mesh.bounds();
    if (box.empty() || mesh.tetCount() == 0) return 1.0;
    Vec3 e = box.extent();
    double volume = std::max(e.x, 1e-300) * std::max(e.y, 1e-300) * std::max(e.z, 1e-300);
    // A regular tet of edge l has volume l^3 / (6 sqrt 2).
    double l = std::cbrt(volume / double(mesh.tetCount()) * 6.0 * std::sqrt(2.0));
    if (!(l > 0) || !std::isfinite(l)) l = box.diagonal() > 0 ? box.diagonal() / 100.0 : 1.0;
    return l;
}

} // namespace tetscan

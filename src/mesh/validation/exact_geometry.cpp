#include "mesh/validation/exact_geometry.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace tetscan {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
Kernel::Point_3 toPoint(const Vec3 &p) { return {p.x, p.y, p.z}; }
} // namespace

int exactOrientation(const Vec3 &a, const Vec3 &b, const Vec3 &c, const Vec3 &d) {
    // CGAL::orientation(p, q, r, s) is the sign of det[q - p, r - p, s - p] (CGAL Kernel_23 manual).
    return int(CGAL::orientation(toPoint(a), toPoint(b), toPoint(c), toPoint(d)));
}

std::vector<int8_t> exactOrientationSigns(const TetMesh &mesh) {
    std::vector<int8_t> signs(mesh.tetCount(), 0);
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        const std::array<Index, 4> &tet = mesh.tets[t];
        if (repeatsVertex(tet)) continue;
        bool finite = true;
        for (Index v : tet) finite = finite && hasFinitePosition(mesh, v);
        if (!finite) continue;
        signs[t] = int8_t(exactOrientation(mesh.position(tet[0]), mesh.position(tet[1]), mesh.position(tet[2]),
                                           mesh.position(tet[3])));
    }
    return signs;
}

} // namespace tetscan

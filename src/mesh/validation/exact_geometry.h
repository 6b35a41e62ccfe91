// Exact geometric predicates for validation and repair, on CGAL's filtered kernel
// (Exact_predicates_inexact_constructions_kernel: interval arithmetic first, exact arithmetic when the
// interval cannot decide the sign, so every answer is the sign of the exact value on the double inputs).
// This header exposes no CGAL type, so only the .cpp files of this folder include CGAL.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace tetscan {

// Exact sign of det[b - a, c - a, d - a]: +1, 0 or -1. Precondition: finite coordinates.
int exactOrientation(const Vec3 &a, const Vec3 &b, const Vec3 &c, const Vec3 &d);

// Per tetrahedron: the exact orientation sign, with 0 also for a tetrahedron that repeats a vertex id
// or touches a vertex with a non-finite coordinate (neither has a meaningful orientation).
std::vector<int8_t> exactOrientationSigns(const TetMesh &mesh);

// True if the vertex has finite coordinates.
inline bool hasFinitePosition(const TetMesh &mesh, Index v) {
    return std::isfinite(mesh.x[v]) && std::isfinite(mesh.y[v]) && std::isfinite(mesh.z[v]);
}

// True if the tetrahedron repeats a vertex id.
inline bool repeatsVertex(const std::array<Index, 4> &t) {
    return t[0] == t[1] || t[0] == t[2] || t[0] == t[3] || t[1] == t[2] || t[1] == t[3] || t[2] == t[3];
}

} // namespace tetscan

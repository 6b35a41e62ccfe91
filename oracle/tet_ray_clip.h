// The chord of a ray through one tetrahedron, in double precision, independent of Embree (which only
// proposes candidate tetrahedra) and of the production face table.
//
// The ray x(t) = origin + t direction, t >= 0, is clipped against the four face planes of a positively
// oriented tetrahedron (det[p1 - p0, p2 - p0, p3 - p0] > 0, which the renderer's repairs guarantee):
// each plane crossing raises the entry or lowers the exit, slab-style.
//
// Consistency between neighbours (what makes edges and vertices safe):
//   - A face is always evaluated from its vertices in ascending id order (normal = (b - a) x (c - a),
//     crossing t = n.(a - o) / n.d), so the two tetrahedra sharing a face get bit-identical crossings:
//     where one chord ends, the next starts, with no gap and no overlap.
//   - A ray lying exactly in a face plane (n.d == 0 and n.(a - o) == 0) belongs to the tetrahedron on
//     the side the plane's normal points to when the normal is signed so that its first non-zero
//     component is positive: the rule of an infinitesimal shift of the ray by eps (1, eps, eps^2)
//     (simulation of simplicity, Edelsbrunner and Muecke 1990). Exactly one of two neighbours owns the
//     shared plane, so a ray along a face or an edge is counted once, never twice or not at all.
//   - A tetrahedron touched at a single point or along an edge only gets an empty chord (tExit <= tEnter)
//     and is dropped: it contributes nothing.
#pragma once

#include "mesh/tet_mesh.h"
#include "scene/camera.h"

#include <optional>
#include <vector>

namespace tetscan {

struct TetChord {
    double tEnter = 0, tExit = 0; // ray parameters, 0 <= tEnter < tExit
};

// The part of the ray with t >= 0 inside tetrahedron `tet`, or nothing if it is empty or one point.
std::optional<TetChord> clipRayToTet(const TetMesh &mesh, Index tet, const Ray &ray);

// The barycentric (linear) interpolation of per-vertex `values` at `p`, a point of the tetrahedron
// (within rounding): barycentric coordinates are clamped to [0, 1] and renormalised, so the result lies
// within the range of the four vertex values.
double interpolateInTet(const TetMesh &mesh, Index tet, const std::vector<double> &values, Vec3 p);

} // namespace tetscan

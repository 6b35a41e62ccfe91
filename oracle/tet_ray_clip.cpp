#include "oracle/tet_ray_clip.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace tetscan {

namespace {

// The faces of a positively oriented tetrahedron, opposite vertex k, in the vertex order whose right-hand
// normal points outwards (check with p = 0, e1, e2, e3: face 0 = (e1, e2, e3) has normal (1, 1, 1)).
constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// The sign of n.w for the infinitesimal shift w = eps (1, eps, eps^2): the sign of n's first non-zero
// component (0 only for n == 0, a degenerate face).
int shiftSign(Vec3 n) {
    for (int i = 0; i < 3; ++i) {
        if (n[i] > 0) return 1;
        if (n[i] < 0) return -1;
    }
    return 0;
}

} // namespace

std::optional<TetChord> clipRayToTet(const TetMesh &mesh, Index tet, const Ray &ray) {
    const std::array<Index, 4> &v = mesh.tets[tet];
    double tEnter = 0, tExit = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
        Index ids[3] = {v[size_t(kOutwardFace[k][0])], v[size_t(kOutwardFace[k][1])], v[size_t(kOutwardFace[k][2])]};
        // Sort the ids ascending, tracking the permutation's parity: an odd permutation flips the normal.
        bool flipped = false;
        if (ids[0] > ids[1]) std::swap(ids[0], ids[1]), flipped = !flipped;
        if (ids[1] > ids[2]) std::swap(ids[1], ids[2]), flipped = !flipped;
        if (ids[0] > ids[1]) std::swap(ids[0], ids[1]), flipped = !flipped;
        const Vec3 a = mesh.position(ids[0]);
        const Vec3 n = cross(mesh.position(ids[1]) - a, mesh.position(ids[2]) - a); // canonical normal
        // Inward normal = inwardSign * n: the canonical normal is outward unless the sort flipped it.
        const double inwardSign = flipped ? 1.0 : -1.0;
        const double den = dot(n, ray.direction);
        const double num = dot(n, a - ray.origin);
        // Inside this face's half-space: inwardSign * (t den - num) >= 0.
        if (den != 0) {
            const double tCross = num / den;
            if (inwardSign * den > 0)
                tEnter = std::max(tEnter, tCross);
            else
                tExit = std::min(tExit, tCross);
        } else if (num != 0) {
            if (inwardSign * num > 0) return std::nullopt; // parallel, outside
        } else {
            // The ray lies in the face plane: owned by the tetrahedron the shifted ray moves into.
            if (shiftSign(n) * inwardSign <= 0) return std::nullopt;
        }
        if (!(tExit > tEnter)) return std::nullopt;
    }
    return TetChord{tEnter, tExit};
}

double interpolateInTet(const TetMesh &mesh, Index tet, const std::vector<double> &values, Vec3 p) {
    const std::array<Index, 4> &v = mesh.tets[tet];
    const Vec3 p0 = mesh.position(v[0]);
    const Vec3 e1 = mesh.position(v[1]) - p0, e2 = mesh.position(v[2]) - p0, e3 = mesh.position(v[3]) - p0;
    const Vec3 q = p - p0;
    const double det = dot(e1, cross(e2, e3));
    double w[4];
    w[1] = dot(q, cross(e2, e3)) / det;
    w[2] = dot(e1, cross(q, e3)) / det;
    w[3] = dot(e1, cross(e2, q)) / det;
    w[0] = 1 - w[1] - w[2] - w[3];
    double sum = 0;
    for (double &wk : w)
        sum += (wk = std::min(1.0, std::max(0.0, wk)));
    double s = 0;
    for (int k = 0; k < 4; ++k)
        s += w[k] * values[v[size_t(k)]];
    return s / sum;
}

} // namespace tetscan

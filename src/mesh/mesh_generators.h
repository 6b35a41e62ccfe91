// Analytic mesh generators: small meshes whose geometry, topology and field are known in closed form, for
// the analytic integrator tests (STYLE.md "Tests": a single tetrahedron, a homogeneous slab, a linear
// field), the aligned-lattice stress cases of issue 7, and property tests (valid by construction).
//
// Every generator returns a TetMesh in which
//   - every tetrahedron is positively oriented, det[p1 - p0, p2 - p0, p3 - p0] > 0 (VTK convention),
//   - the tetrahedra form a conforming mesh (every interior face is shared by exactly two of them),
//   - every vertex is used,
//   - there is one point field, named by the caller (default kDefaultFieldName), sampled from a function of
//     position at the vertices. A linear function a·p + b is reproduced exactly by the renderer's barycentric
//     interpolation, which is what makes closed-form integrals possible.
// Bad parameters (zero counts, non-positive or non-finite spacing, a jitter over the proven bound) throw
// std::invalid_argument with a message naming the parameter.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>

namespace tetscan {

constexpr const char *kDefaultFieldName = "scalar";

// A scalar function of position that generators sample at the vertices.
using PointFunction = std::function<double(Vec3)>;

// f(p) = dot(gradient, p) + offset: exact under linear (barycentric) interpolation.
struct LinearFunction {
    Vec3 gradient{1, 0, 0};
    double offset = 0;
    double operator()(Vec3 p) const { return dot(gradient, p) + offset; }
};

inline PointFunction constantFunction(double value) {
    return [value](Vec3) { return value; };
}

// Appends a point field `name` with f evaluated at every vertex.
void addPointField(TetMesh &mesh, const std::string &name, const PointFunction &f);

// One tetrahedron with the given corners and vertex values. If the corners are negatively oriented,
// corners 1 and 2 (and their values) are swapped so that the result is positive; coplanar corners
// (det exactly 0 in double) throw. Default: the unit corner tetrahedron with values 0, 1, 2, 3.
TetMesh
singleTetrahedron(const std::array<Vec3, 4> &corners = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}},
                  const std::array<double, 4> &values = {0, 1, 2, 3}, const std::string &fieldName = kDefaultFieldName);

// How each cube of a grid is cut into tetrahedra.
enum class CubeSplit {
    // 5 per cube: four corner tets and a central one, with the orientation of the split alternating with
    // the parity of i + j + k so that neighbouring cubes cut their shared face along the same diagonal.
    // The exact recipe (corner order and tet order) of ../shared/data/bluntfin/SOURCE.md.
    Five,
    // 6 per cube, all sharing the main diagonal c0-c7 (corner (0,0,0) to (1,1,1) of the cube). Every face is
    // cut along the diagonal through its lowest corner, the same in every cube, so the grid conforms.
    Six,
};

constexpr int tetsPerCube(CubeSplit split) { return split == CubeSplit::Five ? 5 : 6; }

// A block of nx * ny * nz axis-aligned cubes (boxes of size `spacing`) starting at `origin`.
// Vertex (i, j, k) has id i + (nx+1) * (j + (ny+1) * k) and position origin + (i, j, k) * spacing
// (componentwise). Cubes are emitted k slowest, i fastest, tetsPerCube(split) tets each, in the recipe
// order. Counts: (nx+1)(ny+1)(nz+1) vertices, tetsPerCube * nx*ny*nz tets, 2*(2*nx*ny + 2*ny*nz + 2*nx*nz)
// boundary triangles. Default field: f(p) = x + 2y + 3z, linear.
TetMesh cubeGrid(int nx, int ny, int nz, Vec3 origin = {0, 0, 0}, Vec3 spacing = {1, 1, 1},
                 CubeSplit split = CubeSplit::Five, const PointFunction &field = LinearFunction{{1, 2, 3}, 0},
                 const std::string &fieldName = kDefaultFieldName);

// The box [lo, hi] as an n * n * n cube grid (5-split) with the constant field `value`: the homogeneous
// slab whose integral along any ray is value-dependent only through the chord length.
TetMesh homogeneousSlab(Vec3 lo, Vec3 hi, double value, int cellsPerAxis = 1,
                        const std::string &fieldName = kDefaultFieldName);

// A U-shaped block, extruded along z: a (3n) * (3n) * n cube grid without the notch of cubes
// i in [n, 2n), j in [n, 3n), so the opening faces +y. A ray along x through the arms (n*h_y < y < 3n*h_y)
// leaves the mesh at x = origin.x + n*h_x and re-enters at origin.x + 2n*h_x: the gap contributes nothing.
// Vertices are exactly those of the full grid that the remaining cubes use, numbered in grid order.
TetMesh nonConvexU(int n, Vec3 origin = {0, 0, 0}, Vec3 spacing = {1, 1, 1}, CubeSplit split = CubeSplit::Five,
                   const PointFunction &field = LinearFunction{{1, 2, 3}, 0},
                   const std::string &fieldName = kDefaultFieldName);

// The largest jitter fraction for which jitteredGrid is proven to keep every tet positive (about 0.0302).
//
// Derivation (in cube units; an axis scaling diag(hx, hy, hz) multiplies every determinant by hx*hy*hz > 0,
// so the sign question is the same for the unit cube). Every tet of either split has edge vectors a, b, c
// from its first vertex with |a|, |b|, |c| <= sqrt(3) and D = det[a, b, c] >= 1 (the 5-split's corner tets
// and every 6-split tet have D = 1, the central 5-split tet D = 2). If every vertex moves by at most
// `fraction` per axis, each edge vector changes by da with |da|_inf <= 2*fraction, so |da| <= 2*sqrt(3)*fraction.
// det is multilinear: det[a+da, b+db, c+dc] - det[a, b, c] is a sum of 7 determinants each having at least
// one perturbation column; bounding each by Hadamard's inequality (|det[u,v,w]| <= |u||v||w|) gives
//   |change| <= (|a|+|da|)(|b|+|db|)(|c|+|dc|) - |a||b||c| <= 3*sqrt(3) * ((1 + 2*fraction)^3 - 1).
// The determinant stays positive if this is < 1, i.e. fraction < ((1 + 1/(3*sqrt(3)))^(1/3) - 1) / 2.
double maxJitterFraction();

// A cube grid (as cubeGrid) whose interior vertices are moved by independent uniform offsets in
// [-fraction, fraction] * spacing per axis, from a seeded generator (splitmix64; identical on every platform).
// Boundary vertices stay put, so the boundary is still the box and has the same boundary triangles.
// fraction must be in [0, maxJitterFraction()): then every tet is positive with det >= hx*hy*hz * (1 - bound),
// see maxJitterFraction. The field is sampled at the jittered positions.
TetMesh jitteredGrid(int nx, int ny, int nz, double fraction, uint64_t seed, Vec3 origin = {0, 0, 0},
                     Vec3 spacing = {1, 1, 1}, CubeSplit split = CubeSplit::Five,
                     const PointFunction &field = LinearFunction{{1, 2, 3}, 0},
                     const std::string &fieldName = kDefaultFieldName);

// Geometry transforms. Fields travel with their vertices unchanged (a field f(p) becomes f(T^-1(p'))),
// orientation is preserved, and the source info is kept.
TetMesh translated(const TetMesh &mesh, Vec3 offset);
// factor must be finite and > 0 (a negative factor would invert every tet).
TetMesh scaled(const TetMesh &mesh, double factor);

// The same mesh with vertex order, tet order and each tet's vertex order shuffled by a seeded generator:
// vertices and tets by uniform random permutations (point and cell fields follow them), each tet's corners
// by one of the 12 even permutations of four, so every orientation is kept. Geometry, topology and the
// field as a function of position are unchanged; only numbering differs.
TetMesh permuted(const TetMesh &mesh, uint64_t seed);

} // namespace tetscan

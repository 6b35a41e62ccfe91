// Dompierre, Labbé, Vallet, Camarero, "How to subdivide pyramids, prisms and hexahedra into
// tetrahedra", 8th International Meshing Roundtable, 1999. Every quadrilateral face is cut along the
// diagonal through its smallest vertex id; each cell is first rotated (a proper symmetry, so the
// orientation is kept) to put its smallest id at corner 0, then split by a fixed table.
#include "mesh/cell_split.h"

#include <algorithm>

namespace tetscan {
namespace {

bool distinct(const std::array<Index, 4> &t) {
    return t[0] != t[1] && t[0] != t[2] && t[0] != t[3] && t[1] != t[2] && t[1] != t[3] && t[2] != t[3];
}

size_t emit(TetMesh &mesh, Index a, Index b, Index c, Index d) {
    std::array<Index, 4> t{a, b, c, d};
    if (!distinct(t)) return 0;
    mesh.tets.push_back(t);
    return 1;
}

// True if the quad (a, b, c, d) (in cyclic order) is cut along a-c, i.e. the smallest of its ids is a or c.
// Ties (a collapsed face) go to a-c; both neighbours list the same ids, so they still agree.
bool cutThroughAC(Index a, Index b, Index c, Index d) { return std::min(a, c) <= std::min(b, d); }

} // namespace

size_t splitPyramid(const std::array<Index, 5> &v, TetMesh &mesh) {
    if (cutThroughAC(v[0], v[1], v[2], v[3]))
        return emit(mesh, v[0], v[1], v[2], v[4]) + emit(mesh, v[0], v[2], v[3], v[4]);
    return emit(mesh, v[1], v[2], v[3], v[4]) + emit(mesh, v[1], v[3], v[0], v[4]);
}

size_t splitWedge(const std::array<Index, 6> &v, TetMesh &mesh) {
    // The six proper symmetries of the wedge as "new corner i = old corner kRot[r][i]": three turns of
    // the triangles, and the same after swapping the triangles (which reverses their order so the
    // first triangle still faces the second).
    static constexpr int kRot[6][6] = {{0, 1, 2, 3, 4, 5}, {1, 2, 0, 4, 5, 3}, {2, 0, 1, 5, 3, 4},
                                       {3, 5, 4, 0, 2, 1}, {4, 3, 5, 1, 0, 2}, {5, 4, 3, 2, 1, 0}};
    int smallest = 0;
    for (int i = 1; i < 6; ++i)
        if (v[i] < v[smallest]) smallest = i;
    const int *r = kRot[smallest];
    std::array<Index, 6> w;
    for (int i = 0; i < 6; ++i) w[i] = v[r[i]];
    // Quads (0,1,4,3) and (2,0,3,5) contain corner 0 and are cut through it; (1,2,5,4) decides.
    if (cutThroughAC(w[1], w[2], w[5], w[4]))
        return emit(mesh, w[0], w[1], w[2], w[5]) + emit(mesh, w[0], w[1], w[5], w[4]) +
               emit(mesh, w[0], w[4], w[5], w[3]);
    return emit(mesh, w[0], w[1], w[2], w[4]) + emit(mesh, w[0], w[4], w[2], w[5]) +
           emit(mesh, w[0], w[4], w[5], w[3]);
}

size_t splitHexahedron(const std::array<Index, 8> &v, TetMesh &mesh) {
    // For each corner k, a proper rotation of the cube taking k to corner 0 ("new i = old kRot[k][i]"),
    // generated from the 24 signed permutation matrices with determinant +1.
    static constexpr int kRot[8][8] = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 0, 4, 5, 2, 3, 7, 6},
                                       {2, 3, 0, 1, 6, 7, 4, 5}, {3, 2, 6, 7, 0, 1, 5, 4},
                                       {4, 5, 1, 0, 7, 6, 2, 3}, {5, 4, 7, 6, 1, 0, 3, 2},
                                       {6, 7, 3, 2, 5, 4, 0, 1}, {7, 6, 5, 4, 3, 2, 1, 0}};
    int smallest = 0;
    for (int i = 1; i < 8; ++i)
        if (v[i] < v[smallest]) smallest = i;
    const int *r = kRot[smallest];
    std::array<Index, 8> w;
    for (int i = 0; i < 8; ++i) w[i] = v[r[i]];

    // The faces at corner 0 ((0,1,2,3), (0,1,5,4), (0,3,7,4)) are cut through it. For the faces at the
    // opposite corner 6, cutting through 6 lets a plane through the edge 0-6 halve the cell into two
    // wedges whose shared quad is cut along 0-6 (corner 0 is its smallest id), so splitWedge's rule
    // conforms across the cut as well as on the outer faces.
    if (!cutThroughAC(w[1], w[2], w[6], w[5]) && !cutThroughAC(w[3], w[2], w[6], w[7]) &&
        !cutThroughAC(w[4], w[5], w[6], w[7])) {
        // Diagonals 2-5, 2-7, 5-7 (and 0-2, 0-5, 0-7): four corner tetrahedra around the central one.
        return emit(mesh, w[0], w[1], w[2], w[5]) + emit(mesh, w[0], w[2], w[3], w[7]) +
               emit(mesh, w[0], w[5], w[7], w[4]) + emit(mesh, w[2], w[7], w[5], w[6]) +
               emit(mesh, w[0], w[2], w[7], w[5]);
    }
    auto wedge = [&](int a, int b, int c, int d, int e, int f) {
        return splitWedge({w[a], w[b], w[c], w[d], w[e], w[f]}, mesh);
    };
    if (cutThroughAC(w[1], w[2], w[6], w[5])) {
        // Face x=1 is cut along 1-6: halve by the plane (0,1,6,7).
        return wedge(0, 3, 7, 1, 2, 6) + wedge(0, 7, 4, 1, 6, 5);
    }
    if (cutThroughAC(w[3], w[2], w[6], w[7])) {
        // Face y=1 is cut along 3-6: halve by the plane (0,3,6,5).
        return wedge(0, 5, 1, 3, 6, 2) + wedge(0, 4, 5, 3, 7, 6);
    }
    // Face z=1 is cut along 4-6: halve by the plane (0,4,6,2).
    return wedge(0, 1, 2, 4, 5, 6) + wedge(0, 2, 3, 4, 6, 7);
}

} // namespace tetscan

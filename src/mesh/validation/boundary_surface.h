// Checks of the boundary surface of a tetrahedral complex: closedness, self-intersections (exact
// triangle tests on CGAL's filtered kernel, candidate pairs from CGAL's box_intersection_d) and the
// volume the surface encloses (divergence theorem). Internal to the validation target.
#pragma once

#include "mesh/tet_mesh.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tetscan {

// A boundary face, oriented outward (its normal (p1 - p0) x (p2 - p0) points away from its tet),
// on vertex ids in which coincident vertices are already identified.
struct BoundaryTriangle {
    std::array<Index, 3> v;
    uint64_t tet; // the incident tetrahedron, as an id of the input mesh
};

struct EdgeDefects {
    uint64_t count = 0;                 // boundary edges not used by exactly two boundary faces
    std::vector<uint64_t> firstEdges;   // vertex id pairs, flattened
};
EdgeDefects findOpenBoundaryEdges(const std::vector<BoundaryTriangle> &boundary, size_t maxListed);

struct IntersectionDefects {
    uint64_t pairs = 0;                     // pairs of boundary triangles that penetrate each other
    std::vector<uint64_t> firstTets;        // the two tets of each of the first pairs, flattened
    uint64_t contacts = 0;                  // pairs that only touch (zero thickness: cracks, seams)
    std::vector<uint64_t> firstContactTets; // likewise
};
// Candidate pairs meet beyond the vertices and edge they share (by id); those are split into
// penetrations (the faces cross, or overlap in a plane with their tets on the same side) and contacts
// (see the .cpp).
IntersectionDefects findBoundarySelfIntersections(const TetMesh &mesh, const std::vector<BoundaryTriangle> &boundary,
                                                  size_t maxListedPairs);

// Six times the enclosed volume, sum of q0 . (q1 x q2) over the outward triangles with q = p - origin,
// and a bound on its rounding error (see the .cpp for the derivation).
struct VolumeSum {
    double sixVolume = 0;
    double errorBound = 0;
};
VolumeSum boundaryVolume(const TetMesh &mesh, const std::vector<BoundaryTriangle> &boundary, Vec3 origin);
// Six times the summed volume of tets (each det[q1 - q0, q2 - q0, q3 - q0] with q = p - origin).
VolumeSum tetrahedraVolume(const TetMesh &mesh, const std::vector<std::array<Index, 4>> &tets, Vec3 origin);

} // namespace tetscan

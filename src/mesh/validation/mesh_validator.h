// Mesh validation with exact predicates (CGAL): what `tetscan validate` reports and what the oracle
// requires before it renders. See docs/validate.md for every check and the exit codes.
#pragma once

#include "mesh/tet_mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tetscan {

// One kind of finding: a count and the first few offending ids.
struct Finding {
    std::string check;          // machine name, e.g. "inverted_tetrahedra"
    std::string description;    // human sentence
    uint64_t count = 0;
    std::vector<uint64_t> firstIds;
    bool repairable = false;    // the renderer's repairs fix it (re-orienting, dropping zero-volume tets)
    bool warning = false;       // reported, harmless for rendering, not repaired (duplicate vertices)
    bool skipped = false;       // the check could not run (description says why); count is 0
    bool invalidates() const { return count > 0 && !repairable && !warning; }
};

// Sizes and measures of the mesh, as given and as the renderer sees it after its repairs.
struct MeshStatistics {
    uint64_t vertices = 0, tetrahedra = 0;
    uint64_t faces = 0, boundaryFaces = 0;               // as given (tets with four distinct vertex ids)
    uint64_t repairedTetrahedra = 0;                      // after dropping zero-volume / repeated-vertex tets
    uint64_t repairedFaces = 0, repairedBoundaryFaces = 0; // same, coincident vertices identified
    uint64_t components = 0;                              // of the repaired mesh, through shared faces
    std::vector<uint64_t> componentFirstTets;             // lowest tet id of the first few components
    double tetVolume = 0;       // sum of the repaired tets' volumes
    double boundaryVolume = 0;  // volume the repaired boundary encloses (divergence theorem)
    double volumeTolerance = 0; // rounding-error bound on |tetVolume - boundaryVolume|
    double seconds = 0;         // wall time of validateMesh
};

struct ValidationReport {
    std::vector<Finding> findings; // every check, including those with count 0
    MeshStatistics statistics;
    const Finding *find(const std::string &check) const;
    // Valid: nothing unrepairable was found (repairable findings are listed as repairs).
    bool valid() const;
    // One sentence per unrepairable finding with a non-zero count.
    std::vector<std::string> problems() const;
    std::string toText() const;
    std::string toJson() const;
};

ValidationReport validateMesh(const TetMesh &mesh);

} // namespace tetscan

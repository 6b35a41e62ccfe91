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
};

struct ValidationReport {
    std::vector<Finding> findings; // every check, including those with count 0
    // Valid: nothing unrepairable was found (repairable findings are listed as repairs).
    bool valid() const;
    // One sentence per unrepairable finding with a non-zero count.
    std::vector<std::string> problems() const;
    std::string toText() const;
    std::string toJson() const;
};

ValidationReport validateMesh(const TetMesh &mesh);

} // namespace tetscan

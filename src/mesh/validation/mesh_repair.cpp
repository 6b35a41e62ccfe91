// The renderer's repairs (SPEC section 3: "inverted tets are re-oriented, zero-volume tets dropped (they
// contribute nothing), unused vertices ignored"), decided with exact orientation predicates.
#include "mesh/validation/mesh_repair.h"

#include "mesh/validation/count_format.h"
#include "mesh/validation/exact_geometry.h"

#include <utility>

namespace tetscan {

namespace {
constexpr size_t kMaxListedIds = 8;

void noteId(std::vector<uint64_t> &ids, uint64_t id) {
    if (ids.size() < kMaxListedIds) ids.push_back(id);
}

} // namespace

std::vector<std::string> RepairReport::messages() const {
    std::vector<std::string> out;
    if (reoriented)
        out.push_back("re-oriented " + groupThousands(reoriented) + " inverted tetrahedra (first: " +
                      joinIds(firstReoriented) + ")");
    if (droppedZeroVolume)
        out.push_back("dropped " + groupThousands(droppedZeroVolume) + " zero-volume tetrahedra");
    if (droppedRepeatedVertex)
        out.push_back("dropped " + groupThousands(droppedRepeatedVertex) + " tetrahedra that repeat a vertex");
    if (droppedNonFinite)
        out.push_back("dropped " + groupThousands(droppedNonFinite) +
                      " tetrahedra with a non-finite vertex coordinate");
    if (droppedZeroVolume || droppedRepeatedVertex || droppedNonFinite)
        out.back() += " (first dropped: " + joinIds(firstDropped) + ")";
    if (unusedVertices) out.push_back("ignored " + groupThousands(unusedVertices) + " unused vertices");
    return out;
}

RepairReport repairForRendering(TetMesh &mesh) {
    RepairReport report;
    const size_t nt = mesh.tetCount();
    std::vector<uint8_t> keep(nt, 1);
    for (size_t t = 0; t < nt; ++t) {
        std::array<Index, 4> &tet = mesh.tets[t];
        if (repeatsVertex(tet)) {
            ++report.droppedRepeatedVertex;
            noteId(report.firstDropped, t);
            keep[t] = 0;
            continue;
        }
        bool finite = true;
        for (Index v : tet) finite = finite && hasFinitePosition(mesh, v);
        if (!finite) {
            ++report.droppedNonFinite;
            noteId(report.firstDropped, t);
            keep[t] = 0;
            continue;
        }
        const int sign = exactOrientation(mesh.position(tet[0]), mesh.position(tet[1]), mesh.position(tet[2]),
                                          mesh.position(tet[3]));
        if (sign == 0) {
            ++report.droppedZeroVolume;
            noteId(report.firstDropped, t);
            keep[t] = 0;
        } else if (sign < 0) {
            // Swapping two vertices negates the determinant; vertex values travel with their ids.
            std::swap(tet[1], tet[2]);
            ++report.reoriented;
            noteId(report.firstReoriented, t);
        }
    }

    if (report.droppedRepeatedVertex || report.droppedZeroVolume || report.droppedNonFinite) {
        // Compact the tets and every cell field in one stable pass, so surviving cells keep their order.
        size_t kept = 0;
        for (size_t t = 0; t < nt; ++t)
            if (keep[t]) mesh.tets[kept++] = mesh.tets[t];
        mesh.tets.resize(kept);
        for (Field &field : mesh.cellFields) {
            const size_t c = size_t(field.components > 0 ? field.components : 1);
            if (field.values.size() != nt * c) continue; // a malformed field is left for validation to report
            size_t out = 0;
            for (size_t t = 0; t < nt; ++t) {
                if (!keep[t]) continue;
                for (size_t k = 0; k < c; ++k) field.values[out * c + k] = field.values[t * c + k];
                ++out;
            }
            field.values.resize(out * c);
        }
    }

    std::vector<uint8_t> used(mesh.vertexCount(), 0);
    for (const std::array<Index, 4> &tet : mesh.tets)
        for (Index v : tet)
            if (v < used.size()) used[v] = 1;
    for (uint8_t u : used) report.unusedVertices += u ? 0 : 1;
    return report;
}

} // namespace tetscan

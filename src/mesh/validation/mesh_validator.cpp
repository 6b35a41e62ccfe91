// Mesh validation (docs/validate.md). Per-tet and per-vertex checks run on the mesh as given; the
// complex checks (face sharing, manifoldness, boundary, volume, components) run on the mesh the renderer
// actually draws: after its repairs (inverted tets re-oriented, zero-volume and repeated-vertex tets
// dropped). Boundary faces that touch with zero thickness (cracks, seams of duplicate vertices, faces
// exposed by dropped zero-volume tets) are warnings; faces that cross are errors.
#include "mesh/validation/mesh_validator.h"

#include "core/cpu_timer.h"
#include "mesh/validation/boundary_surface.h"
#include "mesh/validation/count_format.h"
#include "mesh/validation/exact_geometry.h"
#include "mesh/validation/face_counts.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <numeric>

namespace tetscan {

namespace {

constexpr size_t kMaxListedIds = 8;

struct FindingBuilder {
    Finding finding;
    FindingBuilder(const char *check, const char *description) {
        finding.check = check;
        finding.description = description;
    }
    void add(uint64_t id) {
        ++finding.count;
        if (finding.firstIds.size() < kMaxListedIds) finding.firstIds.push_back(id);
    }
};

class UnionFind {
  public:
    explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), size_t(0)); }
    size_t find(size_t a) {
        while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
        return a;
    }
    void unite(size_t a, size_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b); // the root is the lowest member
    }

  private:
    std::vector<size_t> parent_;
};

// Vertices at exactly the position of a lower-numbered one (-0 equals +0).
void findDuplicateVertices(const TetMesh &mesh, FindingBuilder &duplicates) {
    const size_t nv = mesh.vertexCount();
    std::vector<Index> order;
    order.reserve(nv);
    for (size_t v = 0; v < nv; ++v)
        if (hasFinitePosition(mesh, Index(v))) order.push_back(Index(v));
    auto less = [&](Index a, Index b) {
        if (mesh.x[a] != mesh.x[b]) return mesh.x[a] < mesh.x[b];
        if (mesh.y[a] != mesh.y[b]) return mesh.y[a] < mesh.y[b];
        if (mesh.z[a] != mesh.z[b]) return mesh.z[a] < mesh.z[b];
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<Index> duplicateIds;
    for (size_t i = 1; i < order.size(); ++i) {
        const Index a = order[i - 1], b = order[i];
        if (mesh.x[a] == mesh.x[b] && mesh.y[a] == mesh.y[b] && mesh.z[a] == mesh.z[b]) {
            duplicateIds.push_back(b);
        }
    }
    std::sort(duplicateIds.begin(), duplicateIds.end());
    for (Index v : duplicateIds) duplicates.add(v);
}

// Manifoldness of the repaired complex (docs/validate.md, "Non-manifold edges and vertices"). For each
// vertex v the star is the set of tets containing v; its link is the triangulated surface of the faces
// opposite v. v is manifold iff the star is connected through faces containing v and the link's Euler
// characteristic V - E + F is 2 (a sphere: v interior) or 1 (a disk: v on the boundary). An edge vw is
// manifold iff the tets around it form one fan (connected through faces containing vw) with no face used by
// more than two of them.
void checkManifoldness(const std::vector<std::array<Index, 4>> &tets, size_t vertexCount, FindingBuilder &edges,
                       FindingBuilder &vertices) {
    std::vector<uint32_t> offsets(vertexCount + 1, 0);
    for (const auto &t : tets)
        for (Index v : t) ++offsets[v + 1];
    for (size_t v = 0; v < vertexCount; ++v) offsets[v + 1] += offsets[v];
    std::vector<uint32_t> star(offsets.back());
    {
        std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
        for (size_t t = 0; t < tets.size(); ++t)
            for (Index v : tets[t]) star[fill[v]++] = uint32_t(t);
    }

    std::vector<std::pair<uint64_t, uint32_t>> pairs;   // (link edge key a<<32|b, local tet)
    std::vector<std::pair<Index, uint32_t>> neighbours; // (other vertex, local tet)
    std::vector<std::pair<Index, uint32_t>> fan;        // (third vertex, local tet) around one edge
    std::vector<Index> linkVertices;
    std::vector<size_t> localParent;
    for (size_t v = 0; v < vertexCount; ++v) {
        const uint32_t begin = offsets[v], end = offsets[v + 1], n = end - begin;
        if (n == 0) continue;
        pairs.clear();
        neighbours.clear();
        linkVertices.clear();
        for (uint32_t i = 0; i < n; ++i) {
            const auto &t = tets[star[begin + i]];
            Index other[3];
            int m = 0;
            for (Index w : t)
                if (w != v) other[m++] = w;
            std::sort(other, other + 3);
            for (int a = 0; a < 3; ++a) {
                linkVertices.push_back(other[a]);
                neighbours.emplace_back(other[a], i);
                for (int b = a + 1; b < 3; ++b) pairs.emplace_back((uint64_t(other[a]) << 32) | other[b], i);
            }
        }
        // Vertex: connectivity of the star through faces containing v, Euler characteristic of the link.
        localParent.assign(n, 0);
        std::iota(localParent.begin(), localParent.end(), size_t(0));
        auto findRoot = [&](size_t a) {
            while (localParent[a] != a) a = localParent[a] = localParent[localParent[a]];
            return a;
        };
        std::sort(pairs.begin(), pairs.end());
        uint64_t linkEdges = 0;
        bool onBoundary = false, overShared = false;
        for (size_t i = 0; i < pairs.size();) {
            size_t j = i;
            while (j < pairs.size() && pairs[j].first == pairs[i].first) {
                size_t ra = findRoot(pairs[i].second), rb = findRoot(pairs[j].second);
                if (ra != rb) localParent[std::max(ra, rb)] = std::min(ra, rb);
                ++j;
            }
            ++linkEdges;
            onBoundary = onBoundary || (j - i == 1);
            overShared = overShared || (j - i > 2);
            i = j;
        }
        std::sort(linkVertices.begin(), linkVertices.end());
        const uint64_t linkVertexCount =
            uint64_t(std::unique(linkVertices.begin(), linkVertices.end()) - linkVertices.begin());
        uint64_t components = 0;
        for (uint32_t i = 0; i < n; ++i) components += findRoot(i) == i ? 1 : 0;
        const int64_t euler = int64_t(linkVertexCount) - int64_t(linkEdges) + int64_t(n);
        if (overShared || components != 1 || euler != (onBoundary ? 1 : 2)) vertices.add(v);

        // Edges vw with w > v (each edge once): the fan around vw.
        std::sort(neighbours.begin(), neighbours.end());
        for (size_t i = 0; i < neighbours.size();) {
            size_t j = i;
            while (j < neighbours.size() && neighbours[j].first == neighbours[i].first) ++j;
            const Index w = neighbours[i].first;
            if (w > v) {
                fan.clear();
                for (size_t k = i; k < j; ++k) {
                    const uint32_t lt = neighbours[k].second;
                    localParent[lt] = lt;
                    for (Index x : tets[star[begin + lt]])
                        if (x != v && x != w) fan.emplace_back(x, lt);
                }
                std::sort(fan.begin(), fan.end());
                bool edgeOverShared = false;
                for (size_t a = 0; a < fan.size();) {
                    size_t b = a;
                    while (b < fan.size() && fan[b].first == fan[a].first) {
                        size_t ra = findRoot(fan[a].second), rb = findRoot(fan[b].second);
                        if (ra != rb) localParent[std::max(ra, rb)] = std::min(ra, rb);
                        ++b;
                    }
                    edgeOverShared = edgeOverShared || (b - a > 2);
                    a = b;
                }
                uint64_t fans = 0;
                for (size_t k = i; k < j; ++k) fans += findRoot(neighbours[k].second) == neighbours[k].second ? 1 : 0;
                if (edgeOverShared || fans != 1) {
                    ++edges.finding.count;
                    if (edges.finding.firstIds.size() < 2 * kMaxListedIds) {
                        edges.finding.firstIds.push_back(v);
                        edges.finding.firstIds.push_back(w);
                    }
                }
            }
            i = j;
        }
    }
}

std::string formatDouble(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

} // namespace

ValidationReport validateMesh(const TetMesh &mesh) {
    const double startSeconds = wallSeconds();
    ValidationReport report;
    MeshStatistics &stats = report.statistics;
    const size_t nv = mesh.vertexCount(), nt = mesh.tetCount();
    stats.vertices = nv;
    stats.tetrahedra = nt;

    FindingBuilder badIndex("index_out_of_range", "tetrahedra with a vertex index out of range (tet ids)");
    FindingBuilder nonFinite("nonfinite_coordinates", "vertices with a NaN or infinite coordinate (vertex ids)");
    FindingBuilder outOfRange("coordinates_beyond_exact_range",
                              "vertices with a coordinate beyond +-1e90, where the renderer's exact predicates would "
                              "overflow (vertex ids)");
    FindingBuilder tooSmall("mesh_below_exact_size",
                            "the mesh is under 1e-90 across, where the renderer's exact predicates would underflow "
                            "(1 if so)");
    FindingBuilder nonFiniteField("nonfinite_field_values",
                                  "field values that are NaN or infinite (entity ids; fields named in the log)");
    FindingBuilder badField("malformed_fields", "fields whose value count does not match their points or cells");
    FindingBuilder repeated("repeated_vertex_tetrahedra",
                            "tetrahedra that repeat a vertex (tet ids; dropped by the renderer)");
    FindingBuilder inverted("inverted_tetrahedra",
                            "inverted tetrahedra, det[p1-p0, p2-p0, p3-p0] < 0 (tet ids; re-oriented by the renderer)");
    FindingBuilder zeroVolume("zero_volume_tetrahedra",
                              "zero-volume tetrahedra, det exactly 0 (tet ids; dropped by the renderer)");
    FindingBuilder unused("unused_vertices", "vertices used by no tetrahedron (vertex ids; ignored by the renderer)");
    FindingBuilder duplicates("duplicate_vertices",
                              "vertices at the same position as a lower-numbered vertex (vertex ids)");
    FindingBuilder overShared("over_shared_faces", "faces shared by more than two tetrahedra (first tet ids)");
    FindingBuilder sameSide("overlapping_tetrahedra",
                            "faces whose two tetrahedra lie on the same side, i.e. overlapping cells (tet ids)");
    FindingBuilder nmEdges("non_manifold_edges", "non-manifold edges (vertex id pairs)");
    FindingBuilder nmVertices("non_manifold_vertices", "non-manifold vertices (vertex ids)");
    FindingBuilder openEdges("open_boundary_edges",
                             "boundary edges not used by exactly two boundary faces (vertex id pairs)");
    FindingBuilder intersections("boundary_self_intersections",
                                 "pairs of boundary faces that cross, or overlap with their tets on the same side (tet id pairs)");
    FindingBuilder contacts("boundary_contacts",
                            "pairs of boundary faces that touch without crossing: zero-thickness cracks or seams, "
                            "harmless to a ray (tet id pairs)");
    FindingBuilder volume("volume_mismatch",
                          "volume mismatch: the tetrahedra's volumes do not add up to the volume their boundary "
                          "encloses (overlapping cells)");
    FindingBuilder components("connected_components", "connected components (lowest tet id of each)");

    // Per vertex and per field.
    for (size_t v = 0; v < nv; ++v) {
        if (!hasFinitePosition(mesh, Index(v))) nonFinite.add(v);
        if (beyondExactRange(mesh.position(Index(v)))) outOfRange.add(v);
    }
    if (nv > 0 && mesh.bounds().diagonal() < kMinExactMeshSize) tooSmall.add(0); // as render's frame set-up
    std::string nonFiniteFieldNames;
    auto checkFields = [&](const std::vector<Field> &fields, size_t entities) {
        for (const Field &field : fields) {
            if (field.components < 1 || field.values.size() != entities * size_t(field.components)) {
                badField.add(&field - fields.data());
                continue;
            }
            bool any = false;
            for (size_t i = 0; i < entities; ++i)
                for (int c = 0; c < field.components; ++c)
                    if (!std::isfinite(field.values[i * size_t(field.components) + size_t(c)])) {
                        if (!any) nonFiniteFieldNames += (nonFiniteFieldNames.empty() ? "" : ", ") + field.name;
                        any = true;
                        nonFiniteField.add(i);
                        c = field.components;
                    }
        }
    };
    checkFields(mesh.pointFields, nv);
    checkFields(mesh.cellFields, nt);
    if (!nonFiniteFieldNames.empty())
        nonFiniteField.finding.description += "; in " + nonFiniteFieldNames;

    // Per tetrahedron, on the mesh as given.
    std::vector<int8_t> signs(nt, 0);
    std::vector<uint8_t> used(nv, 0);
    std::vector<std::array<Index, 4>> givenTets;
    givenTets.reserve(nt);
    for (size_t t = 0; t < nt; ++t) {
        const std::array<Index, 4> &tet = mesh.tets[t];
        if (tet[0] >= nv || tet[1] >= nv || tet[2] >= nv || tet[3] >= nv) {
            badIndex.add(t);
            continue;
        }
        for (Index v : tet) used[v] = 1;
        if (repeatsVertex(tet)) {
            repeated.add(t);
            continue;
        }
        givenTets.push_back(tet);
        if (!(hasFinitePosition(mesh, tet[0]) && hasFinitePosition(mesh, tet[1]) && hasFinitePosition(mesh, tet[2]) &&
              hasFinitePosition(mesh, tet[3])))
            continue;
        signs[t] = int8_t(exactOrientation(mesh.position(tet[0]), mesh.position(tet[1]), mesh.position(tet[2]),
                                           mesh.position(tet[3])));
        if (signs[t] < 0) inverted.add(t);
        if (signs[t] == 0) zeroVolume.add(t);
    }
    for (size_t v = 0; v < nv; ++v)
        if (!used[v]) unused.add(v);
    {
        const FaceCounts given = countFaces(givenTets);
        stats.faces = given.faces;
        stats.boundaryFaces = given.boundaryFaces;
    }

    // The repaired complex: positive tets only.
    findDuplicateVertices(mesh, duplicates);
    std::vector<std::array<Index, 4>> tets;
    std::vector<uint64_t> originalTet;
    for (size_t t = 0; t < nt; ++t) {
        if (signs[t] == 0) continue;
        std::array<Index, 4> tet = mesh.tets[t];
        if (signs[t] < 0) std::swap(tet[1], tet[2]);
        tets.push_back(tet);
        originalTet.push_back(t);
    }
    stats.repairedTetrahedra = tets.size();

    // Faces of the repaired complex by sorting (independent of the face table, whose sides assume a
    // proper complex): every positive tet (a, b, c, d) has the outward faces (a, c, b), (a, b, d), (a, d, c),
    // (b, c, d). A face met once is on the boundary, twice is interior if its two outward orientations are
    // opposite (else the tets overlap), more often is over-shared.
    struct FaceUse {
        std::array<Index, 3> sorted;
        std::array<Index, 3> outward;
        uint32_t tet;    // index into tets
        bool evenParity; // outward is an even permutation of sorted
        bool operator<(const FaceUse &o) const { return sorted != o.sorted ? sorted < o.sorted : tet < o.tet; }
    };
    std::vector<FaceUse> uses;
    uses.reserve(4 * tets.size());
    for (size_t t = 0; t < tets.size(); ++t) {
        const auto &[a, b, c, d] = tets[t];
        for (const std::array<Index, 3> &out :
             {std::array<Index, 3>{a, c, b}, std::array<Index, 3>{a, b, d}, std::array<Index, 3>{a, d, c},
              std::array<Index, 3>{b, c, d}}) {
            FaceUse u{out, out, uint32_t(t), true};
            // Sorting three values: each swap flips the parity.
            if (u.sorted[0] > u.sorted[1]) std::swap(u.sorted[0], u.sorted[1]), u.evenParity = !u.evenParity;
            if (u.sorted[1] > u.sorted[2]) std::swap(u.sorted[1], u.sorted[2]), u.evenParity = !u.evenParity;
            if (u.sorted[0] > u.sorted[1]) std::swap(u.sorted[0], u.sorted[1]), u.evenParity = !u.evenParity;
            uses.push_back(u);
        }
    }
    std::sort(uses.begin(), uses.end());
    std::vector<BoundaryTriangle> boundary;
    UnionFind tetComponents(tets.size());
    for (size_t i = 0; i < uses.size();) {
        size_t j = i;
        while (j < uses.size() && uses[j].sorted == uses[i].sorted) ++j;
        ++stats.repairedFaces;
        if (j - i == 1) {
            boundary.push_back({uses[i].outward, originalTet[uses[i].tet]});
        } else {
            for (size_t k = i + 1; k < j; ++k) tetComponents.unite(uses[i].tet, uses[k].tet);
            if (j - i > 2)
                overShared.add(originalTet[uses[i].tet]);
            else if (uses[i].evenParity == uses[i + 1].evenParity)
                sameSide.add(originalTet[uses[i].tet]);
        }
        i = j;
    }
    stats.repairedBoundaryFaces = boundary.size();
    for (size_t t = 0; t < tets.size(); ++t)
        if (tetComponents.find(t) == t) {
            ++stats.components;
            if (stats.componentFirstTets.size() < kMaxListedIds) stats.componentFirstTets.push_back(originalTet[t]);
        }
    if (stats.components > 1) {
        components.finding.count = stats.components;
        components.finding.firstIds = stats.componentFirstTets;
    }
    components.finding.warning = true;

    checkManifoldness(tets, nv, nmEdges, nmVertices);

    const EdgeDefects open = findOpenBoundaryEdges(boundary, kMaxListedIds);
    openEdges.finding.count = open.count;
    openEdges.finding.firstIds = open.firstEdges;
    const IntersectionDefects crossing = findBoundarySelfIntersections(mesh, boundary, kMaxListedIds);
    intersections.finding.count = crossing.pairs;
    intersections.finding.firstIds = crossing.firstTets;
    contacts.finding.count = crossing.contacts;
    contacts.finding.firstIds = crossing.firstContactTets;
    contacts.finding.warning = true;

    const Vec3 origin = mesh.bounds().center();
    const VolumeSum tetSum = tetrahedraVolume(mesh, tets, origin);
    const VolumeSum boundarySum = boundaryVolume(mesh, boundary, origin);
    stats.tetVolume = tetSum.sixVolume / 6;
    stats.boundaryVolume = boundarySum.sixVolume / 6;
    stats.volumeTolerance = (tetSum.errorBound + boundarySum.errorBound) / 6;
    if (nonFinite.finding.count > 0 || badIndex.finding.count > 0) {
        volume.finding.skipped = true;
        volume.finding.description += " [skipped: the mesh has non-finite coordinates or bad indices]";
    } else if (open.count > 0) {
        volume.finding.skipped = true;
        volume.finding.description += " [skipped: the boundary is not closed]";
    } else if (std::fabs(tetSum.sixVolume - boundarySum.sixVolume) > tetSum.errorBound + boundarySum.errorBound) {
        volume.finding.count = 1;
        volume.finding.description += ": tetrahedra " + formatDouble(stats.tetVolume) + ", boundary " +
                                      formatDouble(stats.boundaryVolume) + ", rounding bound " +
                                      formatDouble(stats.volumeTolerance);
    }

    repeated.finding.repairable = inverted.finding.repairable = zeroVolume.finding.repairable = true;
    unused.finding.repairable = true;
    duplicates.finding.warning = true;
    for (FindingBuilder *b : {&badIndex, &nonFinite, &outOfRange, &tooSmall, &nonFiniteField, &badField, &repeated, &inverted, &zeroVolume,
                              &unused, &duplicates, &overShared, &sameSide, &nmEdges, &nmVertices, &openEdges,
                              &intersections, &contacts, &volume, &components})
        report.findings.push_back(std::move(b->finding));
    stats.seconds = wallSeconds() - startSeconds;
    return report;
}

} // namespace tetscan

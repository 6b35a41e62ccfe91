// Face table by bucketing face occurrences on their smallest vertex (a counting sort), then numbering the
// faces in order of first appearance with one pass over the occurrences in tet order.
//
// Why not a hash table: the former open-addressing hash of sorted vertex triples (load <= 0.5, linear
// probing) spent its time on two cache misses per occurrence (a random slot in an array of 8 nt ids, then
// the face's vertices to compare), about 460 ns per tet on Blunt Fin. Here every pass is sequential or
// writes near its previous write: in a mesh whose tets are listed in spatial order (as every reader and cell
// split produces), the faces around one vertex come from tets close together in the list, so the buckets of
// consecutive tets are close in memory. See docs/performance.md, "Face table", for the figures.
//
// The output is, by construction, that of the incremental rule documented in face_table.h: occurrence
// o = 4 t + k is the face opposite vertex k of tet t; a face's id is the rank of its first occurrence among
// first occurrences; and the last pass replays the occurrences in order, so the incidence counts, the
// sides and the defect lists (first 16 ids in the order the events happen) are decided in the same order
// as by a table built one occurrence at a time.
#include "mesh/face_table.h"

#include "core/error.h"

#include <algorithm>
#include <memory>
#include <string>

namespace tetscan {

namespace {

// A face of a tetrahedron: its vertices ascending, and whether the tetrahedron lies above it.
struct OrientedFace {
    std::array<Index, 3> vertices;
    bool above;
};

// Parity of the permutation that sorts four values (strict inversions): +1 even, -1 odd.
int permutationParity(std::array<Index, 4> p) {
    int parity = 1;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            if (p[i] > p[j]) parity = -parity;
    return parity;
}

// The face opposite vertex k, for any vertex list (repeated vertices included).
OrientedFace faceOppositeAny(const std::array<Index, 4> &tet, int k, int tetSign) {
    // Face opposite vertex k, with the opposite vertex last.
    std::array<Index, 4> order;
    int m = 0;
    for (int i = 0; i < 4; ++i)
        if (i != k) order[m++] = tet[i];
    order[3] = tet[k];
    // orient(order) = parity(tet -> order) * tetSign; moving vertex k to the end is a cyclic shift of 4 - k
    // positions past it, i.e. (3 - k) transpositions.
    const int shiftParity = ((3 - k) % 2 == 0) ? 1 : -1;
    // Sorting the three face vertices (opposite stays last) changes the sign by its parity.
    const int sortParity = permutationParity({order[0], order[1], order[2], Index(0xFFFFFFFFu)});
    OrientedFace face{{order[0], order[1], order[2]}, false};
    std::sort(face.vertices.begin(), face.vertices.end());
    // The opposite vertex lies above (on the side of n) iff orient(face sorted, opposite) > 0.
    face.above = shiftParity * sortParity * tetSign > 0;
    return face;
}

// The four faces of a tetrahedron that repeats a vertex (kept out of line: rare, and outside the
// precondition, but the table follows the same rule for it).
std::array<OrientedFace, 4> tetFacesWithRepeats(const std::array<Index, 4> &tet, int tetSign) {
    std::array<OrientedFace, 4> faces;
    for (int k = 0; k < 4; ++k) faces[size_t(k)] = faceOppositeAny(tet, k, tetSign);
    return faces;
}

// The four faces of a tetrahedron, opposite vertex k = 0..3. Called three times per tet (count, scatter,
// replay): recomputing is cheaper than storing 4 nt faces; inlined so that each pass keeps only what it uses.
[[gnu::always_inline]] inline std::array<OrientedFace, 4> tetFaces(const std::array<Index, 4> &tet, int tetSign) {
    const Index a = tet[0], b = tet[1], c = tet[2], d = tet[3];
    if (a == b || a == c || a == d || b == c || b == d || c == d) return tetFacesWithRepeats(tet, tetSign);
    std::array<OrientedFace, 4> faces;
    // Distinct vertices: sort the four once. rank[i] is the position of tet[i] in ascending order, and the
    // permutation tet -> sorted has the parity of the inversion count. The face opposite tet[k] is the
    // sorted list without position j = rank[k], and moving that vertex to the end of the sorted list takes
    // 3 - j transpositions, so orient(face sorted, opposite) = (-1)^(inversions + 3 - j) * tetSign, the same
    // sign faceOppositeAny derives through the tet's own order.
    const int g01 = a > b, g02 = a > c, g03 = a > d, g12 = b > c, g13 = b > d, g23 = c > d;
    const int rank[4] = {g01 + g02 + g03, 1 - g01 + g12 + g13, 2 - g02 - g12 + g23, 3 - g03 - g13 - g23};
    const int inversions = g01 + g02 + g03 + g12 + g13 + g23;
    Index s[4];
    for (int i = 0; i < 4; ++i) s[rank[i]] = tet[size_t(i)];
    for (int k = 0; k < 4; ++k) {
        const int j = rank[k];
        OrientedFace &f = faces[size_t(k)];
        f.vertices = {s[j == 0 ? 1 : 0], s[j <= 1 ? 2 : 1], s[j <= 2 ? 3 : 2]};
        const int parity = ((inversions + 3 - j) % 2 == 0) ? 1 : -1;
        f.above = parity * tetSign > 0;
    }
    return faces;
}

// One occurrence of a face in the bucket array: its vertices ascending and its index 4 t + k.
struct Occurrence {
    Index v0, v1, v2;
    uint32_t index;
};

// A total order (the index breaks ties), so any sorting algorithm gives the same sequence: equal faces
// adjacent, each run in occurrence order.
bool occursBefore(const Occurrence &p, const Occurrence &q) {
    if (p.v0 != q.v0) return p.v0 < q.v0;
    if (p.v1 != q.v1) return p.v1 < q.v1;
    if (p.v2 != q.v2) return p.v2 < q.v2;
    return p.index < q.index;
}

// Buckets hold the faces around one smallest vertex, about 18 occurrences on average on Blunt Fin
// (4 nt / nv), where insertion sort needs no set-up; past a few dozen its quadratic cost takes over, and a
// hub vertex (a fan, a soup) may own thousands. On Blunt Fin thresholds 8 to 64 time the same within noise.
constexpr size_t kInsertionSortMax = 32;

void sortBucket(Occurrence *first, Occurrence *last) {
    if (size_t(last - first) > kInsertionSortMax) {
        std::sort(first, last, occursBefore);
        return;
    }
    for (Occurrence *i = first + 1; i < last; ++i) {
        const Occurrence x = *i;
        Occurrence *j = i;
        for (; j > first && occursBefore(x, j[-1]); --j) *j = j[-1];
        *j = x;
    }
}

int tetSignOf(const std::vector<int8_t> &orientationSigns, size_t t) {
    return orientationSigns.empty() ? 1 : orientationSigns[t];
}

} // namespace

size_t FaceTable::boundaryCount() const {
    size_t n = 0;
    for (size_t f = 0; f < size(); ++f) n += isBoundary(f) ? 1 : 0;
    return n;
}

void requireFaceTableCapacity(size_t tetCount, const std::string &path) {
    if (tetCount > kFaceTableMaxTets)
        throw InputError(path, "",
                         std::to_string(tetCount) + " tetrahedra, more than the face table's limit of " +
                             std::to_string(kFaceTableMaxTets));
}

FaceTable buildFaceTable(const TetMesh &mesh, const std::vector<int8_t> &orientationSigns,
                         FaceTableDefects *defects) {
    const size_t nt = mesh.tetCount();
    FaceTable table;
    if (nt == 0) return table;
    requireFaceTableCapacity(nt, mesh.source.path);

    // Buckets by smallest face vertex. Vertex ids normally lie below vertexCount(); ids far beyond it
    // (a hand-built mesh) share buckets by their high bits, so the count array stays within
    // max(vertexCount, nt) entries. Order-preserving either way, and the sort below compares all three.
    Index maxVertex = 0;
    for (const std::array<Index, 4> &tet : mesh.tets)
        maxVertex = std::max(maxVertex, std::max(std::max(tet[0], tet[1]), std::max(tet[2], tet[3])));
    const size_t bucketLimit = std::max(mesh.vertexCount(), nt);
    int shift = 0;
    while ((size_t(maxVertex) >> shift) >= bucketLimit) ++shift;
    const size_t bucketCount = (size_t(maxVertex) >> shift) + 1;

    // Counting sort of the 4 nt occurrences by bucket, stable, so each bucket lists them in tet order.
    std::vector<uint32_t> bucketEnd(bucketCount, 0);
    for (size_t t = 0; t < nt; ++t)
        for (const OrientedFace &f : tetFaces(mesh.tets[t], tetSignOf(orientationSigns, t)))
            ++bucketEnd[f.vertices[0] >> shift];
    uint32_t offset = 0;
    for (uint32_t &e : bucketEnd) {
        const uint32_t n = e;
        e = offset; // the bucket's start; the scatter below advances it to the bucket's end
        offset += n;
    }
    const size_t occurrenceCount = 4 * nt;
    // Default-initialised (no zero fill): every element is written below before it is read.
    std::unique_ptr<Occurrence[]> occurrences(new Occurrence[occurrenceCount]);
    for (size_t t = 0; t < nt; ++t) {
        const std::array<OrientedFace, 4> faces = tetFaces(mesh.tets[t], tetSignOf(orientationSigns, t));
        for (uint32_t k = 0; k < 4; ++k) {
            const std::array<Index, 3> &v = faces[k].vertices;
            occurrences[bucketEnd[v[0] >> shift]++] = {v[0], v[1], v[2], uint32_t(4 * t) + k};
        }
    }

    // Within each bucket, equal faces become adjacent runs; every occurrence learns the first occurrence of
    // its face (the run's head, its smallest index).
    std::unique_ptr<uint32_t[]> faceOf(new uint32_t[occurrenceCount]); // every element written below
    size_t faceCount = 0;
    uint32_t begin = 0;
    for (const uint32_t end : bucketEnd) {
        Occurrence *first = occurrences.get() + begin, *last = occurrences.get() + end;
        sortBucket(first, last);
        for (Occurrence *run = first; run < last;) {
            Occurrence *next = run + 1;
            while (next < last && next->v0 == run->v0 && next->v1 == run->v1 && next->v2 == run->v2) ++next;
            for (Occurrence *o = run; o < next; ++o) faceOf[o->index] = run->index;
            ++faceCount;
            run = next;
        }
        begin = end;
    }
    occurrences.reset();
    std::vector<uint32_t>().swap(bucketEnd);

    // Replay the occurrences in order. A first occurrence takes the next id; a later one reads its face's
    // id from the first occurrence, already replaced (its index is smaller). Then the rule of face_table.h:
    // incidence saturates at 3 (reported once), a side already taken is reported and left as it is.
    table.vertices.reserve(faceCount);
    table.tetAbove.reserve(faceCount);
    table.tetBelow.reserve(faceCount);
    std::vector<uint8_t> incidence; // per face: number of incident tets seen, at most 3
    incidence.reserve(faceCount);
    for (size_t t = 0; t < nt; ++t) {
        const std::array<OrientedFace, 4> faces = tetFaces(mesh.tets[t], tetSignOf(orientationSigns, t));
        for (size_t k = 0; k < 4; ++k) {
            const size_t o = 4 * t + k;
            const uint32_t head = faceOf[o];
            size_t f;
            if (head == o) {
                f = table.vertices.size();
                table.vertices.push_back(faces[k].vertices);
                table.tetAbove.push_back(kOutside);
                table.tetBelow.push_back(kOutside);
                incidence.push_back(0);
            } else {
                f = faceOf[head];
            }
            faceOf[o] = uint32_t(f);
            if (++incidence[f] > 2) {
                if (incidence[f] == 3 && defects) {
                    ++defects->overSharedCount;
                    if (defects->overShared.size() < 16) defects->overShared.push_back(f);
                }
                incidence[f] = 3;
                continue;
            }
            int32_t &sideSlot = faces[k].above ? table.tetAbove[f] : table.tetBelow[f];
            if (sideSlot != kOutside) {
                if (defects) {
                    ++defects->sameSideCount;
                    if (defects->sameSide.size() < 16) defects->sameSide.push_back(f);
                }
                continue;
            }
            sideSlot = int32_t(t);
        }
    }
    return table;
}

} // namespace tetscan

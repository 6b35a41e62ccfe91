#include "mesh/face_table.h"

#include <algorithm>

namespace tetscan {

namespace {

// Parity of the permutation that sorts four distinct values: +1 even, -1 odd.
int permutationParity(std::array<Index, 4> p) {
    int parity = 1;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            if (p[i] > p[j]) parity = -parity;
    return parity;
}

uint64_t hashTriple(Index a, Index b, Index c) {
    uint64_t h = uint64_t(a) * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t(b) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2)) * 0xC2B2AE3D27D4EB4Full;
    h ^= (uint64_t(c) + 0x165667B19E3779F9ull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
    return h ^ (h >> 31);
}

} // namespace

size_t FaceTable::boundaryCount() const {
    size_t n = 0;
    for (size_t f = 0; f < size(); ++f) n += isBoundary(f) ? 1 : 0;
    return n;
}

FaceTable buildFaceTable(const TetMesh &mesh, const std::vector<int8_t> &orientationSigns,
                         FaceTableDefects *defects) {
    const size_t nt = mesh.tetCount();
    FaceTable table;
    table.vertices.reserve(2 * nt + 16);
    table.tetAbove.reserve(2 * nt + 16);
    table.tetBelow.reserve(2 * nt + 16);

    // Open addressing with linear probing, load factor <= 0.5 (at most 4 nt distinct faces).
    size_t capacity = 16;
    while (capacity < 8 * nt) capacity <<= 1;
    const size_t mask = capacity - 1;
    std::vector<int32_t> slots(capacity, -1);
    std::vector<uint8_t> incidence; // per face: number of incident tets seen
    incidence.reserve(2 * nt + 16);

    for (size_t t = 0; t < nt; ++t) {
        const std::array<Index, 4> &tet = mesh.tets[t];
        const int tetSign = orientationSigns.empty() ? 1 : orientationSigns[t];
        for (int k = 0; k < 4; ++k) {
            // Face opposite vertex k, with the opposite vertex last.
            std::array<Index, 4> order;
            int m = 0;
            for (int i = 0; i < 4; ++i)
                if (i != k) order[m++] = tet[i];
            order[3] = tet[k];
            // orient(order) = parity(tet -> order) * tetSign; moving vertex k to the end is a cyclic shift
            // of 4 - k positions past it, i.e. (3 - k) transpositions.
            int shiftParity = ((3 - k) % 2 == 0) ? 1 : -1;
            std::array<Index, 3> face = {order[0], order[1], order[2]};
            // Sorting the three face vertices (opposite stays last) changes the sign by its parity.
            int sortParity = permutationParity({order[0], order[1], order[2], Index(0xFFFFFFFFu)});
            std::sort(face.begin(), face.end());
            // The opposite vertex lies above (on the side of n) iff orient(face sorted, opposite) > 0.
            const bool above = shiftParity * sortParity * tetSign > 0;

            size_t slot = hashTriple(face[0], face[1], face[2]) & mask;
            int32_t id;
            for (;;) {
                id = slots[slot];
                if (id < 0 || table.vertices[size_t(id)] == face) break;
                slot = (slot + 1) & mask;
            }
            if (id < 0) {
                id = int32_t(table.vertices.size());
                slots[slot] = id;
                table.vertices.push_back(face);
                table.tetAbove.push_back(kOutside);
                table.tetBelow.push_back(kOutside);
                incidence.push_back(0);
            }
            const size_t f = size_t(id);
            if (++incidence[f] > 2) {
                if (incidence[f] == 3 && defects) {
                    ++defects->overSharedCount;
                    if (defects->overShared.size() < 16) defects->overShared.push_back(f);
                }
                incidence[f] = 3;
                continue;
            }
            int32_t &sideSlot = above ? table.tetAbove[f] : table.tetBelow[f];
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

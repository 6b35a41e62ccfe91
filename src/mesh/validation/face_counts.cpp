#include "mesh/validation/face_counts.h"

#include <algorithm>

namespace tetscan {

FaceCounts countFaces(const std::vector<std::array<Index, 4>> &tets) {
    // Sorting 4n packed triples is O(n log n) but cache-friendly and allocation-light; a face key of three
    // 32-bit ids needs 96 bits, kept as a (high 64, low 32) pair.
    struct Key {
        uint64_t hi;
        uint32_t lo;
        bool operator<(const Key &o) const { return hi != o.hi ? hi < o.hi : lo < o.lo; }
        bool operator==(const Key &o) const { return hi == o.hi && lo == o.lo; }
    };
    std::vector<Key> keys;
    keys.reserve(4 * tets.size());
    for (std::array<Index, 4> t : tets) {
        std::sort(t.begin(), t.end());
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[3]) continue;
        for (int k = 0; k < 4; ++k) {
            Index f[3];
            int m = 0;
            for (int i = 0; i < 4; ++i)
                if (i != k) f[m++] = t[i];
            keys.push_back({(uint64_t(f[0]) << 32) | f[1], f[2]});
        }
    }
    std::sort(keys.begin(), keys.end());
    FaceCounts counts;
    for (size_t i = 0; i < keys.size();) {
        size_t j = i;
        while (j < keys.size() && keys[j] == keys[i]) ++j;
        ++counts.faces;
        counts.boundaryFaces += (j - i == 1) ? 1 : 0;
        i = j;
    }
    return counts;
}

} // namespace tetscan

// Counts printed the way SOURCE.md files and users write them: 187,395 (thousands grouped by commas).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tetscan {

inline std::string groupThousands(uint64_t n) {
    std::string digits = std::to_string(n), out;
    for (size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

// "0, 1, 2" for the first ids of a finding.
inline std::string joinIds(const std::vector<uint64_t> &ids) {
    std::string s;
    for (size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
    return s;
}

} // namespace tetscan

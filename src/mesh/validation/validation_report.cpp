// Text and JSON forms of a ValidationReport (`tetscan validate`, `tetscan validate --json`).
#include "mesh/validation/count_format.h"
#include "mesh/validation/mesh_validator.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace tetscan {

namespace {

const char *statusOf(const Finding &f) {
    if (f.skipped) return "skipped";
    if (f.count == 0) return "ok";
    if (f.repairable) return "repair";
    if (f.warning) return "warning";
    return "invalid";
}

std::string sentence(const Finding &f) {
    std::string s = groupThousands(f.count) + " " + f.description;
    if (!f.firstIds.empty()) s += " (first: " + joinIds(f.firstIds) + ")";
    return s;
}

std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

} // namespace

const Finding *ValidationReport::find(const std::string &check) const {
    for (const Finding &f : findings)
        if (f.check == check) return &f;
    return nullptr;
}

bool ValidationReport::valid() const {
    for (const Finding &f : findings)
        if (f.invalidates()) return false;
    return true;
}

std::vector<std::string> ValidationReport::problems() const {
    std::vector<std::string> out;
    for (const Finding &f : findings)
        if (f.invalidates()) out.push_back(sentence(f));
    return out;
}

std::string ValidationReport::toText() const {
    const MeshStatistics &s = statistics;
    std::string out;
    out += "mesh: " + groupThousands(s.vertices) + " vertices, " + groupThousands(s.tetrahedra) + " tetrahedra, " +
           groupThousands(s.faces) + " faces (" + groupThousands(s.boundaryFaces) + " boundary)\n";
    out += "after repairs: " + groupThousands(s.repairedTetrahedra) + " tetrahedra, " +
           groupThousands(s.repairedFaces) + " faces (" + groupThousands(s.repairedBoundaryFaces) + " boundary), " +
           groupThousands(s.components) + (s.components == 1 ? " connected component\n" : " connected components\n");
    out += "volume: " + number(s.tetVolume) + " (sum of tetrahedra), " + number(s.boundaryVolume) +
           " (enclosed by the boundary), rounding bound " + number(s.volumeTolerance) + "\n";
    size_t repairs = 0, warnings = 0;
    for (const Finding &f : findings) {
        char head[96];
        std::snprintf(head, sizeof head, "  %-8s %-28s %12s  ", statusOf(f), f.check.c_str(),
                      groupThousands(f.count).c_str());
        out += head + f.description;
        if (!f.firstIds.empty()) out += "; first: " + joinIds(f.firstIds);
        out += "\n";
        if (f.count > 0 && f.repairable) ++repairs;
        if (f.count > 0 && f.warning) ++warnings;
    }
    const std::vector<std::string> bad = problems();
    if (bad.empty()) {
        out += "result: valid";
        if (repairs || warnings)
            out += " (" + std::to_string(repairs) + " kind(s) of repair applied by the renderer, " +
                   std::to_string(warnings) + " warning(s))";
        out += "\n";
    } else {
        out += "result: INVALID (" + std::to_string(bad.size()) + " problem(s))\n";
        for (const std::string &p : bad) out += "  - " + p + "\n";
    }
    out += "time: " + number(s.seconds) + " s\n";
    return out;
}

std::string ValidationReport::toJson() const {
    const MeshStatistics &s = statistics;
    nlohmann::json j;
    j["valid"] = valid();
    j["statistics"] = {{"vertices", s.vertices},
                       {"tetrahedra", s.tetrahedra},
                       {"faces", s.faces},
                       {"boundary_faces", s.boundaryFaces},
                       {"repaired_tetrahedra", s.repairedTetrahedra},
                       {"repaired_faces", s.repairedFaces},
                       {"repaired_boundary_faces", s.repairedBoundaryFaces},
                       {"components", s.components},
                       {"component_first_tets", s.componentFirstTets},
                       {"tet_volume", s.tetVolume},
                       {"boundary_volume", s.boundaryVolume},
                       {"volume_tolerance", s.volumeTolerance},
                       {"seconds", s.seconds}};
    nlohmann::json list = nlohmann::json::array();
    for (const Finding &f : findings)
        list.push_back({{"check", f.check},
                        {"status", statusOf(f)},
                        {"count", f.count},
                        {"first_ids", f.firstIds},
                        {"description", f.description}});
    j["findings"] = list;
    j["problems"] = problems();
    return j.dump(2) + "\n";
}

} // namespace tetscan

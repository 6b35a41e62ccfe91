// make_golden_mesh: writes the mesh of a golden scene (golden/manifest.json, docs/golden.md) from its generator
// spec, so that generated meshes are rebuilt at test time instead of being committed.
//
// The spec is the manifest's "generator" object, a JSON object naming one of the analytic generators of
// src/mesh/mesh_generators.h and its parameters:
//   {"kind":"cube_grid",          "cells":[nx,ny,nz], "origin":[x,y,z], "spacing":[hx,hy,hz], "split":"five"|"six"}
//   {"kind":"jittered_grid",      ... as cube_grid ..., "fraction":f, "seed":n}
//   {"kind":"non_convex_u",       "n":n, "origin":[..], "spacing":[..], "split":"five"|"six"}
//   {"kind":"single_tetrahedron", "corners":[[x,y,z] x4], "values":[v0,v1,v2,v3]}
// Every kind but single_tetrahedron also takes "field":{"gradient":[gx,gy,gz],"offset":c}, the linear point
// field (default: the generators' x + 2y + 3z). Omitted keys take the generators' defaults; an unknown key is
// an error, so a typo cannot silently produce a different mesh. The output is binary VTK legacy
// (writeVtkLegacy), whose bytes depend only on the mesh: the same spec gives the same SHA-256 on every run.
//
// Usage: make_golden_mesh SPEC_JSON OUTPUT.vtk      (SPEC_JSON is the JSON text itself)
// Exit codes: 0 written, 1 bad spec or write failure (message on stderr), 2 wrong arguments.
#include "core/error.h"
#include "mesh/mesh_generators.h"
#include "mesh/vtk_writer.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <set>
#include <stdexcept>
#include <string>

namespace {

using nlohmann::json;
using tetscan::Vec3;

[[noreturn]] void specError(const std::string &message) { throw std::invalid_argument("generator spec: " + message); }

void requireOnlyKeys(const json &spec, const std::set<std::string> &allowed) {
    for (const auto &item : spec.items())
        if (!allowed.count(item.key())) specError("unknown key \"" + item.key() + "\"");
}

double number(const json &value, const std::string &key) {
    if (!value.is_number()) specError("\"" + key + "\" must be a number");
    return value.get<double>();
}

int positiveCount(const json &value, const std::string &key) {
    if (!value.is_number_integer() || value.get<long long>() < 1 || value.get<long long>() > 1000)
        specError("\"" + key + "\" must be an integer in 1..1000");
    return value.get<int>();
}

Vec3 toVec3(const json &v, const std::string &key) {
    if (!v.is_array() || v.size() != 3) specError("\"" + key + "\" must be an array of 3 numbers");
    return {number(v[0], key), number(v[1], key), number(v[2], key)};
}

Vec3 vec3(const json &spec, const std::string &key, Vec3 fallback) {
    return spec.contains(key) ? toVec3(spec[key], key) : fallback;
}

tetscan::CubeSplit split(const json &spec) {
    if (!spec.contains("split")) return tetscan::CubeSplit::Five;
    const json &s = spec["split"];
    if (s == "five") return tetscan::CubeSplit::Five;
    if (s == "six") return tetscan::CubeSplit::Six;
    specError("\"split\" must be \"five\" or \"six\"");
}

tetscan::LinearFunction field(const json &spec) {
    tetscan::LinearFunction f{{1, 2, 3}, 0};
    if (!spec.contains("field")) return f;
    const json &fs = spec["field"];
    if (!fs.is_object()) specError("\"field\" must be an object {\"gradient\":[..], \"offset\":c}");
    requireOnlyKeys(fs, {"gradient", "offset"});
    f.gradient = vec3(fs, "gradient", f.gradient);
    if (fs.contains("offset")) f.offset = number(fs["offset"], "offset");
    return f;
}

std::array<int, 3> cells(const json &spec) {
    if (!spec.contains("cells") || !spec["cells"].is_array() || spec["cells"].size() != 3)
        specError("\"cells\" must be an array of 3 integers");
    const json &c = spec["cells"];
    return {positiveCount(c[0], "cells"), positiveCount(c[1], "cells"), positiveCount(c[2], "cells")};
}

tetscan::TetMesh generate(const json &spec) {
    if (!spec.is_object() || !spec.contains("kind") || !spec["kind"].is_string())
        specError("must be an object with a string \"kind\"");
    const std::string kind = spec["kind"];
    if (kind == "cube_grid") {
        requireOnlyKeys(spec, {"kind", "cells", "origin", "spacing", "split", "field"});
        const auto n = cells(spec);
        return tetscan::cubeGrid(n[0], n[1], n[2], vec3(spec, "origin", {0, 0, 0}), vec3(spec, "spacing", {1, 1, 1}),
                                 split(spec), field(spec));
    }
    if (kind == "jittered_grid") {
        requireOnlyKeys(spec, {"kind", "cells", "origin", "spacing", "split", "field", "fraction", "seed"});
        const auto n = cells(spec);
        if (!spec.contains("fraction")) specError("jittered_grid needs \"fraction\"");
        if (!spec.contains("seed") || !spec["seed"].is_number_unsigned()) specError("\"seed\" must be an unsigned integer");
        return tetscan::jitteredGrid(n[0], n[1], n[2], number(spec["fraction"], "fraction"), spec["seed"].get<uint64_t>(),
                                     vec3(spec, "origin", {0, 0, 0}), vec3(spec, "spacing", {1, 1, 1}), split(spec),
                                     field(spec));
    }
    if (kind == "non_convex_u") {
        requireOnlyKeys(spec, {"kind", "n", "origin", "spacing", "split", "field"});
        if (!spec.contains("n")) specError("non_convex_u needs \"n\"");
        return tetscan::nonConvexU(positiveCount(spec["n"], "n"), vec3(spec, "origin", {0, 0, 0}),
                                   vec3(spec, "spacing", {1, 1, 1}), split(spec), field(spec));
    }
    if (kind == "single_tetrahedron") {
        requireOnlyKeys(spec, {"kind", "corners", "values"});
        std::array<Vec3, 4> corners = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
        std::array<double, 4> values = {0, 1, 2, 3};
        if (spec.contains("corners")) {
            const json &c = spec["corners"];
            if (!c.is_array() || c.size() != 4) specError("\"corners\" must be an array of 4 points");
            for (size_t i = 0; i < 4; ++i) corners[i] = toVec3(c[i], "corners");
        }
        if (spec.contains("values")) {
            const json &v = spec["values"];
            if (!v.is_array() || v.size() != 4) specError("\"values\" must be an array of 4 numbers");
            for (size_t i = 0; i < 4; ++i) values[i] = number(v[i], "values");
        }
        return tetscan::singleTetrahedron(corners, values);
    }
    specError("unknown kind \"" + kind + "\" (cube_grid, jittered_grid, non_convex_u, single_tetrahedron)");
}

} // namespace

int main(int argc, char **argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s SPEC_JSON OUTPUT.vtk\n", argv[0]);
        return tetscan::kExitUsage;
    }
    try {
        const json spec = json::parse(argv[1]);
        const tetscan::TetMesh mesh = generate(spec);
        tetscan::VtkWriteOptions options;
        // The title is part of the bytes and so of the hash: the canonical spec, nothing run-dependent.
        options.title = "tetscan golden mesh " + spec.dump();
        tetscan::writeVtkLegacy(mesh, argv[2], options);
        std::printf("{\"output\":\"%s\", \"vertices\":%zu, \"tetrahedra\":%zu}\n", argv[2], mesh.vertexCount(),
                    mesh.tetCount());
        return tetscan::kExitSuccess;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "make_golden_mesh: %s\n", e.what());
        return tetscan::kExitInvalidInput;
    }
}

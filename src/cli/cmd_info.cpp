// `tetscan info MESH`: counts, bounds, fields with their ranges, format details. Fast: no exact
// predicates, only one sort of the faces for the face counts.
#include "cli/commands.h"
#include "core/error.h"
#include "mesh/validation/face_counts.h"
#include "mesh/mesh_reader.h"
#include "mesh/validation/count_format.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

namespace tetscan {

namespace {

std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// Range over the finite values of a field: the component itself (scalars) or the magnitude (vectors),
// plus per-component ranges for vectors.
std::string describeField(const Field &field) {
    const size_t n = field.count();
    std::string s = "  " + field.name + ": " + (field.association == FieldAssociation::Point ? "point" : "cell") +
                    ", " + std::to_string(field.components) + (field.components == 1 ? " component" : " components") +
                    ", " + (field.sourceType.empty() ? "unknown type" : field.sourceType);
    auto range = [&](auto value) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        uint64_t nonFinite = 0;
        for (size_t i = 0; i < n; ++i) {
            const double v = value(i);
            if (!std::isfinite(v)) {
                ++nonFinite;
                continue;
            }
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        std::string r = lo <= hi ? "[" + number(lo) + ", " + number(hi) + "]" : "[no finite value]";
        if (nonFinite) r += " (" + groupThousands(nonFinite) + " non-finite)";
        return r;
    };
    if (field.components == 1) {
        s += ", range " + range([&](size_t i) { return field.values[i]; });
    } else {
        s += ", magnitude range " + range([&](size_t i) { return field.scalar(i); });
        for (int c = 0; c < field.components; ++c)
            s += "\n    component " + std::to_string(c) + " range " +
                 range([&](size_t i) { return field.values[i * size_t(field.components) + size_t(c)]; });
    }
    return s + "\n";
}

} // namespace

void addInfoCommand(CLI::App &app, CommandAction &run) {
    auto meshPath = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand("info", "Print counts, bounds, fields and their ranges, and format details");
    cmd->add_option("MESH", *meshPath, "mesh file")->required();
    cmd->callback([&run, meshPath] {
        run = [meshPath]() -> int {
            const TetMesh mesh = readMesh(*meshPath); // InputError -> "tetscan: <message>", exit 1 (main.cpp)
            const MeshSourceInfo &src = mesh.source;
            const FaceCounts faces = countFaces(mesh.tets); // by incidence: no orientation needed

            std::string out = *meshPath + "\n";
            out += "format: " + src.format + (src.encoding.empty() ? "" : ", " + src.encoding) +
                   (src.gzipped ? ", gzip-compressed" : "") + "\n";
            for (const std::string &note : src.notes) out += "note: " + note + "\n";
            out += "vertices: " + groupThousands(mesh.vertexCount()) + "\n";
            out += "tetrahedra: " + groupThousands(mesh.tetCount()) + "\n";
            out += "input cells: " + groupThousands(src.inputCells) + "\n";
            out += "faces: " + groupThousands(faces.faces) + "\n";
            out += "boundary faces: " + groupThousands(faces.boundaryFaces) + "\n";
            const BBox b = mesh.bounds();
            if (b.empty())
                out += "bounds: empty\n";
            else
                out += "bounds: x [" + number(b.lo.x) + ", " + number(b.hi.x) + "], y [" + number(b.lo.y) + ", " +
                       number(b.hi.y) + "], z [" + number(b.lo.z) + ", " + number(b.hi.z) + "]\n";
            out += "fields: " + std::to_string(mesh.pointFields.size() + mesh.cellFields.size()) + "\n";
            for (const Field &f : mesh.pointFields) out += describeField(f);
            for (const Field &f : mesh.cellFields) out += describeField(f);
            std::fwrite(out.data(), 1, out.size(), stdout);
            return kExitSuccess;
        };
    });
}

} // namespace tetscan

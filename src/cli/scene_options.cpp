#include "cli/scene_options.h"

#include "core/cpu_timer.h"
#include "core/error.h"
#include "mesh/mesh_reader.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace tetscan {

void addSceneOptions(CLI::App &cmd, SceneOptions &o) {
    cmd.add_option("MESH", o.meshPath, "tetrahedral mesh (.vtk .vtu .off .node .msh PLOT3D, optionally .gz)")
        ->required();
    cmd.add_option("--view", o.viewPath, "VIEW.json camera (default: auto-framed, see --azimuth)");
    cmd.add_option("--azimuth", o.azimuth, "degrees about the up axis, around the auto-framed box");
    cmd.add_option("--elevation", o.elevation, "degrees towards the up axis");
    cmd.add_option("--zoom", o.zoom, "zoom factor (> 1 narrows the field of view)");
    cmd.add_option("--tf", o.tfPath, "TF.json transfer function (default: a ramp over the field's range)");
    cmd.add_option("--field", o.field, "field to render (default: the first point field)");
    cmd.add_option("--size", o.size, "image size WxH")->default_val("512x512");
    cmd.add_option("--background", o.background, "PNG background R,G,B in [0,1]")->default_val("0,0,0");
    cmd.add_flag("--quiet", o.quiet, "no repair report or progress on stderr");
}

std::array<int, 2> parseSize(const std::string &text) {
    long long w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%lld%c%lld%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
        throw UsageError("--size must look like 512x512, got \"" + text + "\"");
    // 65536 per side keeps pixel coordinates exact in the rasteriser's fixed point; 2^31 pixels keeps
    // the gathered image's byte count within what MPI counts can address in chunks.
    if (w < 1 || h < 1 || w > 65536 || h > 65536 || w * h > (1ll << 31))
        throw UsageError("--size " + text + " is outside 1x1 .. 65536x65536 (at most 2^31 pixels)");
    return {int(w), int(h)};
}

std::array<double, 3> parseBackground(const std::string &text) {
    std::array<double, 3> c{};
    std::stringstream ss(text);
    std::string part;
    int k = 0;
    while (std::getline(ss, part, ',')) {
        if (k >= 3) break;
        char *end = nullptr;
        c[size_t(k)] = std::strtod(part.c_str(), &end);
        if (end == part.c_str() || *end != '\0' || !(c[size_t(k)] >= 0 && c[size_t(k)] <= 1))
            throw UsageError("--background must be three numbers in [0,1] like 0,0,0, got \"" + text + "\"");
        ++k;
    }
    if (k != 3 || std::getline(ss, part, ','))
        throw UsageError("--background must be three numbers in [0,1] like 0,0,0, got \"" + text + "\"");
    return c;
}

LoadedScene loadScene(const SceneOptions &o) {
    const std::array<int, 2> size = parseSize(o.size);
    LoadedScene loaded;
    const double t0 = wallSeconds();
    loaded.scene.mesh = readMesh(o.meshPath);
    loaded.readSeconds = wallSeconds() - t0;
    TetMesh &mesh = loaded.scene.mesh;
    loaded.repairs = repairForRendering(mesh);
    if (!o.quiet)
        for (const std::string &m : loaded.repairs.messages()) std::fprintf(stderr, "tetscan: %s: %s\n", o.meshPath.c_str(), m.c_str());
    loaded.scene.scalar = bindScalar(mesh, o.field);
    const ViewSpec view = o.viewPath.empty()
                              ? autoFrameView(mesh.bounds(), o.azimuth, o.elevation, o.zoom, size[0], size[1])
                              : readViewFile(o.viewPath);
    loaded.scene.camera.emplace(view, size[0], size[1], o.viewPath.empty() ? "auto-framed view" : o.viewPath);
    if (o.tfPath.empty())
        loaded.scene.tf.emplace(defaultTransferFunction(loaded.scene.scalar.lo, loaded.scene.scalar.hi,
                                                        defaultUnitDistance(mesh)));
    else
        loaded.scene.tf.emplace(readTransferFunctionFile(o.tfPath));
    return loaded;
}

} // namespace tetscan

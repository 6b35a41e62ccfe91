// `tetscan render`: the production renderer (SPEC section 2).
#include "cli/commands.h"
#include "cli/scene_options.h"
#include "core/cpu_timer.h"
#include "core/error.h"
#include "io/image_io.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>

namespace tetscan {

namespace {

struct RenderOptions {
    SceneOptions scene;
    std::string output;
    std::string scheme = "horizontal";
    std::string integrator = kDefaultIntegrator;
    std::string statsPath;
};

// The camera and transfer function actually used, so a run can be reproduced (and compared with other
// renderers by tools/bench_render.py) even when they were chosen automatically.
nlohmann::json sceneJson(const Scene &scene) {
    const ViewSpec &v = scene.camera->view();
    nlohmann::json view = {{"eye", {v.eye.x, v.eye.y, v.eye.z}},
                           {"target", {v.target.x, v.target.y, v.target.z}},
                           {"up", {v.up.x, v.up.y, v.up.z}}};
    if (v.projection == Projection::Perspective) {
        view["projection"] = "perspective";
        view["fov_y_deg"] = v.fovYDeg;
    } else {
        view["projection"] = "orthographic";
        view["height"] = v.orthoHeight;
    }
    nlohmann::json rgb = nlohmann::json::array(), alpha = nlohmann::json::array();
    for (const ColorPoint &c : scene.tf->colorPoints()) rgb.insert(rgb.end(), {c.s, c.r, c.g, c.b});
    for (const OpacityPoint &o : scene.tf->opacityPoints()) alpha.insert(alpha.end(), {o.s, o.alpha, 0.5, 0.0});
    nlohmann::json tf = {{"RGBPoints", rgb}, {"Points", alpha}, {"unit_distance", scene.tf->unitDistance()}};
    return {{"view", view}, {"transfer_function", tf}, {"field", scene.scalar.name}};
}

void writeStats(const std::string &path, const RenderOptions &o, const Scene &scene, size_t triangles,
                const RenderStats &rs, const nlohmann::json &phases) {
    const Camera &camera = *scene.camera;
    const TetMesh &mesh = scene.mesh;
    nlohmann::json j;
    j["ranks"] = 1;
    j["scheme"] = o.scheme;
    j["integrator"] = o.integrator;
    j["width"] = camera.width();
    j["height"] = camera.height();
    j["triangles"] = triangles;
    j["tetrahedra"] = mesh.tetCount();
    j["coefficients"] = {{"a", 0.0}, {"b", 0.0}, {"c", 0.0}};
    j["phases_s"] = phases;
    nlohmann::json rank;
    rank["rank"] = 0;
    rank["region"] = nlohmann::json::array({nlohmann::json::array({0, 0, camera.width(), camera.height()})});
    rank["triangles"] = rs.triangles;
    rank["spans"] = rs.spans;
    rank["pixels"] = rs.pixels;
    rank["fragments"] = rs.fragments;
    rank["broken_chains"] = rs.brokenChains;
    rank["estimated_work"] = 0.0;
    rank["render_s"] = rs.renderSeconds;
    rank["render_cpu_s"] = rs.renderCpuSeconds;
    rank["triangles_received"] = triangles;
    rank["bytes_sent"] = 0;
    j["per_rank"] = nlohmann::json::array({rank});
    j["load_balance_estimated_pct"] = 100.0;
    j["load_balance_actual_pct"] = 100.0;
    j["scene"] = sceneJson(scene);
    j["fragments_per_second"] = rs.renderSeconds > 0 ? double(rs.fragments) / rs.renderSeconds : 0.0;
    const std::string tmp = path + ".tmp" + std::to_string(getpid());
    {
        std::ofstream out(tmp);
        if (!out) throw InputError(path, "", "cannot write the statistics file");
        out << j.dump(2) << "\n";
        if (!out) throw InputError(path, "", "cannot write the statistics file");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw InputError(path, "", "cannot write the statistics file");
    }
}

int runRender(const RenderOptions &o) {
    const double t0 = wallSeconds();
    imageFormatFromPath(o.output); // reject a bad extension before any work
    if (o.scheme != "horizontal" && o.scheme != "recursive")
        throw UsageError("--scheme must be horizontal or recursive, got \"" + o.scheme + "\"");
    LoadedScene loaded = loadScene(o.scene);
    Scene &scene = loaded.scene;
    const double tRead = wallSeconds();

    const FrameSetup frame = setUpFrame(scene);
    const std::vector<RenderTriangle> &triangles = frame.triangles;
    const double tSetup = wallSeconds();

    const Camera &camera = *scene.camera;
    std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator(o.integrator, *scene.tf);
    ScanlineRenderer renderer(camera, *integrator, scene.scalar.association == FieldAssociation::Cell,
                              frame.sceneRadius);
    Image image(camera.width(), camera.height());
    const RenderStats rs =
        renderer.render(triangles, Region{0, 0, camera.width(), camera.height()}, image, !o.scene.quiet);
    const double tRender = wallSeconds();

    // Like ParaView's "Save Screenshot", a missing output folder is created.
    const std::filesystem::path parent = std::filesystem::path(o.output).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    writeImage(image, o.output, parseBackground(o.scene.background));
    const double tEnd = wallSeconds();
    if (!o.statsPath.empty()) {
        nlohmann::json phases = {{"read", loaded.readSeconds}, {"prepare", tSetup - t0 - loaded.readSeconds},
                                 {"distribute", 0.0},
                                 {"estimate", 0.0}, {"partition", 0.0}, {"exchange", 0.0},
                                 {"render", tRender - tSetup}, {"gather", 0.0}, {"write", tEnd - tRender},
                                 {"total", tEnd - t0}};
        writeStats(o.statsPath, o, scene, triangles.size(), rs, phases);
    }
    if (!o.scene.quiet) std::fprintf(stderr, "tetscan: wrote %s\n", o.output.c_str());
    return kExitSuccess;
}

} // namespace

void addRenderCommand(CLI::App &app, CommandAction &run) {
    auto opts = std::make_shared<RenderOptions>();
    CLI::App *cmd = app.add_subcommand("render", "render a mesh with the Scanline Z-buffer ray caster");
    addSceneOptions(*cmd, opts->scene);
    cmd->add_option("-o,--output", opts->output, "output image (.png or .exr)")->required();
    cmd->add_option("--scheme", opts->scheme, "image-space subdivision: horizontal or recursive");
    cmd->add_option("--integrator", opts->integrator, "midpoint or accurate (default)");
    cmd->add_option("--stats", opts->statsPath, "write statistics JSON (SPEC section 6)");
    cmd->callback([opts, &run]() { run = [opts]() { return runRender(*opts); }; });
}

} // namespace tetscan

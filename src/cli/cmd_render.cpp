// `tetscan render`: the production renderer (SPEC section 2).
#include "cli/commands.h"
#include "cli/scene_options.h"
#include "core/cpu_timer.h"
#include "core/error.h"
#include "io/image_io.h"
#include "parallel/communicator.h"
#include "parallel/parallel_render.h"
#include "parallel/triangle_routing.h"
#include "parallel/work_model.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>
#include <unistd.h>

namespace tetscan {

namespace {

struct RenderOptions {
    SceneOptions scene;
    std::string output;
    std::string scheme = "horizontal";
    std::string integrator = kDefaultIntegrator;
    std::string statsPath;
    std::string workModelPath;
    double termination = ScanlineOptions::kDefaultTerminationTransmittance;
    int threads = 0;
    bool noCulling = false;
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
    for (const ColorPoint &c : scene.tf->colorPoints())
        rgb.insert(rgb.end(), {c.s, c.r, c.g, c.b});
    for (const OpacityPoint &o : scene.tf->opacityPoints())
        alpha.insert(alpha.end(), {o.s, o.alpha, 0.5, 0.0});
    nlohmann::json tf = {{"RGBPoints", rgb}, {"Points", alpha}, {"unit_distance", scene.tf->unitDistance()}};
    return {{"view", view}, {"transfer_function", tf}, {"field", scene.scalar.name}};
}

// The phase times of the slowest rank (each phase ends in a collective, so that is how long it took).
nlohmann::json phaseJson(const std::vector<RankReport> &ranks, double read, double prepare, double write,
                         double total) {
    PhaseSeconds m;
    for (const RankReport &r : ranks) {
        m.distribute = std::max(m.distribute, r.phases.distribute);
        m.estimate = std::max(m.estimate, r.phases.estimate);
        m.partition = std::max(m.partition, r.phases.partition);
        m.exchange = std::max(m.exchange, r.phases.exchange);
        m.render = std::max(m.render, r.phases.render);
        m.gather = std::max(m.gather, r.phases.gather);
    }
    return {{"read", read},           {"prepare", prepare},       {"distribute", m.distribute},
            {"estimate", m.estimate}, {"partition", m.partition}, {"exchange", m.exchange},
            {"render", m.render},     {"gather", m.gather},       {"write", write},
            {"total", total}};
}

struct FrameFacts {
    size_t triangles = 0, tetrahedra = 0;
    CullCounts culled;
    nlohmann::json scene;
};

void writeStats(const std::string &path, const RenderOptions &o, const FrameDescription &frame, const FrameFacts &facts,
                const ParallelResult &result, const nlohmann::json &phases) {
    nlohmann::json j;
    j["ranks"] = result.ranks.size();
    j["scheme"] = schemeName(frame.scheme);
    j["integrator"] = o.integrator;
    j["termination"] = frame.terminationTransmittance;
    j["width"] = frame.width;
    j["height"] = frame.height;
    j["triangles"] = facts.triangles;
    j["culled"] = {{"tetrahedra", facts.culled.tetsCulled},
                   {"faces_dropped", facts.culled.facesDropped},
                   {"faces_made_boundary", facts.culled.facesMadeBoundary}};
    j["tetrahedra"] = facts.tetrahedra;
    j["coefficients"] = {{"a", frame.coefficients.a}, {"b", frame.coefficients.b}, {"c", frame.coefficients.c}};
    j["phases_s"] = phases;
    nlohmann::json perRank = nlohmann::json::array();
    std::vector<double> estimated, cpu, wall;
    uint64_t fragments = 0;
    double renderWallMax = 0;
    for (const RankReport &r : result.ranks) {
        nlohmann::json rank;
        rank["rank"] = r.rank;
        rank["region"] =
            nlohmann::json::array({nlohmann::json::array({r.region.x0, r.region.y0, r.region.x1, r.region.y1})});
        rank["triangles"] = r.render.triangles;
        rank["spans"] = r.render.spans;
        rank["pixels"] = r.render.pixels;
        rank["fragments"] = r.render.fragments;
        rank["broken_chains"] = r.render.brokenChains;
        rank["misordered_chains"] = r.render.misordered;
        rank["threads"] = r.render.threads;
        rank["terminated_pixels"] = r.render.terminated;
        rank["segments_skipped"] = r.render.segmentsSkipped;
        rank["estimated_work"] = r.estimatedWork;
        rank["estimated_counts"] = {
            {"triangles", r.estimatedCounts[0]}, {"spans", r.estimatedCounts[1]}, {"pixels", r.estimatedCounts[2]}};
        rank["render_s"] = r.render.renderSeconds;
        rank["render_cpu_s"] = r.render.renderCpuSeconds;
        rank["setup_cpu_s"] = r.render.setupCpuSeconds;
        rank["triangles_distributed"] = r.trianglesDistributed;
        rank["triangles_received"] = r.trianglesReceived;
        rank["bytes_sent"] = r.bytesSent;
        auto phaseList = [](const PhaseSeconds &p) {
            return nlohmann::json{{"distribute", p.distribute}, {"estimate", p.estimate}, {"partition", p.partition},
                                  {"exchange", p.exchange},     {"render", p.render},     {"gather", p.gather}};
        };
        rank["phases_s"] = phaseList(r.phases);
        rank["phases_cpu_s"] = phaseList(r.phasesCpu);
        perRank.push_back(rank);
        estimated.push_back(r.estimatedWork);
        cpu.push_back(r.render.renderCpuSeconds);
        wall.push_back(r.render.renderSeconds);
        fragments += r.render.fragments;
        renderWallMax = std::max(renderWallMax, r.render.renderSeconds);
    }
    j["per_rank"] = perRank;
    // "Actual" load balance from thread CPU time: with more ranks than cores, wall time measures the
    // scheduler rather than the work (docs/parallel.md); the wall-time figure is reported beside it.
    j["load_balance_estimated_pct"] = loadBalancePct(estimated);
    j["load_balance_actual_pct"] = loadBalancePct(cpu);
    j["load_balance_actual_wall_pct"] = loadBalancePct(wall);
    j["scene"] = facts.scene;
    j["fragments_per_second"] = renderWallMax > 0 ? double(fragments) / renderWallMax : 0.0;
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

// Every rank runs this; rank 0 reads the scene and writes the outputs (SPEC section 2: `mpirun -np P
// tetscan render ...`; without mpirun the same code runs as one rank). Each step that can fail on one
// rank is agreed, so every rank exits with the same code.
int runRender(const RenderOptions &o) {
    const Communicator world = Communicator::world();
    const bool root = world.rank() == 0;
    const double t0 = wallSeconds();
    // Argument checks are the same on every rank: each fails alike without talking.
    imageFormatFromPath(o.output); // reject a bad extension before any work
    FrameDescription frame;
    frame.scheme = parseScheme(o.scheme);
    frame.integrator = o.integrator;
    frame.terminationTransmittance = o.termination;
    frame.threads = o.threads;

    // Rank 0 writes the image: once the scene is read, the image module is loaded meanwhile if the rank renders on
    // one thread and the node's ranks leave a core idle (every rank counts them, which is collective). Only with one
    // thread: a thread started during the load waits for it (docs/performance.md, "Start-up").
    const int onNode = world.ranksOnThisNode();
    const bool spareCore = threadsPerRank(o.threads, onNode) == 1 && onNode < long(std::thread::hardware_concurrency());
    std::optional<ImageModulePreload> preload;
    std::vector<RenderTriangle> triangles;
    FrameFacts facts;
    double readSeconds = 0;
    world.collectively("reading the scene", [&] {
        if (!root) return;
        // Scoped: the mesh is released before the faces are distributed (paper section 3, step 1).
        LoadedScene loaded = loadScene(o.scene);
        if (spareCore) preload.emplace();
        readSeconds = loaded.readSeconds;
        const Scene &scene = loaded.scene;
        makeIntegrator(o.integrator, *scene.tf); // an unknown name fails before any work
        const std::string modelPath = o.workModelPath.empty() ? defaultWorkModelPath() : o.workModelPath;
        frame.coefficients = modelPath.empty() ? kDefaultWorkCoefficients : readWorkModel(modelPath);
        FrameSetup setup = setUpFrame(scene);
        frame.view = scene.camera->view();
        frame.width = scene.camera->width();
        frame.height = scene.camera->height();
        frame.colors = scene.tf->colorPoints();
        frame.opacities = scene.tf->opacityPoints();
        frame.unitDistance = scene.tf->unitDistance();
        frame.cellData = scene.scalar.association == FieldAssociation::Cell;
        frame.sceneRadius = setup.sceneRadius;
        facts.tetrahedra = scene.mesh.tetCount();
        facts.scene = sceneJson(scene);
        // Faces of tetrahedra the transfer function makes transparent go before distribution and estimate.
        triangles = o.noCulling ? std::move(setup.triangles)
                                : cullByOpacity(std::move(setup.triangles), setup.ranges, *scene.tf, &facts.culled);
        facts.triangles = triangles.size();
    });
    const double tSetup = wallSeconds();

    ParallelResult result = renderParallel(world, frame, std::move(triangles), !o.scene.quiet);
    const double tRender = wallSeconds();

    world.collectively("writing the image", [&] {
        if (!root) return;
        // Like ParaView's "Save Screenshot", a missing output folder is created.
        const std::filesystem::path parent = std::filesystem::path(o.output).parent_path();
        std::error_code ec;
        if (!parent.empty()) std::filesystem::create_directories(parent, ec);
        writeImage(result.image, o.output, parseBackground(o.scene.background));
    });
    const double tEnd = wallSeconds();
    world.collectively("writing the statistics", [&] {
        if (!root || o.statsPath.empty()) return;
        const nlohmann::json phases =
            phaseJson(result.ranks, readSeconds, tSetup - t0 - readSeconds, tEnd - tRender, tEnd - t0);
        writeStats(o.statsPath, o, frame, facts, result, phases);
    });
    if (root && !o.scene.quiet) std::fprintf(stderr, "tetscan: wrote %s\n", o.output.c_str());
    return kExitSuccess;
}

} // namespace

void addRenderCommand(CLI::App &app, CommandAction &run) {
    auto opts = std::make_shared<RenderOptions>();
    CLI::App *cmd = app.add_subcommand("render", "render a mesh with the Scanline Z-buffer ray caster");
    addSceneOptions(*cmd, opts->scene);
    cmd->add_option("-o,--output", opts->output, "output image (.png or .exr)")->required();
    cmd->add_option("--scheme", opts->scheme, "image-space subdivision: horizontal or recursive");
    cmd->add_option("--integrator", opts->integrator,
                    "accurate (default), midpoint, or preintegrated[:N] (N x N table, default 256)");
    cmd->add_option("--stats", opts->statsPath, "write statistics JSON (SPEC section 6)");
    cmd->add_option("--work-model", opts->workModelPath,
                    "work model coefficients JSON (default: data/work-model.json, see docs/parallel.md)");
    cmd->add_option("--termination", opts->termination,
                    "early ray termination: stop a pixel once its transmittance is below this (0: never); "
                    "the most it can change a channel")
        ->check(CLI::Range(0.0, 0.5))
        ->default_val(ScanlineOptions::kDefaultTerminationTransmittance);
    cmd->add_flag("--no-culling", opts->noCulling,
                  "keep the faces of tetrahedra that the transfer function makes fully transparent");
    cmd->add_option("--threads", opts->threads, "threads per rank (0: the node's cores shared among its ranks)")
        ->check(CLI::Range(0, 1024))
        ->default_val(0);
    cmd->callback([opts, &run]() { run = [opts]() { return runRender(*opts); }; });
}

} // namespace tetscan

// `tetscan oracle MESH [scene options] -o OUT.exr`: the reference image (SPEC section 2, docs/oracle.md).
// Only meshes that pass validation are rendered: the oracle's answer is only meaningful for a mesh whose
// tetrahedra tile space without overlaps, which the exact (CGAL) checks establish.
#include "cli/commands.h"
#include "cli/scene_options.h"
#include "core/error.h"
#include "io/image_io.h"
#include "mesh/validation/mesh_validator.h"
#include "oracle/oracle_renderer.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <memory>

namespace tetscan {

namespace {

struct OracleCommandOptions {
    SceneOptions scene;
    std::string output;
    std::string statsPath;
    int threads = 0;
};

void writeStats(const OracleStats &s, int width, int height, const std::string &path) {
    nlohmann::json j = {{"width", width},
                        {"height", height},
                        {"rays", s.rays},
                        {"embree_hits", s.embreeHits},
                        {"candidate_tetrahedra", s.candidateTets},
                        {"recovered_tetrahedra", s.recoveredTets},
                        {"segments", s.segments},
                        {"pieces", s.pieces},
                        {"quadrature_nodes", s.quadratureNodes},
                        {"max_overlap", s.maxOverlap},
                        {"margin_world", s.marginWorld},
                        {"tetrahedra_without_margin_guarantee", s.tetsWithoutMarginGuarantee},
                        {"phases_s", {{"build", s.buildSeconds}, {"render", s.renderSeconds}}}};
    std::ofstream out(path, std::ios::binary);
    if (!out) throw InputError(path, "", "cannot write the statistics file");
    out << j.dump(2) << "\n";
    if (!out) throw InputError(path, "", "cannot write the statistics file");
}

int runOracle(const OracleCommandOptions &o) {
    if (imageFormatFromPath(o.output) != ImageFormat::Exr)
        throw UsageError("tetscan oracle writes float EXR only (the reference must not be quantised), got \"" +
                         o.output + "\"");
    if (o.threads < 0) throw UsageError("--threads must be 0 (all cores) or positive");
    LoadedScene loaded = loadScene(o.scene);
    const ValidationReport report = validateMesh(loaded.scene.mesh);
    if (!report.valid()) {
        std::fprintf(stderr, "tetscan: %s: invalid mesh, the oracle renders only meshes that pass validation:\n",
                     o.scene.meshPath.c_str());
        for (const std::string &p : report.problems())
            std::fprintf(stderr, "tetscan: %s: %s\n", o.scene.meshPath.c_str(), p.c_str());
        return kExitInvalidInput;
    }
    OracleOptions options;
    options.showProgress = !o.scene.quiet;
    options.threads = o.threads;
    OracleStats stats;
    const Image image = renderOracle(loaded.scene, options, &stats);
    writeImage(image, o.output);
    if (!o.statsPath.empty()) writeStats(stats, image.width, image.height, o.statsPath);
    return kExitSuccess;
}

} // namespace

void addOracleCommand(CLI::App &app, CommandAction &run) {
    auto options = std::make_shared<OracleCommandOptions>();
    CLI::App *cmd = app.add_subcommand(
        "oracle", "reference image: every pixel ray against every tetrahedron (Embree), integral to ~1e-7");
    addSceneOptions(*cmd, options->scene);
    cmd->add_option("-o,--output", options->output, "OUT.exr (float RGBA, premultiplied)")->required();
    cmd->add_option("--threads", options->threads, "worker threads (default: all cores)");
    cmd->add_option("--stats", options->statsPath, "STATS.json with counts and timings");
    cmd->callback([&run, options] { run = [options] { return runOracle(*options); }; });
}

} // namespace tetscan

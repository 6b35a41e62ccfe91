// bench_frame: the render phase of one frame, repeated in one process, as JSON on stdout.
//
// Usage: bench_frame MESH [--size WxH] [--azimuth A] [--elevation E] [--zoom Z] [--frames N] [--threads T]
//                         [--integrator NAME]
//
// Reads and prepares the mesh once (as `tetscan render` does: repairs, face table, render triangles, culling
// by opacity with the default transfer function), then renders the auto-framed view N times (default 9)
// with ScanlineRenderer and prints each frame's set-up and row-loop CPU time (thread CPU time summed over
// the render's threads; row loop = render - set-up) with their medians and minima. Process-level runs
// (tools/bench_render.py) mix in reading and page-fault noise of a shared VM; here the row loop of two builds
// can be compared to a few percent. The image's FNV-1a checksum is printed too, so two builds can be checked
// for the same bits.
#include "core/cpu_timer.h"
#include "mesh/mesh_reader.h"
#include "mesh/validation/mesh_repair.h"
#include "render/frame_setup.h"
#include "render/opacity_culling.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"
#include "scene/scene.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

uint64_t checksum(const tetscan::Image &image) {
    uint64_t h = 0xCBF29CE484222325ull;
    const auto *bytes = reinterpret_cast<const unsigned char *>(image.rgba.data());
    for (size_t i = 0; i < image.rgba.size() * sizeof(float); ++i) {
        h ^= bytes[i];
        h *= 0x100000001B3ull;
    }
    return h;
}

int usage(const char *message) {
    std::fprintf(stderr, "bench_frame: %s\nusage: bench_frame MESH [--size WxH] [--azimuth A] [--elevation E] "
                         "[--zoom Z] [--frames N] [--threads T] [--integrator NAME]\n", message);
    return 2;
}

} // namespace

int main(int argc, char **argv) {
    if (argc < 2) return usage("a mesh is required");
    const std::string meshPath = argv[1];
    int width = 512, height = 512, frames = 9, threads = 1;
    double azimuth = 0, elevation = 0, zoom = 1;
    std::string integratorName = "accurate";
    for (int a = 2; a < argc; ++a) {
        const std::string flag = argv[a];
        if (a + 1 >= argc) return usage(("missing value after " + flag).c_str());
        const char *value = argv[++a];
        if (flag == "--size") {
            if (std::sscanf(value, "%dx%d", &width, &height) != 2 || width < 1 || height < 1)
                return usage("--size must be WxH with positive W and H");
        } else if (flag == "--azimuth") {
            azimuth = std::atof(value);
        } else if (flag == "--elevation") {
            elevation = std::atof(value);
        } else if (flag == "--zoom") {
            zoom = std::atof(value);
        } else if (flag == "--frames") {
            frames = std::atoi(value);
            if (frames < 1) return usage("--frames must be a positive integer");
        } else if (flag == "--threads") {
            threads = std::atoi(value);
            if (threads < 1) return usage("--threads must be a positive integer");
        } else if (flag == "--integrator") {
            integratorName = value;
        } else {
            return usage(("unknown option " + flag).c_str());
        }
    }
    try {
        tetscan::Scene scene;
        scene.mesh = tetscan::readMesh(meshPath);
        tetscan::repairForRendering(scene.mesh);
        scene.scalar = tetscan::bindScalar(scene.mesh, "");
        const tetscan::ViewSpec view =
            tetscan::autoFrameView(scene.mesh.bounds(), azimuth, elevation, zoom, width, height);
        scene.camera.emplace(view, width, height);
        scene.tf.emplace(tetscan::defaultTransferFunction(scene.scalar.lo, scene.scalar.hi,
                                                          tetscan::defaultUnitDistance(scene.mesh)));
        tetscan::FrameSetup frame = tetscan::setUpFrame(scene);
        const std::vector<tetscan::RenderTriangle> triangles =
            tetscan::cullByOpacity(std::move(frame.triangles), frame.ranges, *scene.tf);
        const auto integrator = tetscan::makeIntegrator(integratorName, *scene.tf);
        tetscan::ScanlineOptions options;
        options.threads = threads;
        const tetscan::ScanlineRenderer renderer(*scene.camera, *integrator, scene.scalar.association == tetscan::FieldAssociation::Cell, frame.sceneRadius,
                                                 options);
        std::vector<double> setupCpu, rowCpu, renderCpu, renderWall;
        tetscan::RenderStats stats;
        uint64_t sum = 0;
        for (int f = 0; f < frames; ++f) {
            tetscan::Image image(width, height);
            stats = renderer.render(triangles, {0, 0, width, height}, image);
            setupCpu.push_back(stats.setupCpuSeconds);
            rowCpu.push_back(stats.renderCpuSeconds - stats.setupCpuSeconds);
            renderCpu.push_back(stats.renderCpuSeconds);
            renderWall.push_back(stats.renderSeconds);
            sum = checksum(image);
        }
        auto series = [](const char *name, const std::vector<double> &v) {
            std::printf("  \"%s\": {\"median\": %.6f, \"min\": %.6f, \"frames\": [", name, median(v),
                        *std::min_element(v.begin(), v.end()));
            for (size_t i = 0; i < v.size(); ++i) std::printf("%s%.6f", i ? ", " : "", v[i]);
            std::printf("]},\n");
        };
        std::printf("{\n  \"mesh\": \"%s\", \"size\": [%d, %d], \"view\": {\"azimuth\": %g, \"elevation\": %g, "
                    "\"zoom\": %g},\n  \"integrator\": \"%s\", \"threads\": %d,\n",
                    meshPath.c_str(), width, height, azimuth, elevation, zoom, integratorName.c_str(), threads);
        series("setup_cpu_s", setupCpu);
        series("row_loop_cpu_s", rowCpu);
        series("render_cpu_s", renderCpu);
        series("render_wall_s", renderWall);
        const double row = median(rowCpu);
        std::printf("  \"triangles\": %llu, \"spans\": %llu, \"fragments\": %llu,\n",
                    (unsigned long long)stats.triangles, (unsigned long long)stats.spans,
                    (unsigned long long)stats.fragments);
        std::printf("  \"row_loop_ns_per_fragment\": %.2f,\n", row * 1e9 / double(std::max<uint64_t>(stats.fragments, 1)));
        std::printf("  \"image_fnv1a\": \"%016llx\"\n}\n", (unsigned long long)sum);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_frame: %s\n", e.what());
        return 1;
    }
    return 0;
}

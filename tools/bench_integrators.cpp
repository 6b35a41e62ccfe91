// bench_integrators: ns per segment of each production integrator, as JSON on stdout.
//
// Two workloads: "thin" segments like those of a ray through a fine mesh (one piece of the transfer
// function, depth about 0.01 to 0.1, the common case the renderer's 50 M fragments/s target is about),
// and "mixed" segments (random lengths over three decades, crossing breakpoints, some opaque).
// Each is timed twice: addSegment per segment, and addSegments once per pixel of 100 segments (the block
// path, "block" in the JSON; the renderer's call).
// Usage: bench_integrators [segments] [thin|mixed]   (default 2,000,000 per workload and integrator; both
// workloads, or only the named one, e.g. under a profiler). Also prints the share of each workload that the
// accurate integrator's single-piece fast path takes (outside the timed loops), and the one-minute load
// average before and after the runs (on a shared machine other jobs inflate even thread CPU time).
#include "core/cpu_timer.h"
#include "scene/accurate_integrator.h"
#include "scene/integrator.h"
#include "scene/transfer_function.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

using Segment = tetscan::RaySegment;

// block = false: addSegment for each segment; true: one addSegments call per pixel (no termination).
double nsPerSegment(const tetscan::SegmentIntegrator &integ, const std::vector<Segment> &segs, bool block,
                    double *checksum) {
    // Pixels of 100 segments each, as along a ray; best of 5 runs against scheduler noise.
    double best = 1e300;
    for (int run = 0; run < 5; ++run) {
        double sum = 0;
        const double t0 = tetscan::threadCpuSeconds();
        for (size_t i = 0; i < segs.size(); i += 100) {
            tetscan::Rgba acc;
            const size_t end = std::min(segs.size(), i + 100);
            if (block) {
                integ.addSegments(segs.data() + i, end - i, acc, 0.0);
            } else {
                for (size_t j = i; j < end; ++j) integ.addSegment(segs[j].sFront, segs[j].sBack, segs[j].length, acc);
            }
            sum += acc.r + acc.a;
        }
        best = std::min(best, (tetscan::threadCpuSeconds() - t0) * 1e9 / double(segs.size()));
        *checksum = sum;
    }
    return best;
}

// Share of a workload's segments the accurate integrator takes through its single-piece fast path
// (docs/integrators.md): how representative the fast-path timing is of the workload.
double fastPathShare(const tetscan::TransferFunction &tf, const std::vector<Segment> &segs) {
    const tetscan::AccurateIntegrator accurate(tf);
    size_t fast = 0;
    for (const Segment &s : segs) {
        tetscan::AccurateIntegrator::Work work;
        tetscan::Rgba out;
        accurate.segmentColor(s.sFront, s.sBack, s.length, out, &work);
        fast += work.fastPath ? 1 : 0;
    }
    return segs.empty() ? 0.0 : double(fast) / double(segs.size());
}

// The one-minute load average from /proc/loadavg, or -1 where there is none.
double loadAverage() {
    double load = -1;
    if (FILE *f = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(f, "%lf", &load) != 1) load = -1;
        std::fclose(f);
    }
    return load;
}

} // namespace

int main(int argc, char **argv) {
    const size_t count = argc > 1 ? size_t(std::strtoull(argv[1], nullptr, 10)) : 2000000;
    if (count == 0) {
        std::fprintf(stderr, "usage: bench_integrators [SEGMENTS > 0] [INTEGRATOR]\n");
        return 2;
    }
    const std::string only = argc > 2 ? argv[2] : "";
    if (!only.empty() && only != "thin" && only != "mixed") {
        std::fprintf(stderr, "bench_integrators: unknown workload \"%s\" (known: thin, mixed)\n", only.c_str());
        return 2;
    }
    // The default map of a field on [0, 1] with unit distance 1 (Cool to Warm, linear opacity ramp).
    const tetscan::TransferFunction tf = tetscan::defaultTransferFunction(0.0, 1.0, 1.0);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Segment> thin(count), mixed(count);
    for (Segment &s : thin) {
        // Stay within one half of the Cool-to-Warm map (breakpoint at 0.5): one piece.
        const double base = u(rng) < 0.5 ? 0.02 + 0.45 * u(rng) : 0.52 + 0.45 * u(rng);
        s = {base, base + 0.02 * (u(rng) - 0.5), 0.02 + 0.1 * u(rng)};
        s.sBack = std::clamp(s.sBack, base < 0.5 ? 0.01 : 0.51, base < 0.5 ? 0.49 : 0.99);
    }
    for (Segment &s : mixed) s = {u(rng) * 1.2 - 0.1, u(rng) * 1.2 - 0.1, std::pow(10.0, -3 + 3 * u(rng))};

    const double loadBefore = loadAverage();
    std::printf("{\"segments_per_workload\": %zu, \"results\": [", count);
    bool first = true;
    for (const std::string &name : tetscan::integratorNames()) {
        auto integ = tetscan::makeIntegrator(name, tf);
        double checkThin = 0, checkMixed = 0, checkThinBlock = 0, checkMixedBlock = 0;
        // A skipped workload reports 0 ns.
        const double thinNs = only != "mixed" ? nsPerSegment(*integ, thin, false, &checkThin) : 0;
        const double mixedNs = only != "thin" ? nsPerSegment(*integ, mixed, false, &checkMixed) : 0;
        const double thinBlockNs = only != "mixed" ? nsPerSegment(*integ, thin, true, &checkThinBlock) : 0;
        const double mixedBlockNs = only != "thin" ? nsPerSegment(*integ, mixed, true, &checkMixedBlock) : 0;
        std::printf("%s\n  {\"integrator\": \"%s\", \"thin_ns_per_segment\": %.2f, \"mixed_ns_per_segment\": %.2f, "
                    "\"thin_block_ns_per_segment\": %.2f, \"mixed_block_ns_per_segment\": %.2f, "
                    "\"checksum\": %.6g, \"block_checksum\": %.6g}",
                    first ? "" : ",", name.c_str(), thinNs, mixedNs, thinBlockNs, mixedBlockNs, checkThin + checkMixed,
                    checkThinBlock + checkMixedBlock);
        first = false;
    }
    std::printf("\n], \"accurate_fast_path_share\": {\"thin\": %.4f, \"mixed\": %.4f}, "
                "\"load_average\": {\"before\": %.2f, \"after\": %.2f}}\n",
                only != "mixed" ? fastPathShare(tf, thin) : 0.0, only != "thin" ? fastPathShare(tf, mixed) : 0.0,
                loadBefore, loadAverage());
    return 0;
}

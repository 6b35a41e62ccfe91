// The image-space parallel renderer (paper section 3): the four steps over a Communicator.
//
//  1. Distribute: rank 0 holds every face after reading; it sends a distinct contiguous NT/P of them to
//     each rank and keeps only its own (no rank needs the whole mesh afterwards). The frame description
//     (camera, transfer function, field association, scene radius, integrator, coefficients) is broadcast.
//  2. Estimate and partition: each rank bins the screen bounding boxes of its faces into work histograms
//     (workload.h), a global sum makes them global, and the image is partitioned. Horizontal: P bands
//     (horizontalPartition). Recursive: ceil(log2 P) levels; at each level the current region's histograms
//     are summed within the group of ranks sharing it, the region is split (splitRegion, floor(P/2) :
//     ceil(P/2) ranks) and the group splits in two (MPI_Comm_split).
//  3. Exchange: every face goes to each rank whose region its box meets (triangle_routing.h). Horizontal:
//     one direct all-to-all. Recursive: store-and-forward, one pairwise trade per level.
//  4. Render: each rank renders its region with ScanlineRenderer, without further communication; rank 0
//     assembles the image from the ranks' tiles.
// Any failure on a rank is agreed (Communicator::agreeOnFailure): every rank throws the same Error.
#pragma once

#include "core/image.h"
#include "parallel/communicator.h"
#include "parallel/workload.h"
#include "render/render_triangle.h"
#include "render/scanline_renderer.h"
#include "scene/camera.h"
#include "scene/transfer_function.h"

#include <array>
#include <string>
#include <vector>

namespace tetscan {

enum class Scheme { Horizontal, Recursive };
// "horizontal" or "recursive"; throws UsageError otherwise.
Scheme parseScheme(const std::string &name);
const char *schemeName(Scheme s);

// What every rank needs besides its faces (step 1's broadcast).
struct FrameDescription {
    ViewSpec view;
    int width = 0, height = 0;
    std::vector<ColorPoint> colors;
    std::vector<OpacityPoint> opacities;
    double unitDistance = 1;
    bool cellData = false;
    double sceneRadius = 1; // the same on every rank: it decides which crossings exist
    std::string integrator;
    Scheme scheme = Scheme::Horizontal;
    WorkCoefficients coefficients;
    double terminationTransmittance = ScanlineOptions::kDefaultTerminationTransmittance;
    // Threads per rank; 0: the node's hardware threads shared out among the ranks on the node.
    int threads = 0;
};
// The threads of a rank: `requested` if positive (FrameDescription::threads), else the node's hardware threads
// divided among its `ranksOnNode` ranks, at least 1.
int threadsPerRank(int requested, int ranksOnNode);

std::vector<char> packFrame(const FrameDescription &frame);
// Throws Error if the bytes are not a packed frame.
FrameDescription unpackFrame(const std::vector<char> &bytes);

// Seconds of each phase on one rank (for the recursive scheme, summed over the levels).
struct PhaseSeconds {
    double distribute = 0, estimate = 0, partition = 0, exchange = 0, render = 0, gather = 0;
};

// One rank's share (SPEC section 6, "per_rank"). Trivially copyable: gathered as bytes.
struct RankReport {
    int rank = 0;
    Region region;
    RenderStats render;
    std::array<double, 3> estimatedCounts{0, 0, 0}; // NT, NS, NP of the region, bounding-box estimate
    double estimatedWork = 0;                       // a NT + b NS + c NP (seconds, with calibrated a, b, c)
    uint64_t trianglesDistributed = 0;              // faces held after step 1
    uint64_t trianglesReceived = 0;                 // faces held for rendering after step 3
    uint64_t bytesSent = 0;                         // steps 1 and 3, to other ranks
    PhaseSeconds phases;
    PhaseSeconds phasesCpu; // thread CPU seconds of the same phases (waits inside MPI may count)
};

struct ParallelResult {
    Image image;                   // rank 0: the whole frame; other ranks: empty
    std::vector<RankReport> ranks; // rank 0: every rank's report, by rank; other ranks: empty
};

// Renders one frame on all ranks of `comm`. `frame` and `triangles` are read on rank 0 only (the others
// pass anything); `triangles` is consumed. `showProgress` draws rank 0's render progress. Collective.
ParallelResult renderParallel(const Communicator &comm, FrameDescription frame, std::vector<RenderTriangle> triangles,
                              bool showProgress);

} // namespace tetscan

// ScanlineRenderer: the paper's Scanline Z-buffer ray caster (section 2, Fig. 1) for one image region.
//
// Every face enters the y-bucket of its first scanline; an active triangle list is updated from scanline
// to scanline (inter-scanline coherence); each active triangle yields an x-span on the scanline, and the
// spans are bucket-sorted by their left end; walking the pixels of the scanline, each pixel's z-list of
// crossings is kept sorted incrementally from the previous pixel's order (intra-scanline coherence: spans
// are inserted when they start and deleted when they end, and an insertion sort restores the order, which
// costs O(n) when the order barely changes). Between two successive crossings the ray is inside the tet
// entered at the first one, or outside; each inside segment is integrated and composited front to back.
//
// Per-pixel values are computed from fixed origins and ties are broken by (depth, face id), so a pixel's
// result does not depend on the region being rendered (SPEC section 5).
#pragma once

#include "core/image.h"
#include "render/render_triangle.h"
#include "render/screen_triangle.h"
#include "scene/camera.h"
#include "scene/integrator.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace tetscan {

// A half-open pixel rectangle [x0, x1) x [y0, y1) (SPEC section 6).
struct Region {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    long long pixelCount() const { return empty() ? 0 : (long long)(x1 - x0) * (y1 - y0); }
};

// How much work a frame may skip, and how many threads render it (docs/renderer.md, "Skipping work").
struct ScanlineOptions {
    // Early ray termination: a pixel stops integrating once its transmittance 1 - A is below this. What
    // is skipped can add at most the transmittance to any channel (colours and opacities of the rest are in
    // [0, 1] and are weighted by it), so this is the worst-case error per channel. 1e-5 keeps that ten
    // times below the 1e-4 the accurate integrator promises; 0 integrates every segment.
    double terminationTransmittance = kDefaultTerminationTransmittance;
    // Threads rendering the region (strips of rows, each pixel computed alone: the bits do not depend on it).
    int threads = 1;
    static constexpr double kDefaultTerminationTransmittance = 1e-5;
};

struct RenderStats {
    uint64_t triangles = 0;    // screen triangles that entered a y-bucket of the region
    uint64_t spans = 0;        // non-empty x-spans
    uint64_t pixels = 0;       // pixels with at least one crossing
    uint64_t fragments = 0;    // pixel crossings (sum of span lengths)
    uint64_t brokenChains = 0; // crossings that did not continue the tet chain (lost or doubled): must be 0
    uint64_t misordered = 0;   // pixels whose crossings are all there but out of tet-chain order: must be 0
    uint64_t terminated = 0;   // pixels that stopped early (ScanlineOptions::terminationTransmittance)
    uint64_t segmentsSkipped = 0; // inside segments not integrated because of early termination
    int threads = 1;
    double renderSeconds = 0;  // wall time
    double renderCpuSeconds = 0; // CPU time, summed over the threads
    // Of which the y-bucketing, and the bounds (projection, candidate pixels) unless the caller gave them
    // (thread CPU time); the rest of a face's set-up (edge functions, linear forms) is done when it becomes
    // active, in the row loop.
    double setupCpuSeconds = 0;
};

// The ScreenBounds of triangles[i] of a render call, computed by the caller with a TriangleSetup of the same
// camera and scene radius (a work estimate needs them before rendering); every triangle passed must be one
// that TriangleSetup::bounds accepted. Empty: the renderer computes them.
using KnownBounds = std::function<ScreenBounds(size_t)>;

class ScanlineRenderer {
  public:
    // `cellData`: the scalar is per tetrahedron (constant inside), else per vertex (linear inside).
    // `sceneRadius` (half the mesh's bounding-box diagonal) places the near plane; every rank must pass the
    // same value, since it decides which crossings exist.
    ScanlineRenderer(const Camera &camera, const SegmentIntegrator &integrator, bool cellData, double sceneRadius,
                     ScanlineOptions options = {});

    // Renders the pixels of `region` into `image` (which has the camera's full size); pixels outside the
    // region are untouched. `triangles` may hold any subset of the faces that includes every face covering
    // a pixel centre of the region. `showProgress` draws a progress bar on a terminal.
    RenderStats render(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                       bool showProgress = false, const KnownBounds &known = {}) const;
    // The same into a tile holding only the region's pixels (the MPI renderer's ranks need no full-size
    // image): `tile` is (x1 - x0) x (y1 - y0) and frame pixel (i, j) is tile pixel (i - x0, j - y0).
    // `region` must lie inside the image.
    RenderStats renderTile(const std::vector<RenderTriangle> &triangles, Region region, Image &tile,
                           bool showProgress = false, const KnownBounds &known = {}) const;

  private:
    // Renders `region`; frame pixel (i, j) goes to image pixel (i - originX, j - originY).
    RenderStats renderInto(const std::vector<RenderTriangle> &triangles, Region region, Image &image, int originX,
                           int originY, bool showProgress, const KnownBounds &known) const;
    struct PendingTriangle;
    struct Buckets;
    struct Strip;
    struct StripPool;
    struct RowScratch;
    // Renders the rows of one strip, starting from the active list of its first row.
    void renderStrip(const Buckets &buckets, Strip &strip, RowScratch &scratch, Image &image, int originX,
                     int originY) const;
    const Camera &camera_;
    const SegmentIntegrator &integrator_;
    bool cellData_;
    TriangleSetup setup_;
    ScanlineOptions options_;
};

} // namespace tetscan

#include "render/scanline_renderer.h"

#include "core/check.h"
#include "core/cpu_timer.h"
#include "core/huge_page_allocator.h"
#include "core/progress.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <cstdio>
#include <cstdlib>

namespace tetscan {

namespace {

// A span of one screen triangle on the current scanline, with its linear forms evaluated at the row's v
// (what remains is linear in u): value = row + perU * u.
struct Span {
    // Edge functions of the projected triangle on this row: w_k(px) = edgeRow[k] + edgePerX[k] * (px - edgeX[k]).
    double edgeRow[3], edgePerX[3], edgeX[3];
    double tWeight[3], sWeight[3], norm[3];
    double fromRow, fromPerU; // ds/dt in the tet the ray comes from: fromRow + fromPerU * u
    double cellFrom, cellTo;
    int32_t fromTet, toTet;
    uint32_t faceId;
    bool boundary;   // one side is outside the mesh
    int first, last; // covered columns [first, last]
};

// One crossing of the current pixel's z-list.
struct Crossing {
    double t;   // ray parameter (world distance / |D|)
    double s;   // scalar at the crossing
    uint32_t faceId;
    uint32_t span;
};

inline bool crossingBefore(const Crossing &a, const Crossing &b) {
    return a.t < b.t || (a.t == b.t && a.faceId < b.faceId);
}

// A 64-bit hash of a tet id (0 for the outside), for the order-independent chain check.
inline uint64_t tetHash(int32_t tet) {
    if (tet == kOutside) return 0;
    uint64_t h = uint64_t(uint32_t(tet)) + 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
    return h ^ (h >> 31);
}

// Crossings closer than this in t (relative) are treated as simultaneous: far above the rounding error of
// an interpolated depth (a few ulps) and far below any segment that can change a pixel (docs/design.md).
constexpr double kTieTolerance = 1e-9;

// Among crossings at (nearly) the same depth, puts first the one that continues the tet chain: exact ties
// (a ray through a shared edge or vertex) are then walked in the order a slightly shifted ray would see.
// Only reorders inside tie groups; a consistent sorted list is left unchanged.
void repairTies(std::vector<Crossing> &z, const std::vector<Span> &spans) {
    const size_t m = z.size();
    size_t k = 0;
    while (k < m) {
        size_t end = k + 1;
        const double limit = z[k].t + kTieTolerance * (z[k].t + 1.0);
        while (end < m && z[end].t <= limit) ++end;
        if (end - k > 1) {
            // Start of the group: continues from the tet before it, or is entered by no other group member.
            int32_t cur = k > 0 ? spans[z[k - 1].span].toTet : kOutside;
            bool known = k > 0;
            for (size_t a = k; a < end; ++a) {
                size_t pick = end;
                for (size_t b = a; b < end && pick == end; ++b) {
                    const int32_t from = spans[z[b].span].fromTet;
                    if (known) {
                        if (from == cur) pick = b;
                        continue;
                    }
                    bool entered = false;
                    for (size_t c = k; c < end && !entered; ++c) entered = c != b && spans[z[c].span].toTet == from;
                    if (!entered) pick = b;
                }
                if (pick == end) break; // no continuation: leave the rest of the group sorted
                std::rotate(z.begin() + long(a), z.begin() + long(pick), z.begin() + long(pick) + 1);
                cur = spans[z[a].span].toTet;
                known = true;
            }
        }
        k = end;
    }
}

} // namespace

ScanlineRenderer::ScanlineRenderer(const Camera &camera, const SegmentIntegrator &integrator, bool cellData,
                                   double sceneRadius)
    : camera_(camera), integrator_(integrator), cellData_(cellData), setup_(camera, sceneRadius) {}

RenderStats ScanlineRenderer::render(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                                     bool showProgress) const {
    return renderInto(triangles, region, image, 0, 0, showProgress);
}

RenderStats ScanlineRenderer::renderTile(const std::vector<RenderTriangle> &triangles, Region region, Image &tile,
                                         bool showProgress) const {
    TETSCAN_CHECK(region.x0 >= 0 && region.y0 >= 0 && region.x1 <= camera_.width() && region.y1 <= camera_.height());
    TETSCAN_CHECK(region.empty() || (tile.width == region.x1 - region.x0 && tile.height == region.y1 - region.y0));
    return renderInto(triangles, region, tile, region.x0, region.y0, showProgress);
}

RenderStats ScanlineRenderer::renderInto(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                                         int originX, int originY, bool showProgress) const {
    RenderStats stats;
    const double wall0 = wallSeconds(), cpu0 = threadCpuSeconds();
    region.x0 = std::max(region.x0, 0);
    region.y0 = std::max(region.y0, 0);
    region.x1 = std::min(region.x1, camera_.width());
    region.y1 = std::min(region.y1, camera_.height());
    if (region.empty()) return stats;
    const int width = camera_.width(), height = camera_.height();
    const int rows = region.y1 - region.y0, cols = region.x1 - region.x0;

    // Projection and y-buckets: each screen triangle goes to the bucket of its first scanline in the region.
    std::vector<ScreenTriangle, HugePageAllocator<ScreenTriangle>> screen;
    screen.reserve(triangles.size());
    std::vector<uint32_t> bucketStart(size_t(rows) + 1, 0);
    {
        ScreenTriangle st[2];
        for (const RenderTriangle &tri : triangles) {
            const int n = setup_.setup(tri, st);
            for (int k = 0; k < n; ++k) {
                if (st[k].rowEnd <= region.y0 || st[k].rowBegin >= region.y1) continue;
                screen.push_back(st[k]);
            }
        }
        for (const ScreenTriangle &st2 : screen) ++bucketStart[size_t(std::max(st2.rowBegin, region.y0) - region.y0)];
    }
    stats.triangles = screen.size();
    stats.setupCpuSeconds = threadCpuSeconds() - cpu0;
    // Counting sort of the triangles by first row (stable: keeps input order within a bucket).
    std::vector<uint32_t> byRow(screen.size());
    {
        uint32_t sum = 0;
        for (auto &b : bucketStart) {
            uint32_t c = b;
            b = sum;
            sum += c;
        }
        std::vector<uint32_t> fill(bucketStart.begin(), bucketStart.end() - 1);
        for (uint32_t i = 0; i < screen.size(); ++i)
            byRow[fill[size_t(std::max(screen[i].rowBegin, region.y0) - region.y0)]++] = i;
    }

    Progress progress("render", uint64_t(rows), showProgress);
    std::vector<uint32_t> active;
    std::vector<Span> spans;
    std::vector<uint32_t> spanOrder;            // spans bucket-sorted by left end
    std::vector<uint32_t> xBucket(size_t(cols) + 1);
    std::vector<Crossing> zlist;
    const double orthographic = camera_.orthographic();

    for (int j = region.y0; j < region.y1; ++j) {
        // Inter-scanline coherence: add the triangles whose first row this is, drop those that ended.
        const size_t r = size_t(j - region.y0);
        for (uint32_t k = bucketStart[r]; k < bucketStart[r + 1]; ++k) active.push_back(byRow[k]);
        size_t keep = 0;
        for (uint32_t id : active)
            if (screen[id].rowEnd > j) active[keep++] = id;
        active.resize(keep);
        progress.advance();
        if (active.empty()) continue;

        // x-spans of the active triangles on this scanline.
        const double v = 1.0 - (2.0 * j + 1.0) / height;
        spans.clear();
        for (uint32_t id : active) {
            const ScreenTriangle &st = screen[id];
            int first, last;
            if (!st.rowSpan(j, region.x0, region.x1, first, last)) continue;
            Span sp;
            const double py = j + 0.5;
            for (int k = 0; k < 3; ++k) {
                // Edge from vertex a to vertex b, opposite vertex k: orient2d(a, b, p) as a function of p.
                const int a = (k + 1) % 3, b = (k + 2) % 3;
                sp.edgeRow[k] = (st.x[b] - st.x[a]) * (py - st.y[a]);
                sp.edgePerX[k] = -(st.y[b] - st.y[a]);
                sp.edgeX[k] = st.x[a];
                sp.tWeight[k] = st.tWeight[k];
                sp.sWeight[k] = st.sWeight[k];
                sp.norm[k] = st.norm[k];
            }
            sp.fromRow = st.fromSlope.c + st.fromSlope.cv * v;
            sp.fromPerU = st.fromSlope.cu;
            sp.cellFrom = st.cellFrom;
            sp.cellTo = st.cellTo;
            sp.fromTet = st.fromTet;
            sp.toTet = st.toTet;
            sp.faceId = st.faceId;
            sp.boundary = st.fromTet == kOutside || st.toTet == kOutside;
            sp.first = first;
            sp.last = last;
            spans.push_back(sp);
            stats.fragments += uint64_t(last - first + 1);
        }
        stats.spans += spans.size();
        if (spans.empty()) continue;

        // x-bucket sort of the spans by their left end.
        std::fill(xBucket.begin(), xBucket.end(), 0u);
        for (const Span &sp : spans) ++xBucket[size_t(sp.first - region.x0)];
        {
            uint32_t sum = 0;
            for (auto &b : xBucket) {
                uint32_t c = b;
                b = sum;
                sum += c;
            }
        }
        spanOrder.resize(spans.size());
        {
            std::vector<uint32_t> fill(xBucket.begin(), xBucket.end() - 1);
            for (uint32_t k = 0; k < spans.size(); ++k) spanOrder[fill[size_t(spans[k].first - region.x0)]++] = k;
        }

        zlist.clear();
        size_t nextSpan = 0;
        float *row = image.pixel(0, j - originY);
        for (int i = region.x0; i < region.x1; ++i) {
            // Empty pixels cost nothing: jump to the next span's start.
            if (zlist.empty()) {
                if (nextSpan == spanOrder.size()) break;
                i = std::max(i, spans[spanOrder[nextSpan]].first);
            }
            // Intra-scanline coherence: delete the spans that ended, insert those that start here,
            // recompute each crossing from fixed origins, then restore the order by insertion sort.
            const double u = (2.0 * i + 1.0) / width - 1.0;
            size_t n = 0;
            for (size_t k = 0; k < zlist.size(); ++k)
                if (spans[zlist[k].span].last >= i) zlist[n++] = zlist[k];
            zlist.resize(n);
            while (nextSpan < spanOrder.size() && spans[spanOrder[nextSpan]].first == i) {
                const uint32_t id = spanOrder[nextSpan++];
                zlist.push_back({0.0, 0.0, spans[id].faceId, id});
            }
            const double px = i + 0.5;
            for (Crossing &c : zlist) {
                const Span &sp = spans[c.span];
                double w[3];
                for (int k = 0; k < 3; ++k) w[k] = sp.edgeRow[k] + sp.edgePerX[k] * (px - sp.edgeX[k]);
                const double inv = 1.0 / (w[0] * sp.norm[0] + w[1] * sp.norm[1] + w[2] * sp.norm[2]);
                const double t = (w[0] * sp.tWeight[0] + w[1] * sp.tWeight[1] + w[2] * sp.tWeight[2]) * inv;
                c.t = t > 0 ? t : 0.0; // crossings at the eye (or rounding below it) start the ray
                c.s = (w[0] * sp.sWeight[0] + w[1] * sp.sWeight[1] + w[2] * sp.sWeight[2]) * inv;
            }
            for (size_t a = 1; a < zlist.size(); ++a) {
                Crossing c = zlist[a];
                size_t b = a;
                while (b > 0 && crossingBefore(c, zlist[b - 1])) {
                    zlist[b] = zlist[b - 1];
                    --b;
                }
                zlist[b] = c;
            }
            if (zlist.empty()) continue;
            ++stats.pixels;

            // Walk the crossings front to back, after tie repairs (done in place: the next pixel's insertion
            // sort restores the (t, face id) order, so what it starts from cannot change its result).
            std::vector<Crossing> &scratch = zlist;
            const size_t m = scratch.size();
            repairTies(scratch, spans);
            double dirLength = 1.0;
            if (!orthographic) {
                const double du = u * camera_.halfWidth(), dv = v * camera_.halfHeight();
                dirLength = std::sqrt(1.0 + du * du + dv * dv);
            }
            // Inside or outside is decided by the parity of boundary crossings, which the watertight
            // coverage rule counts exactly: the eye is inside iff the ray crosses the boundary an odd number
            // of times. The tet chain (from -> to) serves cell values and the consistency check.
            size_t boundaryCrossings = 0;
            uint64_t chainSum = 0;
            for (size_t k = 0; k < m; ++k) {
                const Span &sp = spans[scratch[k].span];
                boundaryCrossings += sp.boundary ? 1 : 0;
                chainSum += tetHash(sp.toTet) - tetHash(sp.fromTet);
            }
            bool inside = (boundaryCrossings & 1) != 0;
            const Span &first = spans[scratch[0].span];
            // A consistent crossing set telescopes: sum of h(to) - h(from) = h(last) - h(start) = -h(start).
            if (chainSum + tetHash(inside ? first.fromTet : kOutside) != 0) ++stats.brokenChains;
            Rgba acc;
            if (inside) {
                // The eye is inside a tetrahedron: the ray starts there (SPEC section 3).
                const double t0 = scratch[0].t;
                const double s0 = cellData_ ? first.cellFrom : scratch[0].s - t0 * (first.fromRow + first.fromPerU * u);
                const double s1 = cellData_ ? first.cellFrom : scratch[0].s;
                integrator_.addSegment(s0, s1, t0 * dirLength, acc);
            }
            for (size_t k = 0; k + 1 < m; ++k) {
                const Span &sp = spans[scratch[k].span];
                if (sp.boundary) inside = !inside;
                if (!inside) continue; // a gap in a non-convex mesh contributes nothing
                const double len = std::max(scratch[k + 1].t - scratch[k].t, 0.0) * dirLength;
                if (cellData_)
                    integrator_.addSegment(sp.cellTo, sp.cellTo, len, acc);
                else
                    integrator_.addSegment(scratch[k].s, scratch[k + 1].s, len, acc);
            }
            float *out = row + size_t(i - originX) * 4;
            out[0] = float(acc.r);
            out[1] = float(acc.g);
            out[2] = float(acc.b);
            out[3] = float(acc.a);
        }
    }
    progress.finish();
    stats.renderSeconds = wallSeconds() - wall0;
    stats.renderCpuSeconds = threadCpuSeconds() - cpu0;
    return stats;
}

} // namespace tetscan

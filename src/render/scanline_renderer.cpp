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
#include <atomic>
#include <thread>

namespace tetscan {

namespace {

// A span of one screen triangle on the current scanline, with its linear forms evaluated at the row's v
// (what remains is linear in u).
struct Span {
    // Edge functions of the triangle on this row (ScreenTriangle::edge): w_k(px) = edgeRow[k] + edgePerX[k] * px,
    // the unnormalised barycentric weight of vertex k, evaluated from the same fixed origin for every pixel;
    // clamped at 0, they make the crossing's depth a convex combination of the vertex depths, even for a
    // face seen nearly edge-on.
    double edgeRow[3], edgePerX[3], depth[3];
    // The weights' rounding bound on this row: boundRow + boundPerX * px (the three edges' bounds summed).
    double boundRow, boundPerX;
    const ScreenTriangle *triangle; // for the exact plane depth of an ill-conditioned crossing
    double fromRow, fromPerU; // ds/dt in the tet the ray comes from: fromRow + fromPerU * u
    // The face's field along the ray (ScreenTriangle): s = sB + sBu u + t (sT + sTu u).
    double sB, sBu, sT, sTu;
    double cellFrom, cellTo;
    uint64_t chainStep;       // tetHash(toTet) - tetHash(fromTet), for the chain check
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

// How many active triangles ahead of the one being spanned are prefetched: enough to cover a memory
// latency (~100 ns) with the ~20 ns one triangle takes, few enough that the lines are still in L1.
constexpr size_t kPrefetchAhead = 6;

inline void prefetch(const ScreenTriangle &st) {
    const char *p = reinterpret_cast<const char *>(&st);
    for (size_t offset = 0; offset < sizeof(ScreenTriangle); offset += 64) __builtin_prefetch(p + offset);
}

// Runs fn(w) for w = 0 .. threads - 1, w = 0 on the calling thread, and returns the CPU time of the others.
template <class F>
double runOnThreads(int threads, F &&fn) {
    std::vector<double> cpu(size_t(threads), 0.0);
    auto worker = [&](int w) {
        const double c0 = threadCpuSeconds();
        fn(w);
        cpu[size_t(w)] = threadCpuSeconds() - c0;
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(worker, w);
    worker(0);
    for (std::thread &t : pool) t.join();
    double others = 0;
    for (int w = 1; w < threads; ++w) others += cpu[size_t(w)];
    return others;
}

// Below this many faces per thread the set-up runs on one thread (starting threads costs more).
constexpr size_t kSetupFacesPerThread = 4096;

// Barycentric coordinates from weights in double are trusted while their rounding (the weights' bound over
// their sum) stays below 1e-9: that moves a crossing by at most 1e-9 of its face's depth range, the relative
// tie tolerance below. Ordinary faces sit near 1e-15; only faces whose plane nearly contains the ray exceed it.
constexpr double kWeightConditioning = 1e-9;

// More crossings than this starting at one pixel are sorted and merged rather than inserted one by one:
// insertion costs O(n) each, a sort and merge O(q log q + n); below a few dozen insertion is faster.
constexpr size_t kMergeAbove = 32;

// Crossings closer than this in t (relative) are treated as simultaneous: far above the rounding error of
// an interpolated depth (a few ulps) and far below any segment that can change a pixel (docs/design.md).
constexpr double kTieTolerance = 1e-9;

// Among crossings at (nearly) the same depth, puts first the one that continues the tet chain: exact ties
// (a ray through a shared edge or vertex) are then walked in the order a slightly shifted ray would see.
// Only reorders inside tie groups; a consistent sorted list is left unchanged.
void repairTies(Crossing *z, size_t m, const std::vector<Span> &spans) {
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
                std::rotate(z + a, z + pick, z + pick + 1);
                cur = spans[z[a].span].toTet;
                known = true;
            }
        }
        k = end;
    }
}

} // namespace

ScanlineRenderer::ScanlineRenderer(const Camera &camera, const SegmentIntegrator &integrator, bool cellData,
                                   double sceneRadius, ScanlineOptions options)
    : camera_(camera), integrator_(integrator), cellData_(cellData), setup_(camera, sceneRadius), options_(options) {
    TETSCAN_CHECK(options_.threads >= 1);
    TETSCAN_CHECK(options_.terminationTransmittance >= 0 && options_.terminationTransmittance < 1);
}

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

// The set-up triangles of a region, each in the y-bucket of its first row (counting sort, stable). They
// are stored in parts, one per set-up thread (contiguous ranges of the faces, in face order), and the
// buckets and active lists point into them.
struct ScanlineRenderer::Buckets {
    Region region;
    std::vector<std::vector<ScreenTriangle, HugePageAllocator<ScreenTriangle>>> parts;
    std::vector<uint32_t> bucketStart; // triangles first active on row y0 + r: byRow[bucketStart[r] .. [r + 1])
    std::vector<const ScreenTriangle *> byRow;
    Progress *progress = nullptr;
};

// A strip of rows [y0, y1) rendered by one task, with the active list of its first row.
struct ScanlineRenderer::Strip {
    int y0 = 0, y1 = 0;
    std::vector<const ScreenTriangle *> active;
    RenderStats stats;
};

RenderStats ScanlineRenderer::renderInto(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                                         int originX, int originY, bool showProgress) const {
    RenderStats stats;
    stats.threads = options_.threads;
    const double wall0 = wallSeconds(), cpu0 = threadCpuSeconds();
    region.x0 = std::max(region.x0, 0);
    region.y0 = std::max(region.y0, 0);
    region.x1 = std::min(region.x1, camera_.width());
    region.y1 = std::min(region.y1, camera_.height());
    if (region.empty()) return stats;
    const int rows = region.y1 - region.y0;

    // Set-up, view culling and y-buckets: a screen triangle enters the bucket of its first row in the
    // region if its candidate rows and columns meet the region.
    Buckets b;
    b.region = region;
    b.bucketStart.assign(size_t(rows) + 1, 0);
    const int threads = options_.threads;
    const int setupThreads = int(std::min<size_t>(size_t(threads), std::max<size_t>(triangles.size() / kSetupFacesPerThread, 1)));
    b.parts.resize(size_t(setupThreads));
    const double setupWorkerCpu = runOnThreads(setupThreads, [&](int w) {
        const size_t begin = triangles.size() * size_t(w) / size_t(setupThreads);
        const size_t end = triangles.size() * size_t(w + 1) / size_t(setupThreads);
        auto &part = b.parts[size_t(w)];
        part.reserve(end - begin);
        ScreenTriangle st;
        for (size_t i = begin; i < end; ++i) {
            if (!setup_.setup(triangles[i], st)) continue;
            if (st.rowEnd <= region.y0 || st.rowBegin >= region.y1) continue;
            if (st.colEnd <= region.x0 || st.colBegin >= region.x1) continue;
            part.push_back(st);
        }
    });
    auto bucketOf = [&](const ScreenTriangle &st) { return size_t(std::max(st.rowBegin, region.y0) - region.y0); };
    for (const auto &part : b.parts) {
        for (const ScreenTriangle &st : part) ++b.bucketStart[bucketOf(st)];
        stats.triangles += part.size();
    }
    {
        uint32_t sum = 0;
        for (auto &c : b.bucketStart) {
            const uint32_t count = c;
            c = sum;
            sum += count;
        }
        b.byRow.resize(stats.triangles);
        std::vector<uint32_t> fill(b.bucketStart.begin(), b.bucketStart.end() - 1);
        for (const auto &part : b.parts)
            for (const ScreenTriangle &st : part) b.byRow[fill[bucketOf(st)]++] = &st;
    }
    stats.setupCpuSeconds = threadCpuSeconds() - cpu0 + setupWorkerCpu;

    // Strips of rows, several per thread so that uneven rows even out. Each strip starts from the active
    // list of its first row, taken from one sweep of the inter-scanline update (cheap: no spans).
    const int stripCount = threads == 1 ? 1 : std::min(rows, threads * 16);
    std::vector<Strip> strips(static_cast<size_t>(stripCount));
    {
        std::vector<const ScreenTriangle *> active;
        int row = region.y0;
        for (int k = 0; k < stripCount; ++k) {
            Strip &s = strips[size_t(k)];
            s.y0 = region.y0 + int(int64_t(rows) * k / stripCount);
            s.y1 = region.y0 + int(int64_t(rows) * (k + 1) / stripCount);
            for (; row < s.y0; ++row) {
                const size_t r = size_t(row - region.y0);
                for (uint32_t i = b.bucketStart[r]; i < b.bucketStart[r + 1]; ++i) active.push_back(b.byRow[i]);
                size_t keep = 0;
                for (const ScreenTriangle *st : active)
                    if (st->rowEnd > row + 1) active[keep++] = st;
                active.resize(keep);
            }
            s.active = active;
        }
    }

    Progress progress("render", uint64_t(rows), showProgress);
    b.progress = &progress;
    // Strips are taken in turn from a shared counter; which thread renders which strip cannot change a
    // pixel (each is computed from fixed origins), so the image is the same bits for any thread count.
    std::atomic<size_t> next{0};
    const double workerCpu = setupWorkerCpu + runOnThreads(threads, [&](int) {
        for (size_t k; (k = next.fetch_add(1)) < strips.size();) renderStrip(b, strips[k], image, originX, originY);
    });
    progress.finish();
    for (const Strip &s : strips) {
        stats.spans += s.stats.spans;
        stats.pixels += s.stats.pixels;
        stats.fragments += s.stats.fragments;
        stats.brokenChains += s.stats.brokenChains;
        stats.misordered += s.stats.misordered;
        stats.terminated += s.stats.terminated;
        stats.segmentsSkipped += s.stats.segmentsSkipped;
    }
    stats.renderSeconds = wallSeconds() - wall0;
    stats.renderCpuSeconds = threadCpuSeconds() - cpu0 + workerCpu;
    return stats;
}

void ScanlineRenderer::renderStrip(const Buckets &b, Strip &strip, Image &image, int originX, int originY) const {
    const Region &region = b.region;
    const int width = camera_.width(), height = camera_.height();
    const int cols = region.x1 - region.x0;
    const double orthographic = camera_.orthographic();
    const double terminateBelow = options_.terminationTransmittance;
    const double nearDepth = setup_.nearDepth();
    RenderStats &stats = strip.stats;
    std::vector<const ScreenTriangle *> &active = strip.active;
    std::vector<Span> spans;
    std::vector<uint32_t> spanOrder; // spans bucket-sorted by left end
    std::vector<uint32_t> xBucket(size_t(cols) + 1);
    std::vector<uint32_t> fill;
    std::vector<Crossing> zlist;
    std::vector<RaySegment> raySegments; // one pixel's inside segments, front to back (reused)

    for (int j = strip.y0; j < strip.y1; ++j) {
        // Inter-scanline coherence: add the triangles whose first row this is, drop those that ended.
        const size_t r = size_t(j - region.y0);
        for (uint32_t k = b.bucketStart[r]; k < b.bucketStart[r + 1]; ++k) active.push_back(b.byRow[k]);
        b.progress->advance();
        if (active.empty()) continue;

        // x-spans of the active triangles on this scanline, in the same pass as dropping those that ended.
        // A row's triangles are scattered over the screen array (face order), so the loop is bound by cache
        // misses: each triangle is prefetched a few iterations ahead.
        const double v = 1.0 - (2.0 * j + 1.0) / height;
        const double py = j + 0.5;
        spans.clear();
        size_t keep = 0;
        for (size_t a = 0; a < active.size(); ++a) {
            if (a + kPrefetchAhead < active.size()) prefetch(*active[a + kPrefetchAhead]);
            const ScreenTriangle &st = *active[a];
            if (st.rowEnd <= j) continue;
            active[keep++] = &st;
            int first, last;
            if (!st.rowSpan(j, region.x0, region.x1, first, last)) continue;
            Span sp;
            sp.boundRow = sp.boundPerX = 0;
            for (int k = 0; k < 3; ++k) {
                const EdgeFunction &e = st.edge[k];
                sp.edgeRow[k] = e.a + e.c * py; // as ScreenTriangle::covers evaluates it
                sp.edgePerX[k] = e.b;
                sp.depth[k] = st.depth[k];
                sp.boundRow += e.boundA + e.boundC * py;
                sp.boundPerX += e.boundB;
            }
            sp.triangle = &st;
            sp.sB = st.sBase.c + st.sBase.cv * v, sp.sBu = st.sBase.cu;
            sp.sT = st.sPerT.c + st.sPerT.cv * v, sp.sTu = st.sPerT.cu;
            sp.fromRow = st.fromSlope.c + st.fromSlope.cv * v;
            sp.fromPerU = st.fromSlope.cu;
            sp.cellFrom = st.cellFrom;
            sp.cellTo = st.cellTo;
            sp.chainStep = tetHash(st.toTet) - tetHash(st.fromTet);
            sp.fromTet = st.fromTet;
            sp.toTet = st.toTet;
            sp.faceId = st.faceId;
            sp.boundary = st.fromTet == kOutside || st.toTet == kOutside;
            sp.first = first;
            sp.last = last;
            spans.push_back(sp);
            stats.fragments += uint64_t(last - first + 1);
        }
        active.resize(keep);
        stats.spans += spans.size();
        if (spans.empty()) continue;

        // x-bucket sort of the spans by their left end.
        std::fill(xBucket.begin(), xBucket.end(), 0u);
        for (const Span &sp : spans) ++xBucket[size_t(sp.first - region.x0)];
        {
            uint32_t sum = 0;
            for (auto &c : xBucket) {
                const uint32_t count = c;
                c = sum;
                sum += count;
            }
        }
        spanOrder.resize(spans.size());
        fill.assign(xBucket.begin(), xBucket.end() - 1);
        for (uint32_t k = 0; k < spans.size(); ++k) spanOrder[fill[size_t(spans[k].first - region.x0)]++] = k;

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
            const double px = i + 0.5;
            // One pass per crossing: its depth and scalar, and the order-independent sums of the chain check
            // (boundary crossings and tet-hash steps; docs/design.md), taken while its span is at hand.
            size_t boundaryCrossings = 0;
            uint64_t chainSum = 0;
            auto place = [&](Crossing &c, const Span &sp) {
                double w[3];
                for (int k = 0; k < 3; ++k) {
                    const double wk = sp.edgeRow[k] + sp.edgePerX[k] * px;
                    w[k] = wk > 0 ? wk : 0.0;
                }
                const double sum = w[0] + w[1] + w[2];
                double t = (w[0] * sp.depth[0] + w[1] * sp.depth[1] + w[2] * sp.depth[2]) / sum;
                // The weights' rounding moves each barycentric coordinate by up to bound / sum: beyond
                // kWeightConditioning (a face whose plane nearly contains the ray, all weights within rounding
                // of 0, or a small face far from the eye, whose edge functions cancel) the crossing is the
                // plane intersection instead, kept on the face: in double where its own bound is as tight as
                // the weights' would have to be (kWeightConditioning of the face's depth range), else exact.
                if (!(sum * kWeightConditioning > sp.boundRow + sp.boundPerX * px)) {
                    const ScreenTriangle &st = *sp.triangle;
                    const Vec3 *p = st.source->p;
                    const double lo = std::min({sp.depth[0], sp.depth[1], sp.depth[2]});
                    const double hi = std::max({sp.depth[0], sp.depth[1], sp.depth[2]});
                    double bound = INFINITY;
                    double plane = st.rays->planeDepthInDouble(p[0], p[1], p[2], px, py, bound);
                    if (!(bound <= kWeightConditioning * (hi - lo))) plane = st.rays->planeDepth(p[0], p[1], p[2], px, py);
                    t = plane >= lo ? (plane <= hi ? plane : hi) : lo; // also maps NaN to lo
                }
                c.t = t;
                c.s = sp.sB + sp.sBu * u + t * (sp.sT + sp.sTu * u);
                boundaryCrossings += sp.boundary ? 1 : 0;
                chainSum += sp.chainStep;
            };
            size_t n = 0;
            for (size_t k = 0; k < zlist.size(); ++k) {
                Crossing c = zlist[k];
                const Span &sp = spans[c.span];
                if (sp.last < i) continue; // its span ended
                place(c, sp);
                zlist[n++] = c;
            }
            zlist.resize(n);
            while (nextSpan < spanOrder.size() && spans[spanOrder[nextSpan]].first == i) {
                const uint32_t id = spanOrder[nextSpan++];
                Crossing c{0.0, 0.0, spans[id].faceId, id};
                place(c, spans[id]);
                zlist.push_back(c);
            }
            // The crossings kept from the previous pixel are nearly in order: insertion sort, O(n) when the
            // order barely changes. Those starting here are sorted apart and merged when there are many (a
            // pixel where 100,000 spans start would be quadratic otherwise). (t, face id) is a strict total
            // order, so the result is the same whichever way it is reached.
            const size_t kept = n, added = zlist.size() - n;
            const size_t insertUpTo = added > kMergeAbove ? kept : zlist.size();
            for (size_t a = 1; a < insertUpTo; ++a) {
                Crossing c = zlist[a];
                size_t k = a;
                while (k > 0 && crossingBefore(c, zlist[k - 1])) {
                    zlist[k] = zlist[k - 1];
                    --k;
                }
                zlist[k] = c;
            }
            if (added > kMergeAbove) {
                std::sort(zlist.begin() + long(kept), zlist.end(), crossingBefore);
                std::inplace_merge(zlist.begin(), zlist.begin() + long(kept), zlist.end(), crossingBefore);
            }
            // Crossings nearer than the near plane (in front of the orthographic eye plane) are not seen: a
            // prefix of the sorted list, so the rest of the chain stays whole.
            size_t seen = 0;
            for (; seen < zlist.size() && zlist[seen].t < nearDepth; ++seen) {
                const Span &sp = spans[zlist[seen].span]; // not seen: out of the chain sums
                boundaryCrossings -= sp.boundary ? 1 : 0;
                chainSum -= sp.chainStep;
            }
            if (seen == zlist.size()) continue;
            ++stats.pixels;

            // Walk the crossings front to back, after tie repairs (done in place: the next pixel's insertion
            // sort restores the (t, face id) order, so what it starts from cannot change its result).
            Crossing *z = zlist.data() + seen;
            const size_t m = zlist.size() - seen;
            repairTies(z, m, spans);
            double dirLength = 1.0;
            if (!orthographic) {
                const double du = u * camera_.halfWidth(), dv = v * camera_.halfHeight();
                dirLength = std::sqrt(1.0 + du * du + dv * dv);
            }
            // Inside or outside is decided by the parity of boundary crossings, which the watertight
            // coverage rule counts exactly: the eye is inside iff the ray crosses the boundary an odd number
            // of times. The tet chain (from -> to) serves cell values and the consistency check.
            bool inside = (boundaryCrossings & 1) != 0;
            const int32_t start = inside ? spans[z[0].span].fromTet : kOutside;
            // A consistent crossing set telescopes: sum of h(to) - h(from) = h(last) - h(start) = -h(start).
            if (chainSum + tetHash(start) != 0) {
                ++stats.brokenChains;
            } else {
                // The set is consistent; walked in order, each crossing must leave the tet the next enters.
                bool ordered = spans[z[0].span].fromTet == start;
                for (size_t k = 0; ordered && k + 1 < m; ++k)
                    ordered = spans[z[k].span].toTet == spans[z[k + 1].span].fromTet;
                if (!ordered) ++stats.misordered; // a crossing at the wrong depth (docs/stress.md)
            }
            const Span &first = spans[z[0].span];
            raySegments.clear();
            if (inside) {
                // The eye is inside a tetrahedron: the ray starts there (SPEC section 3).
                const double t0 = z[0].t;
                const double s0 = cellData_ ? first.cellFrom : z[0].s - t0 * (first.fromRow + first.fromPerU * u);
                const double s1 = cellData_ ? first.cellFrom : z[0].s;
                raySegments.push_back({s0, s1, t0 * dirLength});
            }
            for (size_t k = 0; k + 1 < m; ++k) {
                const Span &sp = spans[z[k].span];
                if (sp.boundary) inside = !inside;
                if (!inside) continue; // a gap in a non-convex mesh contributes nothing
                const double len = std::max(z[k + 1].t - z[k].t, 0.0) * dirLength;
                if (cellData_)
                    raySegments.push_back({sp.cellTo, sp.cellTo, len});
                else
                    raySegments.push_back({z[k].s, z[k + 1].s, len});
            }
            // One call for the whole ray (the accurate integrator computes several segments at once), with
            // early ray termination before each segment: what is left can add at most 1 - A per channel. The
            // first (eye-inside) segment is never stopped: acc is empty there and terminateBelow < 1.
            Rgba acc;
            const size_t integrated =
                integrator_.addSegments(raySegments.data(), raySegments.size(), acc, terminateBelow);
            if (integrated < raySegments.size()) {
                ++stats.terminated;
                stats.segmentsSkipped += raySegments.size() - integrated;
            }
            float *out = row + size_t(i - originX) * 4;
            out[0] = float(acc.r);
            out[1] = float(acc.g);
            out[2] = float(acc.b);
            out[3] = float(acc.a);
        }
    }
}

} // namespace tetscan

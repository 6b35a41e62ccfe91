#include "render/scanline_renderer.h"

#include "core/check.h"
#include "core/cpu_timer.h"
#include "core/huge_page_allocator.h"
#include "core/progress.h"
#include "core/run_on_threads.h"
#include "render/ray_walk.h"
#include "render/row_range.h"
#include "render/span_crossings.h"
#include "render/z_list.h"
#include "render/vertex_projection_cache.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <atomic>
#include <deque>
#include <mutex>
#include <thread>

namespace tetscan {

namespace {

// How many active triangles ahead of the one being spanned are prefetched: enough to cover a cache miss
// (~100 ns from memory, less from L3) with the ~20 ns one triangle takes, few enough that the lines are still
// in L1.
constexpr size_t kPrefetchAhead = 6;

// Prefetches every cache line of *object.
template <class T> inline void prefetchLines(const T *object) {
    const char *p = reinterpret_cast<const char *>(object);
    // Unrolled: a constant count of lines, each one prefetch with an immediate offset (GCC -O2 kept the loop, three
    // more instructions per line).
#pragma GCC unroll 16
    for (size_t offset = 0; offset < sizeof(T); offset += 64) __builtin_prefetch(p + offset);
}

// Below this many faces per thread the set-up runs on one thread (starting threads costs more).
constexpr size_t kSetupFacesPerThread = 4096;

// Entries past a span's crossings that spanCrossings may write (it writes whole groups of four).
constexpr int64_t kSpanLanePadding = 3;

} // namespace

ScanlineRenderer::ScanlineRenderer(const Camera &camera, const SegmentIntegrator &integrator, bool cellData,
                                   double sceneRadius, ScanlineOptions options)
    : camera_(camera), integrator_(integrator), cellData_(cellData), setup_(camera, sceneRadius), options_(options) {
    TETSCAN_CHECK(options_.threads >= 1);
    TETSCAN_CHECK(options_.terminationTransmittance >= 0 && options_.terminationTransmittance < 1);
}

RenderStats ScanlineRenderer::render(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                                     bool showProgress, const KnownBounds &known) const {
    return renderInto(triangles, region, image, 0, 0, showProgress, known);
}

RenderStats ScanlineRenderer::renderTile(const std::vector<RenderTriangle> &triangles, Region region, Image &tile,
                                         bool showProgress, const KnownBounds &known) const {
    TETSCAN_CHECK(region.x0 >= 0 && region.y0 >= 0 && region.x1 <= camera_.width() && region.y1 <= camera_.height());
    TETSCAN_CHECK(region.empty() || (tile.width == region.x1 - region.x0 && tile.height == region.y1 - region.y0));
    return renderInto(triangles, region, tile, region.x0, region.y0, showProgress, known);
}

// A face that TriangleSetup::bounds accepted for the region, waiting in the y-bucket of its first row with
// what bounds() found, so that completing its set-up when it becomes active need not repeat it.
struct ScanlineRenderer::PendingTriangle {
    const RenderTriangle *source;
    ScreenBounds bounds;
};

// The faces of a region, each in the y-bucket of its first row (counting sort, stable). They are stored in
// parts, one per bounds thread (contiguous ranges of the faces, in face order), and the buckets point
// into them. A face is set up completely only when a strip reaches its first row (ScanlineRenderer::
// renderStrip), into a slot that is reused once it ends: the screen triangles alive at once are the active
// set (about 10,000 on Blunt Fin at 512 x 512, 4 MB) rather than every face of the frame (230,000, 80 MB
// of fresh pages, which cost more than setting them up on this kind of machine; docs/performance.md).
struct ScanlineRenderer::Buckets {
    Region region;
    std::vector<std::vector<PendingTriangle, HugePageAllocator<PendingTriangle>>> parts;
    std::vector<uint32_t> bucketStart; // faces first active on row y0 + r: byRow[bucketStart[r] .. [r + 1])
    std::vector<const PendingTriangle *> byRow;
    const SpanColumns *columns = nullptr; // the image's per-column values for spanCrossings
    std::vector<double> workBefore; // estimated work of rows y0 .. y0 + r - 1 (the strips' cuts and splits)
    size_t slotBound = 0; // screen triangles a strip holds at once, at most (faces of the previous row + new ones)
    Progress *progress = nullptr;
};

// A worker thread's buffers, reused from strip to strip and row to row: on a VM, fresh pages cost more than
// the work done in them.
struct ScanlineRenderer::RowScratch {
    std::vector<ScreenTriangle> slots; // the strip's screen triangles, reused once a face has ended
    std::vector<FacePlaneMemo> planeMemos; // one per slot (spanCrossings)
    std::vector<uint32_t> freeSlots, active; // slot numbers
    std::vector<SpanInRow> spans;            // the row's spans
    std::vector<SpanJob> jobs;               // the same for spanCrossings, with their first covered columns
    std::vector<SpanTopology> topology;
    std::vector<Crossing> starts;       // a crossing ready for each span (face id and span filled in)
    std::vector<double> crossingT, crossingS; // every crossing of the row, span after span (SpanInRow::offset)
    std::vector<uint32_t> spanOrder;    // spans bucket-sorted by left end
    std::vector<uint32_t> xBucket, fill;
    std::vector<Crossing> zlist, added, merged; // the pixel's crossings; those starting there; both merged
    std::vector<Crossing> sortScratch;          // sortCrossings' scratch for `added`
    std::vector<uint32_t> runEnds;
    std::vector<RaySegment> raySegments; // one pixel's inside segments, front to back
};

// A strip of rows from y0 rendered by one thread, with the faces active on its first row that entered an
// earlier bucket; its rows not yet rendered are `rows`, whose back another thread may take (a strip of its own).
struct ScanlineRenderer::Strip {
    Strip(int first, int end, std::vector<const PendingTriangle *> activeOnFirst)
        : y0(first), active(std::move(activeOnFirst)), rows(first, end) {}
    int y0;
    std::vector<const PendingTriangle *> active;
    RowRange rows;
    RenderStats stats;
};

// The strips of a region: those cut before the threads start, and those split off them since (steal).
struct ScanlineRenderer::StripPool {
    std::deque<Strip> strips; // stable addresses: steal() adds strips while others are rendered
    std::mutex splitting;     // over `strips`, for steal()
    // Splits off, as a new strip, the back half of the strip with the most estimated work left; nullptr when
    // none has enough rows left.
    Strip *steal(const Buckets &b);
};

namespace {

// Strips per thread when a region is rendered by several, cut at equal estimated work (below): each strip
// completes the set-up of the faces already active on its first row once more, so few; a thread that runs out
// takes the back half (by estimated work) of the strip with the most left (StripPool::steal), so the threads finish
// together however wrong the estimate.
constexpr int kStripsPerThread = 1;
// A strip with fewer rows left than this is not split (the new strip's set-up would cost more than it saves).
constexpr int kMinSplitRows = 4;
// Estimated cost of a face's span on one row, in candidate pixels (span set-up against per-pixel work; for
// the strip sizes only, which cannot change a pixel).
constexpr double kSpanCostInPixels = 8;

// Row offsets [0, ..., rows] cutting rows 0 .. rows - 1 (work per row rowWork[r], summing to total) into
// `count` <= rows strips of at least one row each, strip k starting at the first row where the work before it
// reaches k / count of the total.
std::vector<int> cutAtEqualWork(const std::vector<double> &rowWork, double total, int count) {
    const int rows = int(rowWork.size()) - 1;
    std::vector<int> start(size_t(count) + 1, rows);
    start[0] = 0;
    double workBefore = 0;
    int r = 0;
    for (int k = 1; k < count; ++k) {
        const double share = total * k / count;
        const int previous = r;
        while (r < rows - (count - k) && (r <= previous || workBefore < share)) workBefore += rowWork[size_t(r++)];
        start[size_t(k)] = r;
    }
    return start;
}

} // namespace

RenderStats ScanlineRenderer::renderInto(const std::vector<RenderTriangle> &triangles, Region region, Image &image,
                                         int originX, int originY, bool showProgress, const KnownBounds &known) const {
    RenderStats stats;
    stats.threads = options_.threads;
    const double wall0 = wallSeconds(), cpu0 = threadCpuSeconds();
    region.x0 = std::max(region.x0, 0);
    region.y0 = std::max(region.y0, 0);
    region.x1 = std::min(region.x1, camera_.width());
    region.y1 = std::min(region.y1, camera_.height());
    if (region.empty()) return stats;
    const int rows = region.y1 - region.y0;

    // Bounds (the caller's, or computed here), view culling and y-buckets: a face enters the bucket of its
    // first row in the region if its candidate rows and columns meet the region.
    Buckets b;
    b.region = region;
    const SpanColumns columns(camera_.width());
    b.columns = &columns;
    b.bucketStart.assign(size_t(rows) + 1, 0);
    const int threads = options_.threads;
    const int setupThreads = int(std::min<size_t>(size_t(threads), std::max<size_t>(triangles.size() / kSetupFacesPerThread, 1)));
    b.parts.resize(size_t(setupThreads));
    const double setupWorkerCpu = runOnThreads(setupThreads, [&](int w) {
        const size_t begin = triangles.size() * size_t(w) / size_t(setupThreads);
        const size_t end = triangles.size() * size_t(w + 1) / size_t(setupThreads);
        // Filled in a vector of the worker's own and moved into place at the end: the parts' headers share a
        // cache line, which a push_back per face from each worker would pass back and forth between the cores.
        std::vector<PendingTriangle, HugePageAllocator<PendingTriangle>> part;
        part.reserve(end - begin);
        ScreenTriangle st;
        ScreenBounds computed;
        VertexProjectionCache cache(setup_);
        for (size_t i = begin; i < end; ++i) {
            if (!known) {
                if (!setup_.bounds(triangles[i], st, &cache)) continue;
                computed = boundsOf(st);
            }
            const ScreenBounds sb = known ? known(i) : computed;
            if (sb.rowEnd <= region.y0 || sb.rowBegin >= region.y1) continue;
            if (sb.colEnd <= region.x0 || sb.colBegin >= region.x1) continue;
            part.push_back({&triangles[i], sb});
        }
        b.parts[size_t(w)] = std::move(part);
    });
    auto bucketOf = [&](const PendingTriangle &p) { return size_t(std::max(p.bounds.rowBegin, region.y0) - region.y0); };
    for (const auto &part : b.parts) {
        for (const PendingTriangle &p : part) ++b.bucketStart[bucketOf(p)];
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
            for (const PendingTriangle &p : part) b.byRow[fill[bucketOf(p)]++] = &p;
    }
    stats.setupCpuSeconds = threadCpuSeconds() - cpu0 + setupWorkerCpu;

    // Strips of rows (kStripsPerThread per thread) cut at equal shares of the estimated work (candidate pixels
    // plus a span cost per face and row); uneven rows are evened out by splitting strips (StripPool::steal). Each strip
    // starts from the faces active on its first row, taken from one sweep of the inter-scanline update (cheap:
    // no set-up, no spans).
    const int stripCount = threads == 1 ? 1 : std::min(rows, threads * kStripsPerThread);
    StripPool pool;
    std::deque<Strip> &strips = pool.strips;
    {
        // Row r's estimated work is rowWork[r] after the prefix sum; strip k starts at the first row where the
        // work before it reaches k / stripCount of the total (every strip at least one row).
        // The faces alive on row r are counted the same way (activeCount), for the size of the slot pools.
        std::vector<double> rowWork(size_t(rows) + 1, 0.0);
        std::vector<int64_t> activeCount(size_t(rows) + 1, 0);
        for (const auto &part : b.parts)
            for (const PendingTriangle &p : part) {
                const int r0 = std::max(p.bounds.rowBegin, region.y0) - region.y0, r1 = std::min(p.bounds.rowEnd, region.y1) - region.y0;
                const double w = std::min(p.bounds.colEnd, region.x1) - std::max(p.bounds.colBegin, region.x0) + kSpanCostInPixels;
                rowWork[size_t(r0)] += w;
                rowWork[size_t(r1)] -= w;
                ++activeCount[size_t(r0)];
                --activeCount[size_t(r1)];
            }
        double total = 0;
        b.workBefore.assign(size_t(rows) + 1, 0.0);
        for (int r = 0; r < rows; ++r) {
            if (r > 0) rowWork[size_t(r)] += rowWork[size_t(r - 1)];
            if (r > 0) activeCount[size_t(r)] += activeCount[size_t(r - 1)];
            total += rowWork[size_t(r)];
            b.workBefore[size_t(r) + 1] = total;
            const int64_t entering = b.bucketStart[size_t(r) + 1] - b.bucketStart[size_t(r)];
            b.slotBound = std::max(b.slotBound, size_t((r > 0 ? activeCount[size_t(r - 1)] : 0) + entering));
        }
        const std::vector<int> stripStart = cutAtEqualWork(rowWork, total, stripCount);
        std::vector<const PendingTriangle *> active;
        int row = region.y0;
        for (int k = 0; k < stripCount; ++k) {
            const int y0 = region.y0 + stripStart[size_t(k)], y1 = region.y0 + stripStart[size_t(k) + 1];
            for (; row < y0; ++row) {
                const size_t r = size_t(row - region.y0);
                for (uint32_t i = b.bucketStart[r]; i < b.bucketStart[r + 1]; ++i) active.push_back(b.byRow[i]);
                size_t keep = 0;
                for (const PendingTriangle *p : active)
                    if (p->bounds.rowEnd > row + 1) active[keep++] = p;
                active.resize(keep);
            }
            strips.emplace_back(y0, y1, active);
        }
    }

    Progress progress("render", uint64_t(rows), showProgress);
    b.progress = &progress;
    // Strips are taken in turn from a shared counter, then split while one has rows enough left; which thread
    // renders which rows cannot change a pixel (each is computed from fixed origins), so the image is the same
    // bits for any thread count and any split.
    std::vector<Strip *> initial;
    for (Strip &s : strips) initial.push_back(&s);
    std::atomic<size_t> next{0};
    const double workerCpu = setupWorkerCpu + runOnThreads(threads, [&](int) {
        RowScratch scratch;
        for (size_t k; (k = next.fetch_add(1)) < initial.size();) renderStrip(b, *initial[k], scratch, image, originX, originY);
        if (threads == 1) return;
        while (Strip *s = pool.steal(b)) renderStrip(b, *s, scratch, image, originX, originY);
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

void ScanlineRenderer::renderStrip(const Buckets &b, Strip &strip, RowScratch &scratch, Image &image, int originX,
                                   int originY) const {
    const Region &region = b.region;
    const int width = camera_.width(), height = camera_.height();
    const int cols = region.x1 - region.x0;
    const double orthographic = camera_.orthographic();
    const double terminateBelow = options_.terminationTransmittance;
    const double nearDepth = setup_.nearDepth();
    // Counted here and stored at the end: the strips' stats lie side by side, and another thread renders the next
    // strip at the same time.
    RenderStats stats;
    std::vector<ScreenTriangle> &slots = scratch.slots;
    std::vector<uint32_t> &freeSlots = scratch.freeSlots, &active = scratch.active;
    std::vector<FacePlaneMemo> &planeMemos = scratch.planeMemos; // kept from strip to strip (valid by face)
    slots.clear();
    if (slots.capacity() < b.slotBound) {
        std::vector<ScreenTriangle>().swap(slots);
        slots.reserve(b.slotBound);
        adviseHugePages(slots); // ~4 MB read on every row: huge pages spare the row loop's TLB misses
    }
    planeMemos.reserve(b.slotBound);
    freeSlots.clear();
    active.clear();
    auto activate = [&](const PendingTriangle &p) {
        uint32_t slot;
        if (freeSlots.empty()) {
            slot = uint32_t(slots.size());
            slots.emplace_back();
            if (planeMemos.size() < slots.size()) planeMemos.emplace_back();
        } else {
            slot = freeSlots.back();
            freeSlots.pop_back();
        }
        ScreenTriangle &st = slots[slot];
        applyBounds(p.bounds, st);
        setup_.completeSetup(*p.source, st);
        active.push_back(slot);
    };
    for (const PendingTriangle *p : strip.active) activate(*p);
    std::vector<SpanInRow> &spans = scratch.spans;
    std::vector<SpanJob> &jobs = scratch.jobs;
    std::vector<SpanTopology> &topology = scratch.topology;
    std::vector<Crossing> &starts = scratch.starts, &zlist = scratch.zlist, &added = scratch.added,
                          &merged = scratch.merged, &sortScratch = scratch.sortScratch;
    std::vector<uint32_t> &runEnds = scratch.runEnds;
    std::vector<double> &crossingT = scratch.crossingT, &crossingS = scratch.crossingS;
    std::vector<uint32_t> &spanOrder = scratch.spanOrder, &xBucket = scratch.xBucket, &fill = scratch.fill;
    std::vector<RaySegment> &raySegments = scratch.raySegments;
    xBucket.assign(size_t(cols) + 1, 0u);
    const SpanIsa isa = bestSpanIsa();

    // The strip's rows, claimed one at a time (another thread may take the back of them: StripPool::steal).
    for (int j; (j = strip.rows.claim()) >= 0;) {
        // Inter-scanline coherence: add the triangles whose first row this is, drop those that ended.
        const size_t r = size_t(j - region.y0);
        // A bucket's faces lie all over the pending and render-triangle arrays (face order): both are
        // prefetched ahead, the pending record first since it holds the pointer to the other.
        for (uint32_t k = b.bucketStart[r], end = b.bucketStart[r + 1]; k < end; ++k) {
            if (k + 2 * kPrefetchAhead < end) __builtin_prefetch(b.byRow[k + 2 * kPrefetchAhead]);
            if (k + kPrefetchAhead < end) prefetchLines(b.byRow[k + kPrefetchAhead]->source);
            activate(*b.byRow[k]);
        }
        b.progress->advance();
        if (active.empty()) continue;

        // x-spans of the active triangles on this scanline, in the same pass as dropping those that ended (their
        // slots are reused); then each span's crossings with the rays of its pixels, all at once (span after
        // span into crossingT/S: a span's face is read once per row, not once per pixel). A row's triangles
        // are scattered over the slots, so each is prefetched a few iterations ahead.
        const double v = 1.0 - (2.0 * j + 1.0) / height;
        const double py = j + 0.5;
        // The span records are written in place (slot spanCount), not built on the stack and copied: the copy's
        // narrow stores read back as wide loads stall store forwarding, per span. The arrays only grow (so
        // nothing is initialised per row); their first spanCount entries are this row's. They are grown to the
        // strip's slot bound at once (which the active list does not exceed), so that they are not regrown, a
        // fresh buffer and a copy each time, as the active list grows on the rows of a process's first frame.
        if (spans.size() < active.size()) {
            const size_t size = std::max(active.size(), b.slotBound);
            spans.resize(size);
            jobs.resize(size);
            topology.resize(size);
            starts.resize(size);
        }
        uint32_t spanCount = 0;
        size_t keep = 0;
        int64_t rowCrossings = 0;
        SpanCrossingRow crossings(isa, py, v, *b.columns);
        for (size_t a = 0; a < active.size(); ++a) {
            if (a + kPrefetchAhead < active.size()) prefetchLines(&slots[active[a + kPrefetchAhead]]);
            const ScreenTriangle &st = slots[active[a]];
            if (st.rowEnd <= j) {
                freeSlots.push_back(active[a]);
                continue;
            }
            active[keep++] = active[a];
            int first, last;
            if (!st.rowSpan(j, region.x0, region.x1, first, last)) continue;
            // The span's crossings now, while the face is in cache (the row's arrays grown first, with room for
            // the lanes written past the span's end).
            if (crossingT.size() < size_t(rowCrossings + (last - first + 1) + kSpanLanePadding)) {
                const size_t size = std::max(2 * crossingT.size(), size_t(rowCrossings + (last - first + 1) + kSpanLanePadding));
                TETSCAN_CHECK(size < size_t(INT32_MAX)); // SpanInRow::offset (a row's crossings: width x faces)
                crossingT.resize(size);
                crossingS.resize(size);
            }
            jobs[spanCount] = SpanJob{&st, rowCrossings - first, first, last, &planeMemos[active[a]]};
            crossings.add(jobs.data(), spanCount, crossingT.data(), crossingS.data());
            SpanInRow &q = spans[spanCount];
            q.offset = int32_t(rowCrossings - first);
            q.last = last;
            q.fromTet = st.fromTet;
            q.toTet = st.toTet;
            rowCrossings += last - first + 1;
            SpanTopology &tp = topology[spanCount];
            tp.fromRow = st.fromSlope.c + st.fromSlope.cv * v;
            tp.fromPerU = st.fromSlope.cu;
            tp.cellFrom = st.cellFrom;
            tp.cellTo = st.cellTo;
            tp.chainStep = tetHash(st.toTet) - tetHash(st.fromTet);
            Crossing &c = starts[spanCount];
            c.t = 0.0;
            c.faceId = st.faceId;
            c.span = spanCount;
            ++spanCount;
        }
        active.resize(keep);
        stats.spans += spanCount;
        stats.fragments += uint64_t(rowCrossings);
        if (spanCount == 0) continue;
        crossings.finish(jobs.data(), crossingT.data(), crossingS.data());

        // x-bucket sort of the spans by their left end.
        std::fill(xBucket.begin(), xBucket.end(), 0u);
        for (uint32_t k = 0; k < spanCount; ++k) ++xBucket[size_t(jobs[k].first - region.x0)];
        {
            uint32_t sum = 0;
            for (auto &c : xBucket) {
                const uint32_t count = c;
                c = sum;
                sum += count;
            }
        }
        spanOrder.resize(spanCount);
        fill.assign(xBucket.begin(), xBucket.end() - 1);
        // Each bucket lists its spans from the last in the active list to the first: of the crossings that start
        // together, the later ones in that list tend to lie in front (on Blunt Fin 68% to 94% of adjacent pairs
        // are in front-to-back order this way round, by view and group size), so the sort below finds them
        // nearly in order. Which order cannot change a pixel: the sort's (t, face id) order is strict.
        for (uint32_t k = spanCount; k-- > 0;) spanOrder[fill[size_t(jobs[k].first - region.x0)]++] = k;

        // The pixel's crossings are zlist[0 .. zCount); each pixel's pass writes the next list into `merged`,
        // and the two swap. Both hold at most one crossing per span of the row (grown here, never per pixel).
        if (zlist.size() < spanCount) {
            zlist.resize(spanCount);
            merged.resize(spanCount);
            added.resize(spanCount);
            sortScratch.resize(spanCount);
            runEnds.resize(spanCount);
        }
        size_t zCount = 0;
        // The order-independent sums of the chain check over the z-list (boundary crossings and tet-hash
        // steps; docs/design.md), updated as spans start and end.
        size_t boundaryCrossings = 0;
        uint64_t chainSum = 0;
        size_t nextSpan = 0;
        float *row = image.pixel(0, j - originY);
        const SpanInRow *const span = spans.data();
        const double *const rowT = crossingT.data(), *const rowS = crossingS.data();
        for (int i = region.x0; i < region.x1; ++i) {
            // Empty pixels cost nothing: jump to the next span's start.
            if (zCount == 0) {
                if (nextSpan == spanOrder.size()) break;
                i = std::max(i, jobs[spanOrder[nextSpan]].first);
            }
            // Intra-scanline coherence: delete the spans that ended, insert those that start here, take each
            // crossing's depth at this pixel (computed from fixed origins with its span) and restore the order.
            const double u = (2.0 * i + 1.0) / width - 1.0;
            // Those starting here (about a dozen per pixel on Blunt Fin, against some 80 kept), sorted apart.
            size_t addedCount = 0;
            while (nextSpan < spanOrder.size() && jobs[spanOrder[nextSpan]].first == i) {
                const uint32_t id = spanOrder[nextSpan++];
                Crossing c = starts[id];
                c.t = rowT[span[id].offset + i];
                added[addedCount++] = c;
                boundaryCrossings += size_t(crossesBoundary(span[id]));
                chainSum += topology[id].chainStep;
            }
            sortCrossings(added.data(), addedCount, sortScratch.data(), runEnds.data());
            // One pass over the crossings kept from the previous pixel, nearly in order: the ended ones dropped,
            // each refreshed and put in place as it is taken (insertion into `merged`), and the new ones merged
            // in on the way, each taken in before the first kept crossing it precedes. An insertion sort of
            // that sequence, O(n) when the order barely changes; (t, face id) is a strict total order, so the
            // result is the same whichever sequence it is reached from.
            const Crossing *const kept = zlist.data();
            Crossing *const next = merged.data();
            const Crossing *const newOnes = added.data();
            size_t n = 0, a = 0;
            for (size_t k = 0; k < zCount; ++k) {
                Crossing c = kept[k];
                const SpanInRow &q = span[c.span];
                if (q.last < i) { // its span ended
                    boundaryCrossings -= size_t(crossesBoundary(q));
                    chainSum -= topology[c.span].chainStep;
                    continue;
                }
                c.t = rowT[q.offset + i];
                while (a < addedCount && crossingBefore(newOnes[a], c)) insertSorted(next, n++, newOnes[a++]);
                insertSorted(next, n++, c);
            }
            for (; a < addedCount; ++a) insertSorted(next, n++, newOnes[a]);
            zlist.swap(merged);
            zCount = n;
            // Crossings nearer than the near plane (in front of the orthographic eye plane) are not seen: a
            // prefix of the sorted list, so the rest of the chain stays whole.
            size_t seen = 0;
            size_t seenBoundaryCrossings = boundaryCrossings;
            uint64_t seenChainSum = chainSum;
            for (; seen < zCount && zlist[seen].t < nearDepth; ++seen) {
                const SpanTopology &tp = topology[zlist[seen].span]; // not seen: out of the chain sums
                seenBoundaryCrossings -= size_t(crossesBoundary(span[zlist[seen].span]));
                seenChainSum -= tp.chainStep;
            }
            if (seen == zCount) continue;
            ++stats.pixels;

            // Walk the crossings front to back, after tie repairs (done in place: the next pixel's insertion
            // sort restores the (t, face id) order, so what it starts from cannot change its result).
            Crossing *z = zlist.data() + seen;
            const size_t m = zCount - seen;
            double dirLength = 1.0;
            if (!orthographic) {
                const double du = u * camera_.halfWidth(), dv = v * camera_.halfHeight();
                dirLength = std::sqrt(1.0 + du * du + dv * dv);
            }
            // At most m segments (the eye's and one after each crossing but the last), written in place (as the
            // span records above; the array only grows).
            if (raySegments.size() < m) raySegments.resize(m);
            RaySegment *const segments = raySegments.data();
            // One walk builds the segments and tests each pair of successive crossings for a tie (walkRay); a
            // pixel with one is repaired and walked again.
            const RayWalkInput input{span, topology.data(), rowS + i, u, dirLength, (seenBoundaryCrossings & 1) != 0,
                                     cellData_};
            RayWalk walked = walkRay(z, m, input, segments);
            if (walked.tie) {
                repairTies(z, m, span, kOutside);
                walked = walkRay(z, m, input, segments);
            }
            const int32_t start = walked.start;
            const bool ordered = walked.ordered;
            const size_t segmentCount = walked.segments;
            if (seenChainSum + tetHash(start) != 0)
                ++stats.brokenChains;
            else if (!ordered)
                ++stats.misordered; // a crossing at the wrong depth (docs/stress.md)
            // One call for the whole ray (the accurate integrator computes several segments at once), with
            // early ray termination before each segment: what is left can add at most 1 - A per channel. The
            // first (eye-inside) segment is never stopped: acc is empty there and terminateBelow < 1.
            Rgba acc;
            const size_t integrated =
                integrator_.addSegments(segments, segmentCount, acc, terminateBelow);
            if (integrated < segmentCount) {
                ++stats.terminated;
                stats.segmentsSkipped += segmentCount - integrated;
            }
            float *out = row + size_t(i - originX) * 4;
            out[0] = float(acc.r);
            out[1] = float(acc.g);
            out[2] = float(acc.b);
            out[3] = float(acc.a);
        }
    }
    strip.stats = stats;
}

ScanlineRenderer::Strip *ScanlineRenderer::StripPool::steal(const Buckets &b) {
    const std::lock_guard<std::mutex> lock(splitting);
    // The strip with the most estimated work left, split where half of it is left.
    const int y0 = b.region.y0;
    auto workLeft = [&](int next, int end) { return b.workBefore[size_t(end - y0)] - b.workBefore[size_t(next - y0)]; };
    Strip *victim = nullptr;
    double most = 0;
    for (Strip &s : strips) {
        int next, end;
        s.rows.peek(next, end);
        if (end - next >= kMinSplitRows && workLeft(next, end) > most) {
            victim = &s;
            most = workLeft(next, end);
        }
    }
    if (!victim) return nullptr;
    auto half = [&](int next, int end) { return halfOfWork(b.workBefore, y0, next, end, kMinSplitRows); };
    int from, to;
    if (!victim->rows.split(half, from, to)) return nullptr;
    // The faces active on row `from` from earlier buckets: those of the victim's first row still alive there, and
    // those of the buckets in between.
    std::vector<const PendingTriangle *> active;
    for (const PendingTriangle *p : victim->active)
        if (p->bounds.rowEnd > from) active.push_back(p);
    for (size_t r = size_t(victim->y0 - y0); r < size_t(from - y0); ++r)
        for (uint32_t i = b.bucketStart[r]; i < b.bucketStart[r + 1]; ++i)
            if (b.byRow[i]->bounds.rowEnd > from) active.push_back(b.byRow[i]);
    strips.emplace_back(from, to, std::move(active));
    return &strips.back();
}

} // namespace tetscan

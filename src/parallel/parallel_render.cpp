#include "parallel/parallel_render.h"

#include "core/check.h"
#include "core/run_on_threads.h"
#include "core/cpu_timer.h"
#include "core/error.h"
#include "parallel/partition.h"
#include "parallel/triangle_routing.h"
#include "render/vertex_projection_cache.h"
#include "scene/integrator.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <thread>
#include <type_traits>

namespace tetscan {

Scheme parseScheme(const std::string &name) {
    if (name == "horizontal") return Scheme::Horizontal;
    if (name == "recursive") return Scheme::Recursive;
    throw UsageError("--scheme must be horizontal or recursive, got \"" + name + "\"");
}

const char *schemeName(Scheme s) { return s == Scheme::Horizontal ? "horizontal" : "recursive"; }

namespace {

class ByteWriter {
  public:
    template <class T> void pod(const T &v) {
        static_assert(std::is_trivially_copyable<T>::value, "bytes only");
        const size_t at = bytes.size();
        bytes.resize(at + sizeof(T));
        std::memcpy(bytes.data() + at, &v, sizeof(T));
    }
    template <class T> void list(const std::vector<T> &v) {
        pod(uint64_t(v.size()));
        for (const T &x : v)
            pod(x);
    }
    void text(const std::string &s) {
        pod(uint64_t(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }
    std::vector<char> bytes;
};

class ByteReader {
  public:
    explicit ByteReader(const std::vector<char> &b) : b_(b) {}
    template <class T> T pod() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, b_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    template <class T> std::vector<T> list() {
        const uint64_t n = pod<uint64_t>();
        need(n > b_.size() / sizeof(T) ? b_.size() + 1 : size_t(n) * sizeof(T)); // count checked before allocating
        std::vector<T> v(static_cast<size_t>(n));
        for (T &x : v)
            x = pod<T>();
        return v;
    }
    std::string text() {
        const uint64_t n = pod<uint64_t>();
        need(n > b_.size() ? b_.size() + 1 : size_t(n));
        std::string s(b_.data() + at_, size_t(n));
        at_ += size_t(n);
        return s;
    }
    bool done() const { return at_ == b_.size(); }

  private:
    void need(size_t n) const {
        if (n > b_.size() - at_) throw Error(kExitInvalidInput, "truncated frame description message");
    }
    const std::vector<char> &b_;
    size_t at_ = 0;
};

// Below this many faces per thread the boxes are computed on one thread (starting threads costs more).
constexpr size_t kBoxFacesPerThread = 4096;

// Keeps the faces from `from` on that can cover a pixel centre of the image, with their screen boxes (in
// step, in order). The boxes (TriangleSetup::bounds, most of the work estimate) are computed on `threads`
// threads, each compacting a contiguous range in place into its own list of boxes; the ranges are then
// closed up. Returns the CPU time of the threads other than the caller's.
double keepVisible(const TriangleSetup &setup, int width, int height, std::vector<RenderTriangle> &tris,
                   std::vector<FaceBoxes> &boxes, size_t from, int threads = 1) {
    const size_t n = tris.size() - from;
    threads = int(std::min<size_t>(size_t(std::max(threads, 1)), std::max<size_t>(n / kBoxFacesPerThread, 1)));
    boxes.resize(from);
    std::vector<std::vector<FaceBoxes>> parts(static_cast<size_t>(threads)); // threads 1..; thread 0 appends to `boxes`
    std::vector<size_t> kept(static_cast<size_t>(threads), 0);
    auto rangeBegin = [&](int w) { return from + n * size_t(w) / size_t(threads); };
    const double otherCpu = runOnThreads(threads, [&](int w) {
        // Threads 1.. fill a vector of their own, moved into `parts` at the end: the parts' headers share cache
        // lines, which a push_back per face from each thread would pass back and forth between the cores.
        std::vector<FaceBoxes> own;
        std::vector<FaceBoxes> &out = w == 0 ? boxes : own;
        const size_t begin = rangeBegin(w), end = rangeBegin(w + 1);
        // Room for every face of the range at once: grown face by face, the list was copied into fresh pages at
        // every doubling, which cost about as much as the boxes themselves on two threads.
        out.reserve(out.size() + (end - begin));
        size_t keep = begin;
        VertexProjectionCache cache(setup);
        for (size_t k = begin; k < end; ++k) {
            FaceBoxes b;
            if (!screenBoxes(setup, tris[k], width, height, b, &cache)) continue;
            if (keep != k) tris[keep] = tris[k]; // (most faces are kept where they are)
            ++keep;
            out.push_back(b);
        }
        kept[size_t(w)] = keep - begin;
        if (w > 0) parts[size_t(w)] = std::move(own);
    });
    size_t at = from + kept[0];
    for (int w = 1; w < threads; ++w) {
        const size_t begin = rangeBegin(w);
        std::copy(tris.begin() + long(begin), tris.begin() + long(begin + kept[size_t(w)]), tris.begin() + long(at));
        at += kept[size_t(w)];
        boxes.insert(boxes.end(), parts[size_t(w)].begin(), parts[size_t(w)].end());
    }
    tris.resize(at);
    return otherCpu;
}

// The rows and columns histograms of `region` from the local boxes, summed over `group`.
std::vector<PixelBox> estimateBoxes(const std::vector<FaceBoxes> &boxes) {
    std::vector<PixelBox> out;
    out.reserve(boxes.size());
    for (const FaceBoxes &b : boxes) out.push_back(b.estimate);
    return out;
}

std::pair<AxisHistogram, AxisHistogram> groupHistograms(const Communicator &group, const std::vector<FaceBoxes> &faceBoxes,
                                                        const Region &r, bool withColumns) {
    const std::vector<PixelBox> boxes = estimateBoxes(faceBoxes);
    AxisHistogram rows = histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Rows);
    AxisHistogram cols = withColumns ? histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Columns) : AxisHistogram(0);
    std::vector<double> flat = rows.flatten();
    const std::vector<double> colFlat = cols.flatten();
    flat.insert(flat.end(), colFlat.begin(), colFlat.end());
    // Every histogram entry is an integer count (or a sum of box widths) below 2^53, so the sum is exact
    // in any order and every rank of the group gets the same bits, hence the same partition.
    group.allreduceSum(flat);
    const size_t rowValues = size_t(rows.cells) * 9;
    std::vector<double> rowPart(flat.begin(), flat.begin() + long(rowValues));
    std::vector<double> colPart(flat.begin() + long(rowValues), flat.end());
    return {AxisHistogram::unflatten(rowPart, rows.cells), AxisHistogram::unflatten(colPart, cols.cells)};
}

// Appends the received messages' faces to `tris` and their boxes to `boxes`.
void takeReceived(const TriangleSetup &setup, int width, int height, const std::vector<std::vector<char>> &received,
                  int self, std::vector<RenderTriangle> &tris, std::vector<FaceBoxes> &boxes) {
    const size_t from = tris.size();
    for (size_t k = 0; k < received.size(); ++k)
        if (int(k) != self) appendTriangles(received[k], tris);
    keepVisible(setup, width, height, tris, boxes, from);
}

// Keeps, in order, the faces (and their boxes) for which keep(i) holds.
template <typename Keep> void keepFaces(std::vector<RenderTriangle> &tris, std::vector<FaceBoxes> &boxes, Keep keep) {
    size_t kept = 0;
    for (size_t i = 0; i < tris.size(); ++i)
        if (keep(i)) {
            if (kept != i) { // a face kept in place is not copied onto itself (170 bytes each)
                tris[kept] = tris[i];
                boxes[kept] = boxes[i];
            }
            ++kept;
        }
    tris.resize(kept);
    boxes.resize(kept);
}

// Step 3's trade within `c`: sends the packed faces, counts the bytes sent, and appends what arrives
// (with its boxes) to the local faces.
void tradeFaces(const Communicator &c, std::vector<std::vector<char>> sends, const char *receiving,
                const TriangleSetup &setup, int width, int height, std::vector<RenderTriangle> &local,
                std::vector<FaceBoxes> &boxes, uint64_t &bytesSent) {
    uint64_t sent = 0;
    const std::vector<std::vector<char>> got = c.exchange(std::move(sends), sent);
    bytesSent += sent;
    c.collectively(receiving, [&] { takeReceived(setup, width, height, got, c.rank(), local, boxes); });
}

} // namespace

int threadsPerRank(int requested, int ranksOnNode) {
    if (requested > 0) return requested;
    const unsigned hardware = std::thread::hardware_concurrency();
    return std::max(1, int(hardware == 0 ? 1 : hardware) / std::max(1, ranksOnNode));
}

std::vector<char> packFrame(const FrameDescription &f) {
    ByteWriter w;
    w.pod(f.view);
    w.pod(f.width);
    w.pod(f.height);
    w.list(f.colors);
    w.list(f.opacities);
    w.pod(f.unitDistance);
    w.pod(f.cellData);
    w.pod(f.sceneRadius);
    w.text(f.integrator);
    w.pod(f.scheme);
    w.pod(f.coefficients);
    w.pod(f.terminationTransmittance);
    w.pod(f.threads);
    return std::move(w.bytes);
}

FrameDescription unpackFrame(const std::vector<char> &bytes) {
    ByteReader r(bytes);
    FrameDescription f;
    f.view = r.pod<ViewSpec>();
    f.width = r.pod<int>();
    f.height = r.pod<int>();
    f.colors = r.list<ColorPoint>();
    f.opacities = r.list<OpacityPoint>();
    f.unitDistance = r.pod<double>();
    f.cellData = r.pod<bool>();
    f.sceneRadius = r.pod<double>();
    f.integrator = r.text();
    f.scheme = r.pod<Scheme>();
    f.coefficients = r.pod<WorkCoefficients>();
    f.terminationTransmittance = r.pod<double>();
    f.threads = r.pod<int>();
    if (!r.done()) throw Error(kExitInvalidInput, "frame description message has trailing bytes");
    return f;
}

ParallelResult renderParallel(const Communicator &comm, FrameDescription frame, std::vector<RenderTriangle> triangles,
                              bool showProgress) {
    const int self = comm.rank(), ranks = comm.size();
    RankReport me;
    me.rank = self;
    double t = wallSeconds(), tCpu = threadCpuSeconds();
    // Adds the time since the last lap to a phase, as wall and as thread CPU time.
    auto lap = [&](double PhaseSeconds::*phase) {
        const double now = wallSeconds(), nowCpu = threadCpuSeconds();
        me.phases.*phase += now - t;
        me.phasesCpu.*phase += nowCpu - tCpu;
        t = now;
        tCpu = nowCpu;
    };

    // Step 1: the frame description to everyone, a distinct NT/P of the faces to each rank.
    std::vector<char> packed;
    comm.collectively("packing the frame description", [&] {
        if (self == 0) packed = packFrame(frame);
    });
    comm.broadcast(packed, 0);
    comm.collectively("reading the frame description", [&] {
        if (self != 0) frame = unpackFrame(packed);
    });
    std::vector<RenderTriangle> local;
    {
        std::vector<std::vector<char>> sends(static_cast<size_t>(ranks));
        comm.collectively("distributing the triangles", [&] {
            if (self != 0) return;
            const uint64_t n = triangles.size();
            auto blockBegin = [&](int r) { return size_t(n * uint64_t(r) / uint64_t(ranks)); };
            for (int r = 1; r < ranks; ++r) {
                const size_t b = blockBegin(r), e = blockBegin(r + 1);
                sends[size_t(r)].resize((e - b) * sizeof(RenderTriangle));
                if (e > b) std::memcpy(sends[size_t(r)].data(), &triangles[b], (e - b) * sizeof(RenderTriangle));
            }
            // Rank 0 keeps the first block in place and lets the rest go.
            triangles.resize(blockBegin(1));
            triangles.shrink_to_fit();
            local = std::move(triangles);
        });
        uint64_t sent = 0;
        const std::vector<std::vector<char>> got = comm.exchange(std::move(sends), sent);
        me.bytesSent += sent;
        comm.collectively("receiving the distributed triangles", [&] {
            if (self != 0) appendTriangles(got[0], local);
        });
    }
    me.trianglesDistributed = local.size();

    std::unique_ptr<Camera> camera;
    std::unique_ptr<TransferFunction> tf;
    std::unique_ptr<SegmentIntegrator> integrator;
    std::vector<FaceBoxes> boxes;
    comm.collectively("setting up the frame", [&] {
        camera = std::make_unique<Camera>(frame.view, frame.width, frame.height);
        tf = std::make_unique<TransferFunction>(frame.colors, frame.opacities, frame.unitDistance);
        integrator = makeIntegrator(frame.integrator, *tf);
    });
    const int width = frame.width, height = frame.height;
    const TriangleSetup setup(*camera, frame.sceneRadius);
    // This rank's threads (the work estimate's boxes and the render): the node's cores shared by its ranks.
    const int onNode = comm.ranksOnThisNode();
    const int rankThreads = threadsPerRank(frame.threads, onNode);
    const WorkCoefficients &k = frame.coefficients;
    lap(&PhaseSeconds::distribute);

    // Steps 2 and 3.
    comm.collectively("estimating the work", [&] {
        me.phasesCpu.estimate += keepVisible(setup, width, height, local, boxes, 0, rankThreads);
    });
    Region region{0, 0, width, height};
    if (ranks == 1) {
        // One rank renders the whole image with every face it kept: there is no partition to compute and nothing
        // to route (either scheme gives the one region; the estimate's counts below still come from the boxes).
        lap(&PhaseSeconds::estimate);
        lap(&PhaseSeconds::partition);
        lap(&PhaseSeconds::exchange);
    } else if (frame.scheme == Scheme::Horizontal) {
        const auto hist = groupHistograms(comm, boxes, region, false);
        lap(&PhaseSeconds::estimate);
        const std::vector<Region> bands = horizontalPartition(BandWork(hist.first, k), width, height, ranks);
        region = bands[size_t(self)];
        lap(&PhaseSeconds::partition);
        std::vector<std::vector<char>> sends(static_cast<size_t>(ranks));
        comm.collectively("sorting triangles into bands", [&] {
            const BandRouter router(bands, height);
            // Sized first: on a VM fresh pages cost more than the copying, so no buffer grows twice.
            std::vector<size_t> count(static_cast<size_t>(ranks), 0);
            for (size_t i = 0; i < local.size(); ++i) {
                int first, last;
                if (router.ranksOf(boxes[i].route, first, last))
                    for (int r = first; r <= last; ++r) ++count[size_t(r)];
            }
            for (int r = 0; r < ranks; ++r)
                if (r != self) sends[size_t(r)].reserve(count[size_t(r)] * sizeof(RenderTriangle));
            std::vector<char> mine(local.size(), 0);
            for (size_t i = 0; i < local.size(); ++i) {
                int first, last;
                if (!router.ranksOf(boxes[i].route, first, last)) continue;
                for (int r = first; r <= last; ++r) {
                    if (r == self) mine[i] = 1;
                    else appendTriangle(sends[size_t(r)], local[i]);
                }
            }
            // The faces this rank keeps are compacted in place (they keep their order).
            keepFaces(local, boxes, [&](size_t i) { return mine[i] != 0; });
        });
        tradeFaces(comm, std::move(sends), "receiving triangles", setup, width, height, local, boxes, me.bytesSent);
        lap(&PhaseSeconds::exchange);
    } else {
        // Groups finish after different numbers of levels (P = 3: sizes 1 and 2), so failures inside the
        // loop are agreed within the group, and the whole world agrees once every group is done.
        std::exception_ptr failure;
        try {
            Communicator group = comm;
            while (group.size() > 1) {
                const int p = group.size(), p0 = firstHalf(p), p1 = p - p0;
                RegionSplit s;
                if (region.empty()) {
                    s.firstPart = s.secondPart = Region{region.x0, region.y0, region.x0, region.y0};
                    lap(&PhaseSeconds::estimate);
                } else {
                    const auto hist = groupHistograms(group, boxes, region, true);
                    lap(&PhaseSeconds::estimate);
                    s = splitRegion(region, BandWork(hist.first, k), BandWork(hist.second, k), p0, p1);
                }
                const ForwardPlan plan = forwardPlan(p, group.rank());
                const Region mine = plan.firstHalf ? s.firstPart : s.secondPart;
                const Region other = plan.firstHalf ? s.secondPart : s.firstPart;
                lap(&PhaseSeconds::partition);
                // Store and forward: faces of the other part go to this level's partner(s), faces of this
                // rank's part stay (a face meeting both does both).
                std::vector<std::vector<char>> sends(static_cast<size_t>(p));
                group.collectively("forwarding triangles", [&] {
                    const ForwardRoute route = routeForward(plan, boxes, mine, other);
                    std::vector<size_t> count(static_cast<size_t>(p), 0);
                    for (int to : route.sendTo)
                        if (to >= 0) ++count[size_t(to)];
                    for (int to : plan.sendTo) sends[size_t(to)].reserve(count[size_t(to)] * sizeof(RenderTriangle));
                    for (size_t i = 0; i < local.size(); ++i)
                        if (route.sendTo[i] >= 0) appendTriangle(sends[size_t(route.sendTo[i])], local[i]);
                    keepFaces(local, boxes, [&](size_t i) { return route.stays[i] != 0; });
                });
                tradeFaces(group, std::move(sends), "receiving forwarded triangles", setup, width, height, local, boxes,
                           me.bytesSent);
                region = mine;
                group = group.split(plan.firstHalf ? 0 : 1);
                lap(&PhaseSeconds::exchange);
            }
        } catch (...) {
            failure = std::current_exception();
        }
        comm.agreeOnFailure(failure, "partitioning recursively");
    }
    me.region = region;
    me.trianglesReceived = local.size();
    me.estimatedCounts = regionCounts(estimateBoxes(boxes), region);
    me.estimatedWork = k.a * me.estimatedCounts[0] + k.b * me.estimatedCounts[1] + k.c * me.estimatedCounts[2];

    // Step 4: render this rank's region, then rank 0 assembles the frame.
    Image tile;
    comm.collectively("rendering", [&] {
        tile = Image(region.x1 - region.x0, region.y1 - region.y0);
        ScanlineOptions options;
        options.terminationTransmittance = frame.terminationTransmittance;
        options.threads = rankThreads;
        const ScanlineRenderer renderer(*camera, *integrator, frame.cellData, frame.sceneRadius, options);
        // The bounds of the work estimate, from `setup` (the same camera and scene radius): computed once.
        TETSCAN_CHECK(boxes.size() == local.size());
        me.render = renderer.renderTile(local, region, tile, showProgress && self == 0,
                                        [&](size_t i) { return boundsOf(boxes[i]); });
    });
    std::vector<RenderTriangle>().swap(local);
    std::vector<FaceBoxes>().swap(boxes);
    lap(&PhaseSeconds::render);

    ParallelResult result;
    {
        std::vector<char> tileBytes;
        comm.collectively("sending the image tile", [&] {
            tileBytes.resize(tile.rgba.size() * sizeof(float));
            if (!tileBytes.empty()) std::memcpy(tileBytes.data(), tile.rgba.data(), tileBytes.size());
            tile = Image();
        });
        std::vector<char> regionBytes(sizeof(Region));
        std::memcpy(regionBytes.data(), &region, sizeof(Region));
        const std::vector<std::vector<char>> regions = comm.gather(std::move(regionBytes), 0);
        const std::vector<std::vector<char>> tiles = comm.gather(std::move(tileBytes), 0);
        comm.collectively("assembling the image", [&] {
            if (self != 0) return;
            result.image = Image(width, height);
            for (int r = 0; r < ranks; ++r) {
                Region g;
                TETSCAN_CHECK(regions[size_t(r)].size() == sizeof(Region));
                std::memcpy(&g, regions[size_t(r)].data(), sizeof(Region));
                if (g.empty()) continue;
                const size_t rowFloats = size_t(g.x1 - g.x0) * 4;
                TETSCAN_CHECK(tiles[size_t(r)].size() == rowFloats * size_t(g.y1 - g.y0) * sizeof(float));
                const float *src = reinterpret_cast<const float *>(tiles[size_t(r)].data());
                for (int y = g.y0; y < g.y1; ++y)
                    std::memcpy(result.image.pixel(g.x0, y), src + size_t(y - g.y0) * rowFloats,
                                rowFloats * sizeof(float));
            }
        });
    }
    lap(&PhaseSeconds::gather);

    static_assert(std::is_trivially_copyable<RankReport>::value, "reports travel as bytes");
    std::vector<char> reportBytes(sizeof(RankReport));
    std::memcpy(reportBytes.data(), &me, sizeof(RankReport));
    const std::vector<std::vector<char>> reports = comm.gather(std::move(reportBytes), 0);
    if (self == 0)
        for (const std::vector<char> &b : reports) {
            TETSCAN_CHECK(b.size() == sizeof(RankReport));
            RankReport r;
            std::memcpy(&r, b.data(), sizeof(RankReport));
            result.ranks.push_back(r);
        }
    return result;
}

} // namespace tetscan

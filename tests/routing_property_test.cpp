// Border replication (issue 6, "Properties"; paper section 3, step 3): for random faces (slivers, sub-pixel,
// edges through pixel centres, clipped by the near plane) and random partitions of both schemes with P from 1
// to 64, every region's rank holds every face covering a pixel centre of its region, by the renderer's own
// coverage rule (ScreenTriangle::rowSpan); and the recursive scheme's store-and-forward, simulated level by
// level with the same pure functions renderParallel uses (routeForward, forwardPlan, splitRegion on group
// sums), delivers to each rank the same multiset of faces as a direct exchange. See docs/testing.md.
#include "property_support.h"

#include <gtest/gtest.h>

#include <memory>

#include <algorithm>

namespace tetscan {
namespace {

using test::drawScreenCase;
using test::drawTriangle;
using test::FaceBoxList;
using test::Routing;

// Every pixel of [0, w) x [0, h) in exactly one region and every region well formed inside the image:
// pairwise disjoint with areas summing to w * h (no per-pixel array, so 4096-wide images stay cheap).
void assertExactCover(const std::vector<Region> &regions, int w, int h) {
    long long area = 0;
    for (const Region &r : regions) {
        RC_ASSERT(0 <= r.x0);
        RC_ASSERT(r.x0 <= r.x1);
        RC_ASSERT(r.x1 <= w);
        RC_ASSERT(0 <= r.y0);
        RC_ASSERT(r.y0 <= r.y1);
        RC_ASSERT(r.y1 <= h);
        area += r.pixelCount();
    }
    RC_ASSERT(area == (long long)w * h);
    for (size_t a = 0; a < regions.size(); ++a)
        for (size_t b = a + 1; b < regions.size(); ++b) {
            const Region &p = regions[a], &q = regions[b];
            RC_ASSERT(p.empty() || q.empty() || p.x1 <= q.x0 || q.x1 <= p.x0 || p.y1 <= q.y0 || q.y1 <= p.y0);
        }
}

WorkCoefficients drawCoefficients() {
    // Triangle cost always positive (the partitioners need some work to split); span and pixel costs may be 0.
    return WorkCoefficients{double(*rc::gen::inRange(1, 5)), double(*rc::gen::inRange(0, 5)),
                            double(*rc::gen::inRange(0, 5)) / 4};
}

struct FaceSet {
    test::ScreenCase screen;
    std::vector<RenderTriangle> tris;
};

bool holds(const std::vector<uint32_t> &sortedFaces, uint32_t face) {
    return std::binary_search(sortedFaces.begin(), sortedFaces.end(), face);
}

// The property: every face with a covered pixel centre in a region is held by that region's rank.
void assertReplication(const TriangleSetup &setup, const std::vector<RenderTriangle> &tris, const Routing &routing) {
    for (uint32_t f = 0; f < tris.size(); ++f) {
        ScreenTriangle st;
        const bool setUp = setup.setup(tris[f], st);
        for (size_t rank = 0; rank < routing.regions.size(); ++rank) {
            const Region &r = routing.regions[rank];
            if (r.empty()) {
                RC_ASSERT(routing.faces[rank].empty());
                continue;
            }
            for (int j = r.y0; setUp && j < r.y1; ++j) {
                    int first, last;
                    if (st.rowSpan(j, r.x0, r.x1, first, last)) {
                        RC_ASSERT(first >= r.x0);
                        RC_ASSERT(last < r.x1);
                        if (!holds(routing.faces[rank], f)) {
                            RC_FAIL("rank " + std::to_string(rank) + " region [" + std::to_string(r.x0) + ", " +
                                    std::to_string(r.y0) + ", " + std::to_string(r.x1) + ", " + std::to_string(r.y1) +
                                    ") lacks face " + std::to_string(f) + " covering pixel (" + std::to_string(first) +
                                    ", " + std::to_string(j) + ")");
                        }
                    }
                }
        }
    }
}

// A screen, up to 40 random faces seen by its camera, a rank count 1..64 and work coefficients: what both
// border-replication properties draw.
struct RoutingCase {
    test::ScreenCase screen;
    std::unique_ptr<Camera> camera;
    std::unique_ptr<TriangleSetup> setup;
    std::vector<RenderTriangle> tris;
    int parts = 1;
    WorkCoefficients k;
};

RoutingCase drawRoutingCase() {
    RoutingCase c;
    c.screen = drawScreenCase(96, 64);
    c.camera = std::make_unique<Camera>(c.screen.view, c.screen.width, c.screen.height);
    c.setup = std::make_unique<TriangleSetup>(*c.camera, c.screen.sceneRadius);
    const int count = *rc::gen::inRange(1, 40);
    for (int f = 0; f < count; ++f) c.tris.push_back(drawTriangle(c.screen, *c.camera, uint32_t(f)));
    c.parts = *rc::gen::inRange(1, 65);
    c.k = drawCoefficients();
    return c;
}

TETSCAN_PROP(BorderReplication, EveryRankHoldsEveryFaceCoveringItsRegion, 1000) {
    const RoutingCase c = drawRoutingCase();
    const test::ScreenCase &screen = c.screen;
    const TriangleSetup &setup = *c.setup;
    const std::vector<RenderTriangle> &tris = c.tris;
    const int parts = c.parts;
    const WorkCoefficients &k = c.k;
    const FaceBoxList faces = test::faceBoxesOf(setup, tris, screen.width, screen.height);
    for (const Scheme scheme : {Scheme::Horizontal, Scheme::Recursive}) {
        const std::vector<Region> regions = test::partitionOf(scheme, faces, screen.width, screen.height, parts, k);
        RC_ASSERT(int(regions.size()) == parts);
        assertExactCover(regions, screen.width, screen.height);
        const Routing direct = test::routeDirect(scheme, faces, regions, screen.height);
        assertReplication(setup, tris, direct);
        if (scheme == Scheme::Horizontal) {
            // The band router gives exactly the ranks whose band the routing box meets.
            const Routing byBox = test::routeDirect(Scheme::Recursive, faces, regions, screen.height);
            RC_ASSERT(byBox.faces == direct.faces);
        }
    }
    RC_CLASSIFY(parts > screen.height, "P > height");
}

TETSCAN_PROP(BorderReplication, StoreAndForwardDeliversTheDirectExchangesMultisets, 1000) {
    const RoutingCase c = drawRoutingCase();
    const test::ScreenCase &screen = c.screen;
    const TriangleSetup &setup = *c.setup;
    const std::vector<RenderTriangle> &tris = c.tris;
    const int parts = c.parts;
    const WorkCoefficients &k = c.k;
    // Step 1 hands out contiguous blocks; any assignment must work, so each face gets a random first owner.
    std::vector<int> owner;
    for (int f = 0; f < int(tris.size()); ++f) owner.push_back(*rc::gen::inRange(0, parts));
    const FaceBoxList faces = test::faceBoxesOf(setup, tris, screen.width, screen.height);
    Routing forwarded = test::routeStoreAndForward(faces, owner, screen.width, screen.height, parts, k);
    // The group sums of the distributed histograms give the same partition as the global histograms.
    const std::vector<Region> regions = test::partitionOf(Scheme::Recursive, faces, screen.width, screen.height, parts, k);
    RC_ASSERT(int(forwarded.regions.size()) == parts);
    for (int r = 0; r < parts; ++r) {
        const Region &a = forwarded.regions[size_t(r)], &b = regions[size_t(r)];
        RC_ASSERT(a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1);
    }
    // Sorted, the lists compare as multisets: a face forwarded twice to one rank would show as a duplicate.
    test::sortEach(forwarded);
    const Routing direct = test::routeDirect(Scheme::Recursive, faces, regions, screen.height);
    for (int r = 0; r < parts; ++r) RC_ASSERT(forwarded.faces[size_t(r)] == direct.faces[size_t(r)]);
    RC_CLASSIFY(parts % 2 == 1, "odd P");
}

// The ground truth above is rowSpan; it must be exactly the exact per-centre rule `covers`, for any column window.
TETSCAN_PROP(Coverage, RowSpanIsExactlyTheCoveredPixelCentres, 1000) {
    const test::ScreenCase screen = drawScreenCase(48, 32);
    const Camera camera(screen.view, screen.width, screen.height);
    const TriangleSetup setup(camera, screen.sceneRadius);
    const RenderTriangle tri = drawTriangle(screen, camera, 0);
    const int colBegin = *rc::gen::inRange(0, screen.width);
    const int colEnd = *rc::gen::inRange(colBegin + 1, screen.width + 1);
    ScreenTriangle st;
    if (!setup.setup(tri, st)) return;
    for (int j = 0; j < screen.height; ++j) {
        int first = 0, last = -1;
        const bool any = st.rowSpan(j, colBegin, colEnd, first, last);
        for (int i = colBegin; i < colEnd; ++i) {
            const bool inSpan = any && first <= i && i <= last;
            RC_ASSERT(inSpan == st.covers(i + 0.5, j + 0.5));
        }
    }
}

} // namespace
} // namespace tetscan

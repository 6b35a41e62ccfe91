// The partitioners (paper sections 3.2, 3.3) as pure functions: exact coverage of the screen, optimal
// bottleneck for horizontal bands, and the work model's band counts, as RapidCheck properties and literals.
#include "parallel/partition.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>

namespace tetscan {
namespace {

// Every pixel of [0, w) x [0, h) in exactly one region, all regions inside the image.
void expectExactCover(const std::vector<Region> &regions, int w, int h) {
    std::vector<int> hits(size_t(w) * size_t(h), 0);
    for (const Region &r : regions) {
        if (r.empty()) continue;
        RC_ASSERT(r.x0 >= 0);
        RC_ASSERT(r.y0 >= 0);
        RC_ASSERT(r.x1 <= w);
        RC_ASSERT(r.y1 <= h);
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x) ++hits[size_t(y) * size_t(w) + size_t(x)];
    }
    for (int c : hits) RC_ASSERT(c == 1);
}

// A histogram with only per-unit work per row (additive work), from a list of row weights.
AxisHistogram rowWeights(const std::vector<double> &w) {
    AxisHistogram h(int(w.size()));
    for (size_t y = 0; y < w.size(); ++y) h.perUnit[2][y] = w[y];
    return h;
}

// Brute-force optimal bottleneck of `parts` bands over additive row work (dynamic programming).
double bruteBottleneck(const std::vector<double> &w, int parts) {
    const size_t n = w.size();
    std::vector<double> prefix(n + 1, 0);
    for (size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + w[i];
    std::vector<double> best(n + 1, INFINITY);
    best[0] = 0;
    for (int p = 0; p < parts; ++p) {
        std::vector<double> next(n + 1, INFINITY);
        for (size_t j = 0; j <= n; ++j)
            for (size_t i = 0; i <= j; ++i) next[j] = std::min(next[j], std::max(best[i], prefix[j] - prefix[i]));
        best = next;
    }
    return best[n];
}

rc::Gen<std::vector<double>> rowWork(int maxRows) {
    // Zeros and spikes as well as ordinary values.
    return rc::gen::mapcat(rc::gen::inRange(1, maxRows + 1), [](int n) {
        return rc::gen::container<std::vector<double>>(
            size_t(n), rc::gen::oneOf(rc::gen::just(0.0), rc::gen::map(rc::gen::inRange(0, 100), [](int v) { return double(v); }),
                                      rc::gen::just(1e6)));
    });
}

RC_GTEST_PROP(HorizontalPartition, CoversScreenOnceWithOptimalBottleneck, ()) {
    const std::vector<double> w = *rowWork(40);
    const int parts = *rc::gen::inRange(1, 70);
    const int width = *rc::gen::inRange(1, 9);
    const int height = int(w.size());
    const BandWork bands(rowWeights(w), WorkCoefficients{1, 1, 1});
    const std::vector<Region> regions = horizontalPartition(bands, width, height, parts);
    RC_ASSERT(int(regions.size()) == parts);
    expectExactCover(regions, width, height);
    double worst = 0;
    for (const Region &r : regions) worst = std::max(worst, bands.work(r.y0, r.y1));
    const double optimum = bruteBottleneck(w, parts);
    RC_ASSERT(worst <= optimum * (1 + 1e-12) + 1e-9);
    // No band is empty while another holds more than one row (rows allow one band each).
    if (parts <= height)
        for (const Region &r : regions) RC_ASSERT(!r.empty());
}

RC_GTEST_PROP(RecursivePartition, CoversScreenOnceForAnyRankCount, ()) {
    const int width = *rc::gen::inRange(1, 60), height = *rc::gen::inRange(1, 60);
    const int parts = *rc::gen::inRange(1, 65);
    const std::vector<double> rw = *rc::gen::container<std::vector<double>>(size_t(height), rc::gen::map(rc::gen::inRange(0, 50), [](int v) { return double(v); }));
    const std::vector<double> cw = *rc::gen::container<std::vector<double>>(size_t(width), rc::gen::map(rc::gen::inRange(0, 50), [](int v) { return double(v); }));
    // Separable work density rw[y] * cw[x]: each region's histograms follow from it.
    auto source = [&](const Region &r) {
        AxisHistogram rows(r.y1 - r.y0), cols(r.x1 - r.x0);
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x) {
                rows.perUnit[2][size_t(y - r.y0)] += rw[size_t(y)] * cw[size_t(x)];
                cols.perUnit[2][size_t(x - r.x0)] += rw[size_t(y)] * cw[size_t(x)];
            }
        return std::make_pair(rows, cols);
    };
    const std::vector<Region> regions = recursivePartition(Region{0, 0, width, height}, parts, source, {1, 1, 1});
    RC_ASSERT(int(regions.size()) == parts);
    expectExactCover(regions, width, height);
}

// Image sizes from 1 up to 4096: small ones (so P > height is common), primes, odd ones, powers of two and
// their neighbours, and anything in between.
rc::Gen<int> imageSize() {
    return rc::gen::oneOf(rc::gen::inRange(1, 9), rc::gen::element(2, 3, 5, 7, 61, 127, 509, 1021, 2039, 4093),
                          rc::gen::element(255, 256, 257, 1023, 1024, 1025, 4095, 4096), rc::gen::inRange(1, 4097));
}

// A work field of screen boxes with zeros and spikes: empty stretches (no box at all), scattered boxes of any
// size, and a spike of up to 500 copies of one box (one pixel or one scanline with almost all the work).
std::vector<PixelBox> spikyBoxes(int width, int height) {
    std::vector<PixelBox> boxes;
    const int scattered = *rc::gen::inRange(0, 30);
    for (int b = 0; b < scattered; ++b) {
        const int x0 = *rc::gen::inRange(0, width), y0 = *rc::gen::inRange(0, height);
        boxes.push_back({x0, y0, *rc::gen::inRange(x0, width), *rc::gen::inRange(y0, height)});
    }
    if (*rc::gen::arbitrary<bool>()) {
        const int x = *rc::gen::inRange(0, width), y = *rc::gen::inRange(0, height);
        const PixelBox spike = *rc::gen::element(PixelBox{x, y, x, y}, PixelBox{0, y, width - 1, y}, PixelBox{x, 0, x, height - 1});
        boxes.insert(boxes.end(), size_t(*rc::gen::inRange(1, 501)), spike);
    }
    return boxes;
}

// Every pixel in exactly one region, checked without a per-pixel array (4096 x 4096 images): every region,
// empty or not, is a well-formed rectangle inside the image, the areas sum to the image's, and no two
// non-empty regions overlap.
void expectExactCoverByArea(const std::vector<Region> &regions, int w, int h) {
    long long area = 0;
    for (const Region &r : regions) {
        RC_ASSERT(0 <= r.x0 && r.x0 <= r.x1 && r.x1 <= w);
        RC_ASSERT(0 <= r.y0 && r.y0 <= r.y1 && r.y1 <= h);
        area += r.pixelCount();
    }
    RC_ASSERT(area == (long long)w * h);
    for (size_t a = 0; a < regions.size(); ++a)
        for (size_t b = a + 1; b < regions.size(); ++b) {
            const Region &p = regions[a], &q = regions[b];
            RC_ASSERT(p.empty() || q.empty() || p.x1 <= q.x0 || q.x1 <= p.x0 || p.y1 <= q.y0 || q.y1 <= p.y0);
        }
}

RC_GTEST_PROP(HorizontalPartition, LargeOddAndPrimeSizesWithZerosAndSpikes, ()) {
    const int width = *imageSize(), height = *imageSize(), parts = *rc::gen::inRange(1, 65);
    const WorkCoefficients k{double(*rc::gen::inRange(0, 3)), double(*rc::gen::inRange(0, 3)), double(*rc::gen::inRange(0, 3))};
    const BandWork rows(histogramOf(spikyBoxes(width, height), 0, 0, width, height, Axis::Rows), k);
    const std::vector<Region> regions = horizontalPartition(rows, width, height, parts);
    RC_ASSERT(int(regions.size()) == parts);
    expectExactCoverByArea(regions, width, height);
    // Bands of whole scanlines, top to bottom, consecutive; empty ones are defined as y0 == y1 == height
    // (at the bottom) and only when there are more parts than scanlines.
    int y = 0;
    for (const Region &r : regions) {
        RC_ASSERT(r.x0 == 0 && r.x1 == width && r.y0 == y);
        y = r.y1;
        if (r.empty()) {
            RC_ASSERT(r.y0 == height);
            RC_ASSERT(parts > height);
        }
    }
    RC_ASSERT(y == height);
    RC_CLASSIFY(parts > height, "P > height");
}

RC_GTEST_PROP(RecursivePartition, LargeOddAndPrimeSizesWithZerosAndSpikes, ()) {
    const int width = *imageSize(), height = *imageSize(), parts = *rc::gen::inRange(1, 65);
    const WorkCoefficients k{double(*rc::gen::inRange(0, 3)), double(*rc::gen::inRange(0, 3)), double(*rc::gen::inRange(0, 3))};
    const std::vector<PixelBox> boxes = spikyBoxes(width, height);
    auto source = [&](const Region &r) {
        return std::make_pair(histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Rows),
                              histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Columns));
    };
    const std::vector<Region> regions = recursivePartition(Region{0, 0, width, height}, parts, source, k);
    RC_ASSERT(int(regions.size()) == parts);
    expectExactCoverByArea(regions, width, height);
    // Empty regions (checked above to be zero-area rectangles inside the image, like the others) occur when a
    // best-balancing cut leaves a part no pixel, or the region is a single pixel.
    int empty = 0;
    for (const Region &r : regions) empty += r.empty() ? 1 : 0;
    RC_CLASSIFY(empty > 0, "some regions empty");
    RC_CLASSIFY(parts > height, "P > height");
}

TEST(BandWork, CountsTrianglesSpansAndPixelsOfBoundingBoxes) {
    // Two boxes: rows 1..3 x columns 0..4 and rows 2..2 x columns 3..3.
    const std::vector<PixelBox> boxes = {{0, 1, 4, 3}, {3, 2, 3, 2}};
    const BandWork rows(histogramOf(boxes, 0, 0, 8, 6, Axis::Rows), {1, 1, 1});
    EXPECT_EQ(rows.counts(0, 6), (std::array<double, 3>{2, 4, 16}));
    EXPECT_EQ(rows.counts(0, 2), (std::array<double, 3>{1, 1, 5}));  // only row 1 of the first box
    EXPECT_EQ(rows.counts(2, 3), (std::array<double, 3>{2, 2, 6}));
    EXPECT_EQ(rows.counts(4, 6), (std::array<double, 3>{0, 0, 0}));
    const BandWork cols(histogramOf(boxes, 0, 0, 8, 6, Axis::Columns), {1, 1, 1});
    EXPECT_EQ(cols.counts(0, 8), (std::array<double, 3>{2, 4, 16}));
    // A vertical band through column 3 meets both: all their spans (bounding-box rows) count.
    EXPECT_EQ(cols.counts(3, 4), (std::array<double, 3>{2, 4, 4}));
    EXPECT_EQ(cols.work(3, 4), 10.0);
}

TEST(HorizontalPartition, MoreRanksThanScanlinesLeavesDefinedEmptyRegions) {
    const BandWork bands(rowWeights({3, 1, 4}), {1, 1, 1});
    const std::vector<Region> regions = horizontalPartition(bands, 5, 3, 7);
    ASSERT_EQ(regions.size(), 7u);
    EXPECT_EQ(regions[0].y1 - regions[0].y0, 1);
    EXPECT_EQ(regions[2].y1, 3);
    for (size_t k = 3; k < 7; ++k) {
        EXPECT_TRUE(regions[k].empty());
        EXPECT_EQ(regions[k].y0, 3);
    }
}

TEST(HorizontalPartition, AllWorkInOneScanline) {
    std::vector<double> w(100, 0.0);
    w[42] = 1000;
    const BandWork bands(rowWeights(w), {1, 1, 1});
    const std::vector<Region> regions = horizontalPartition(bands, 10, 100, 4);
    int holder = 0;
    for (const Region &r : regions) holder += (r.y0 <= 42 && 42 < r.y1) ? 1 : 0;
    EXPECT_EQ(holder, 1);
    for (const Region &r : regions) EXPECT_FALSE(r.empty());
}

} // namespace
} // namespace tetscan

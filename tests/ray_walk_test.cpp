// The ray walk (src/render/ray_walk.h): its segments, chain and tie flags on hand-made crossings (a convex chain,
// a gap in a non-convex mesh, an eye inside, cell data, a broken chain, a tie).
#include "render/ray_walk.h"

#include <gtest/gtest.h>
#include <vector>

namespace tetscan {
namespace {

// A pixel's crossings with the spans and fields they refer to: crossing k is span k, whose field here is
// fields[k] (fieldAt[offset] with the span's offset k).
struct Pixel {
    std::vector<SpanInRow> spans;
    std::vector<SpanTopology> topology;
    std::vector<double> fields;
    std::vector<Crossing> z;
    RayWalkInput input(double u, double scale, bool eyeInside, bool cellData) const {
        return RayWalkInput{spans.data(), topology.data(), fields.data(), u, scale, eyeInside, cellData};
    }
};

// Crossings at depths t[k] of faces between tets chain[k] -> chain[k + 1] (kOutside for the outside).
Pixel chainPixel(const std::vector<double> &t, const std::vector<int32_t> &chain) {
    Pixel p;
    for (size_t k = 0; k < t.size(); ++k) {
        p.spans.push_back(SpanInRow{int32_t(k), 100, chain[k], chain[k + 1]});
        p.topology.push_back(SpanTopology{0.5, 0.25, 10.0 + chain[k], 10.0 + chain[k + 1], 0});
        p.fields.push_back(2.0 * double(k) + 1.0);
        p.z.push_back(Crossing{t[k], uint32_t(k), uint32_t(k)});
    }
    return p;
}

struct Walked {
    RayWalk walk;
    std::vector<RaySegment> segments;
};
Walked walk(const Pixel &p, const RayWalkInput &in) {
    Walked w;
    w.segments.assign(p.z.size() + 1, RaySegment{-7, -7, -7});
    w.walk = walkRay(p.z.data(), p.z.size(), in, w.segments.data());
    // Nothing past the segments it reports is written.
    for (size_t k = w.walk.segments; k < w.segments.size(); ++k) EXPECT_EQ(w.segments[k].length, -7) << k;
    w.segments.resize(w.walk.segments);
    return w;
}

void expectSegment(const RaySegment &seg, double sFront, double sBack, double length) {
    EXPECT_EQ(seg.sFront, sFront);
    EXPECT_EQ(seg.sBack, sBack);
    EXPECT_EQ(seg.length, length);
}

TEST(RayWalk, AConvexChainGivesOneSegmentPerTetBetweenItsBoundaryFaces) {
    // Outside -> 4 -> 7 -> 9 -> outside: three segments, between crossings 0-1, 1-2, 2-3.
    const Pixel p = chainPixel({1.0, 1.5, 2.25, 4.0}, {kOutside, 4, 7, 9, kOutside});
    const Walked w = walk(p, p.input(0.1, 2.0, false, false));
    EXPECT_EQ(w.walk.start, kOutside);
    EXPECT_TRUE(w.walk.ordered);
    EXPECT_FALSE(w.walk.tie);
    ASSERT_EQ(w.segments.size(), 3u);
    expectSegment(w.segments[0], 1.0, 3.0, 1.0);
    expectSegment(w.segments[1], 3.0, 5.0, 1.5);
    expectSegment(w.segments[2], 5.0, 7.0, 3.5);
}

TEST(RayWalk, AGapBetweenTwoBoundaryFacesContributesNothing) {
    // Outside -> 4 -> outside (a gap) -> 5 -> outside: segments 0-1 and 2-3 only.
    const Pixel p = chainPixel({1.0, 2.0, 3.0, 4.0}, {kOutside, 4, kOutside, 5, kOutside});
    const Walked w = walk(p, p.input(0.0, 1.0, false, false));
    EXPECT_TRUE(w.walk.ordered);
    ASSERT_EQ(w.segments.size(), 2u);
    expectSegment(w.segments[0], 1.0, 3.0, 1.0);
    expectSegment(w.segments[1], 5.0, 7.0, 1.0);
}

TEST(RayWalk, AnEyeInsideStartsWithTheSegmentFromTheEyeInItsTet) {
    // The eye in tet 3: a segment from t = 0, whose front scalar is extrapolated with the tet's gradient
    // (fromRow + fromPerU u = 0.5 + 0.25 * 2 = 1 per unit of t), then 3 -> 6 -> outside.
    const Pixel p = chainPixel({0.5, 2.0}, {3, 6, kOutside});
    const Walked w = walk(p, p.input(2.0, 1.0, true, false));
    EXPECT_EQ(w.walk.start, 3);
    EXPECT_TRUE(w.walk.ordered);
    ASSERT_EQ(w.segments.size(), 2u);
    expectSegment(w.segments[0], 0.5, 1.0, 0.5);
    expectSegment(w.segments[1], 1.0, 3.0, 1.5);
}

TEST(RayWalk, CellDataTakesEachSegmentsValueFromTheTetItCrosses) {
    const Pixel p = chainPixel({1.0, 2.0, 3.0}, {kOutside, 4, 7, kOutside});
    const Walked w = walk(p, p.input(0.0, 1.0, false, true));
    ASSERT_EQ(w.segments.size(), 2u);
    expectSegment(w.segments[0], 14.0, 14.0, 1.0);
    expectSegment(w.segments[1], 17.0, 17.0, 1.0);
}

TEST(RayWalk, ABrokenChainAndATieAreReported) {
    const Pixel whole = chainPixel({1.0, 2.0, 3.0}, {kOutside, 4, 7, kOutside});
    EXPECT_TRUE(walk(whole, whole.input(0.0, 1.0, false, false)).walk.ordered);
    EXPECT_FALSE(walk(whole, whole.input(0.0, 1.0, false, false)).walk.tie);
    // 4 -> 7, then a face from 8: not the tet the ray is in.
    Pixel broken = whole;
    broken.spans[2].fromTet = 8;
    EXPECT_FALSE(walk(broken, broken.input(0.0, 1.0, false, false)).walk.ordered);
    // Two crossings 1e-12 apart: within the tie tolerance.
    const Pixel tied = chainPixel({1.0, 2.0, 2.0 + 1e-12, 3.0}, {kOutside, 4, 7, 9, kOutside});
    const Walked w = walk(tied, tied.input(0.0, 1.0, false, false));
    EXPECT_TRUE(w.walk.tie);
    EXPECT_TRUE(w.walk.ordered);
}

TEST(RayWalk, ACrossingBehindItsSuccessorGivesASegmentOfLengthZero) {
    // Rounding may put a crossing a hair behind the next one (within the tie tolerance): no negative length.
    const Pixel p = chainPixel({1.0, 2.0, 2.0 - 1e-12, 3.0}, {kOutside, 4, 7, 9, kOutside});
    const Walked w = walk(p, p.input(0.0, 1.0, false, false));
    ASSERT_EQ(w.segments.size(), 3u);
    EXPECT_EQ(w.segments[1].length, 0.0);
    EXPECT_TRUE(w.walk.tie);
}

} // namespace
} // namespace tetscan

// The z-list's order and sorts (src/render/z_list.h): sortCrossings and insertSorted give the (depth, face id)
// order of std::sort whatever the input order, by insertion (short lists) and by merging runs (longer ones); ties
// in depth are broken by the face id.
#include "render/z_list.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace tetscan {
namespace {

// n crossings with distinct face ids 0 .. n - 1 and depths from a few values (so that ties occur), in an
// order drawn by RapidCheck: shuffled, sorted with a few swaps, or reversed.
std::vector<Crossing> drawCrossings(size_t n) {
    const int depthValues = *rc::gen::inRange(1, 8);
    std::vector<Crossing> z(n);
    for (size_t k = 0; k < n; ++k)
        z[k] = Crossing{0.25 * *rc::gen::inRange(0, depthValues), uint32_t(k), uint32_t(n - k)};
    const int order = *rc::gen::inRange(0, 3);
    if (order == 0) {
        const auto permutation = *rc::gen::unique<std::vector<size_t>>(n, rc::gen::inRange<size_t>(0, n));
        std::vector<Crossing> shuffled(n);
        for (size_t k = 0; k < n; ++k) shuffled[k] = z[permutation[k]];
        z = shuffled;
    } else {
        std::sort(z.begin(), z.end(), crossingBefore);
        if (order == 1) {
            const int swaps = *rc::gen::inRange(0, 4);
            for (int s = 0; s < swaps && n > 1; ++s)
                std::swap(z[*rc::gen::inRange<size_t>(0, n)], z[*rc::gen::inRange<size_t>(0, n)]);
        } else {
            std::reverse(z.begin(), z.end());
        }
    }
    return z;
}

// sortCrossings with scratch of its own.
void sortWithScratch(std::vector<Crossing> &z) {
    std::vector<Crossing> scratch(z.size());
    std::vector<uint32_t> runs(z.size());
    sortCrossings(z.data(), z.size(), scratch.data(), runs.data());
}

bool sameCrossings(const std::vector<Crossing> &a, const std::vector<Crossing> &b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const Crossing &x, const Crossing &y) {
        return x.t == y.t && x.faceId == y.faceId && x.span == y.span;
    });
}

RC_GTEST_PROP(ZList, SortCrossingsGivesTheStrictOrderOfStdSort, ()) {
    const size_t n = *rc::gen::inRange<size_t>(0, 400);
    std::vector<Crossing> z = drawCrossings(n);
    std::vector<Crossing> expected = z;
    std::sort(expected.begin(), expected.end(), crossingBefore);
    sortWithScratch(z);
    RC_ASSERT(sameCrossings(z, expected));
}

RC_GTEST_PROP(ZList, InsertSortedKeepsTheListSorted, ()) {
    const size_t n = *rc::gen::inRange<size_t>(1, 200);
    const std::vector<Crossing> drawn = drawCrossings(n);
    std::vector<Crossing> z(n);
    for (size_t k = 0; k < n; ++k) insertSorted(z.data(), k, drawn[k]);
    std::vector<Crossing> expected = drawn;
    std::sort(expected.begin(), expected.end(), crossingBefore);
    RC_ASSERT(sameCrossings(z, expected));
}

// Both of sortCrossings' ways are taken (insertion below kMergeSortFrom, natural merge sort from it) on lists in
// the worst order for each, reversed, and in runs: one crossing per run (reversed), runs of 2 and 5, an odd number
// of runs (a run copied on its own in a pass), and runs whose crossings interleave with every other run's.
TEST(ZList, ReversedAndRunListsOnBothSidesOfTheMergeThresholdAreSorted) {
    static_assert(kMergeSortFrom == 32, "the sizes below straddle the threshold");
    for (size_t n : {size_t(2), size_t(31), size_t(32), size_t(33), size_t(65), size_t(1000)}) {
        for (size_t runLength : {size_t(1), size_t(2), size_t(5), n}) {
            // Run q holds depths q, q + runs, q + 2 runs, ... (interleaved with the others), in order within it;
            // runLength 1 gives the reversed list (every depth its own run, in descending order).
            const size_t runs = (n + runLength - 1) / runLength;
            std::vector<Crossing> z;
            for (size_t q = runs; q-- > 0;)
                for (size_t k = 0; k < runLength && q * runLength + k < n; ++k)
                    z.push_back(Crossing{double(q + k * runs), uint32_t(z.size()), 0});
            std::vector<Crossing> expected = z;
            std::sort(expected.begin(), expected.end(), crossingBefore);
            sortWithScratch(z);
            EXPECT_TRUE(sameCrossings(z, expected)) << "n = " << n << ", runs of " << runLength;
        }
    }
}

TEST(ZList, EqualDepthsAreOrderedByFaceId) {
    std::vector<Crossing> z = {{1.0, 7, 0}, {0.5, 9, 1}, {1.0, 3, 2}, {0.5, 2, 3}};
    sortWithScratch(z);
    const uint32_t ids[] = {2, 9, 3, 7};
    for (size_t k = 0; k < z.size(); ++k) EXPECT_EQ(z[k].faceId, ids[k]) << "position " << k;
}

// repairTies: crossings within kTieTolerance of each other are put in chain order. The tets on either side of
// each crossing's face, by span: span k leaves tet from[k] for tet to[k] (-1 outside).
struct TestSpan {
    int32_t fromTet, toTet;
};

TEST(ZList, TieRepairPutsNearlySimultaneousCrossingsInChainOrder) {
    // A ray out -> 0 -> 1 -> out, its middle crossings 1e-12 apart in the wrong order.
    const TestSpan spans[] = {{-1, 0}, {0, 1}, {1, -1}};
    std::vector<Crossing> z = {{1.0, 10, 0}, {2.0, 11, 2}, {2.0 + 1e-12, 12, 1}};
    repairTies(z.data(), z.size(), spans, -1);
    EXPECT_EQ(z[1].span, 1u);
    EXPECT_EQ(z[2].span, 2u);
    // Beyond the tolerance the sorted order stands, even against the chain.
    std::vector<Crossing> apart = {{1.0, 10, 0}, {2.0, 11, 2}, {2.0 + 1e-6, 12, 1}};
    repairTies(apart.data(), apart.size(), spans, -1);
    EXPECT_EQ(apart[1].span, 2u);
}

// A group is a run of crossings each within the tolerance of the one before it: here the swapped pair (the
// crossings into tet 2 and into tet 3) lies 0.5e-9 apart, but its second crossing is more than kTieTolerance
// (t + 1) = 2e-9 past the group's first, at t = 1. A group measured from its first crossing would end between
// them and leave the chain broken.
TEST(ZList, TieGroupsChainSoThatASwappedPairIsNeverSplit) {
    const TestSpan spans[] = {{-1, 1}, {1, 2}, {2, 3}, {3, -1}};
    std::vector<Crossing> z = {{1.0, 20, 0}, {1.0 + 1.8e-9, 21, 2}, {1.0 + 2.3e-9, 22, 1}, {5.0, 23, 3}};
    ASSERT_GT(z[2].t, z[0].t + kTieTolerance * (z[0].t + 1.0));
    ASSERT_LE(z[2].t, z[1].t + kTieTolerance * (z[1].t + 1.0));
    repairTies(z.data(), z.size(), spans, -1);
    for (size_t k = 0; k + 1 < z.size(); ++k)
        EXPECT_EQ(spans[z[k].span].toTet, spans[z[k + 1].span].fromTet) << "between positions " << k << " and " << k + 1;
}

} // namespace
} // namespace tetscan

// RowRange (src/render/row_range.h): the owner claims a strip's rows in order, a split hands the back of the
// range to another thread, and however the two interleave every row is claimed exactly once; halfOfWork cuts
// the unclaimed rows where half of their estimated work lies on each side.
#include "render/row_range.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

namespace tetscan {
namespace {

TEST(RowRange, ClaimsTheRowsInOrderThenReportsDone) {
    RowRange rows(3, 7);
    for (int expected : {3, 4, 5, 6}) EXPECT_EQ(rows.claim(), expected);
    EXPECT_EQ(rows.claim(), -1);
    EXPECT_EQ(rows.claim(), -1);
    RowRange empty(5, 5);
    EXPECT_EQ(empty.claim(), -1);
}

TEST(RowRange, SplitGivesTheBackAndTheOwnerKeepsTheFront) {
    RowRange rows(10, 20);
    EXPECT_EQ(rows.claim(), 10);
    int from = 0, to = 0;
    // The cut sees the unclaimed rows [11, 20).
    ASSERT_TRUE(rows.split([](int next, int end) { EXPECT_EQ(next, 11); EXPECT_EQ(end, 20); return 15; }, from, to));
    EXPECT_EQ(from, 15);
    EXPECT_EQ(to, 20);
    for (int expected : {11, 12, 13, 14}) EXPECT_EQ(rows.claim(), expected);
    EXPECT_EQ(rows.claim(), -1);
}

TEST(RowRange, CutsOutsideTheUnclaimedRowsLeaveTheRangeAlone) {
    RowRange rows(0, 4);
    EXPECT_EQ(rows.claim(), 0);
    int from = -7, to = -7;
    for (int cut : {0, 1, 4, 9, -1}) {
        EXPECT_FALSE(rows.split([cut](int, int) { return cut; }, from, to)) << "cut at " << cut;
        EXPECT_EQ(from, -7);
    }
    int next = 0, end = 0;
    rows.peek(next, end);
    EXPECT_EQ(next, 1);
    EXPECT_EQ(end, 4);
    for (int expected : {1, 2, 3}) EXPECT_EQ(rows.claim(), expected);
}

// An owner claiming rows while three threads keep splitting the back half off its range (and render their
// pieces, splitting those in turn): each row is claimed once. The splits are spread over the owner's run (each
// thief waits for the owner to claim more rows before its next split), so that they race with its claims.
TEST(RowRange, ConcurrentClaimsAndSplitsClaimEveryRowOnce) {
    constexpr int kRows = 400000;
    std::vector<std::atomic<int>> claimed(kRows);
    for (auto &c : claimed) c.store(0);
    std::atomic<int> ownerClaims{0};
    auto halfOf = [](int next, int end) { return end - next >= 2 ? next + (end - next) / 2 : next; };
    auto render = [&](RowRange &range, bool isOwner) {
        for (int row; (row = range.claim()) >= 0;) {
            claimed[size_t(row)].fetch_add(1);
            if (isOwner) ownerClaims.fetch_add(1);
        }
    };
    RowRange owner(0, kRows);
    std::atomic<int> splits{0};
    std::atomic<bool> ownerDone{false};
    std::vector<std::thread> thieves;
    for (int t = 0; t < 3; ++t)
        thieves.emplace_back([&, t] {
            for (int attempt = 0; attempt < 12 && !ownerDone.load(); ++attempt) {
                const int waitFor = 100 * (3 * attempt + t + 1);
                while (ownerClaims.load() < waitFor && !ownerDone.load()) std::this_thread::yield();
                int from, to;
                if (!owner.split(halfOf, from, to)) continue;
                splits.fetch_add(1);
                RowRange piece(from, to);
                int subFrom, subTo;
                if (piece.split(halfOf, subFrom, subTo)) { // the back of the piece, claimed after the front
                    RowRange back(subFrom, subTo);
                    render(piece, false);
                    render(back, false);
                } else {
                    render(piece, false);
                }
            }
        });
    render(owner, true);
    ownerDone.store(true);
    for (std::thread &t : thieves) t.join();
    EXPECT_GT(splits.load(), 0);
    for (int row = 0; row < kRows; ++row) ASSERT_EQ(claimed[size_t(row)].load(), 1) << "row " << row;
}

// Prefix sums of per-row work: workBefore[r] = work of rows first .. first + r - 1.
std::vector<double> prefixOf(const std::vector<double> &rowWork) {
    std::vector<double> before(rowWork.size() + 1, 0.0);
    for (size_t r = 0; r < rowWork.size(); ++r) before[r + 1] = before[r] + rowWork[r];
    return before;
}

TEST(HalfOfWork, CutsUniformRowsInTheMiddle) {
    const std::vector<double> before = prefixOf(std::vector<double>(10, 1.0)); // rows 100 .. 109
    EXPECT_EQ(halfOfWork(before, 100, 100, 110, 4), 105);
    EXPECT_EQ(halfOfWork(before, 100, 104, 110, 4), 107); // rows 104 .. 109 left: 3 and 3
}

TEST(HalfOfWork, FollowsTheWorkNotTheRowCount) {
    // Rows 0 .. 7; the last two hold almost all of the work.
    const std::vector<double> before = prefixOf({1, 1, 1, 1, 1, 1, 50, 50});
    EXPECT_EQ(halfOfWork(before, 0, 0, 8, 4), 7); // rows 0 .. 6 hold 56 of 106: the owner keeps them
    // Front-heavy: the cut comes right after the heavy row.
    const std::vector<double> front = prefixOf({90, 1, 1, 1, 1, 1});
    EXPECT_EQ(halfOfWork(front, 0, 0, 6, 4), 1);
}

TEST(HalfOfWork, LeavesShortRangesWholeAndCutsInsideTheRange) {
    const std::vector<double> before = prefixOf(std::vector<double>(20, 1.0));
    EXPECT_EQ(halfOfWork(before, 0, 5, 8, 4), 5);  // 3 rows left, fewer than 4: no cut
    EXPECT_EQ(halfOfWork(before, 0, 5, 9, 4), 7);  // 4 rows: two each
    EXPECT_EQ(halfOfWork(before, 0, 5, 6, 1), 5);  // one row cannot be cut
    const std::vector<double> idle = prefixOf(std::vector<double>(20, 0.0)); // no work at all: a cut inside
    const int mid = halfOfWork(idle, 0, 3, 12, 4);
    EXPECT_GT(mid, 3);
    EXPECT_LT(mid, 12);
}

} // namespace
} // namespace tetscan

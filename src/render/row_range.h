// RowRange: the rows of a strip not yet rendered, [next, end), shared between the thread rendering the strip,
// which claims them one at a time in order, and a thread that has run out of strips, which may take the back of
// the range for itself (ScanlineRenderer's load balancing between the threads of a rank). Both are one atomic
// operation on one 64-bit word, so every row is claimed by exactly one thread, whatever the interleaving.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tetscan {

class RowRange {
  public:
    // Rows [begin, end), 0 <= begin <= end < 2^31.
    RowRange(int begin, int end) : state_(pack(begin, end)) {}
    RowRange(const RowRange &) = delete;
    RowRange &operator=(const RowRange &) = delete;

    // The owner's next row, or -1 once the range is done (all claimed, or the rest split off). The rows come in
    // order, one after the other, so the owner's active list follows them scanline by scanline.
    int claim() {
        const uint64_t v = state_.fetch_add(1, std::memory_order_relaxed);
        const int row = next(v);
        return row < end(v) ? row : -1;
    }
    // The unclaimed rows at this moment (next may pass end by one once the owner has seen the range done).
    void peek(int &nextRow, int &endRow) const {
        const uint64_t v = state_.load(std::memory_order_relaxed);
        nextRow = next(v);
        endRow = end(v);
    }
    // Takes [mid, end) from the range, mid = cut(next, end) at the moment of the split (retried with the new next
    // if the owner claims a row meanwhile); the owner keeps [next, mid). False, leaving the range as it is, when
    // cut returns a row outside (next, end): no split.
    template <class Cut> bool split(Cut cut, int &from, int &to) {
        uint64_t v = state_.load(std::memory_order_relaxed);
        for (;;) {
            const int n = next(v), e = end(v);
            const int mid = cut(n, e);
            if (!(mid > n && mid < e)) return false;
            if (state_.compare_exchange_weak(v, pack(n, mid), std::memory_order_relaxed)) {
                from = mid;
                to = e;
                return true;
            }
        }
    }

  private:
    static uint64_t pack(int next, int end) { return uint64_t(uint32_t(end)) << 32 | uint32_t(next); }
    static int next(uint64_t v) { return int(uint32_t(v)); }
    static int end(uint64_t v) { return int(uint32_t(v >> 32)); }
    std::atomic<uint64_t> state_;
};

// Where to cut the unclaimed rows [next, end) of a strip so that each side has about half of their estimated
// work: workBefore[r - first] is the work of the rows from `first` up to r - 1 (a prefix sum, non-decreasing).
// The smallest mid in (next, end) whose work before it reaches half (at most end - 1), or next (no cut) when
// fewer than minRows rows are left.
inline int halfOfWork(const std::vector<double> &workBefore, int first, int next, int end, int minRows) {
    if (end - next < minRows || end - next < 2) return next;
    auto before = [&](int row) { return workBefore[size_t(row - first)]; };
    const double target = before(next) + 0.5 * (before(end) - before(next));
    int mid = next + 1;
    while (mid < end - 1 && before(mid) < target) ++mid;
    return mid;
}

} // namespace tetscan

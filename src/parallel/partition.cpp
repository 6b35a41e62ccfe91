#include "parallel/partition.h"

#include <algorithm>
#include <cmath>

namespace tetscan {

namespace {

// Fewest bands of work <= limit covering rows [from, end), greedy (optimal for interval-monotone work:
// a band's work never decreases when the band grows). Returns a huge count if one row alone exceeds limit.
int bandsNeeded(const BandWork &w, int from, int end, double limit, int cap) {
    int bands = 0;
    while (from < end) {
        if (w.work(from, from + 1) > limit) return cap + 1;
        // Largest stop in (from, end] with work(from, stop) <= limit.
        int lo = from + 1, hi = end;
        while (lo < hi) {
            const int mid = lo + (hi - lo + 1) / 2;
            if (w.work(from, mid) <= limit) lo = mid;
            else hi = mid - 1;
        }
        from = lo;
        if (++bands > cap) return bands;
    }
    return bands;
}

} // namespace

std::vector<Region> horizontalPartition(const BandWork &rows, int width, int height, int parts) {
    std::vector<Region> out;
    if (parts <= 0) return out;
    // Minimal bottleneck by bisection on the limit: feasible(limit) is monotone; 200 halvings take the
    // bracket [0, total] down to adjacent doubles.
    double lo = 0, hi = rows.work(0, height);
    for (int r = 0; r < height; ++r) lo = std::max(lo, rows.work(r, r + 1));
    if (bandsNeeded(rows, 0, height, lo, parts) > parts) {
        for (int iter = 0; iter < 200 && hi > lo; ++iter) {
            const double mid = lo + 0.5 * (hi - lo);
            if (mid <= lo || mid >= hi) break;
            if (bandsNeeded(rows, 0, height, mid, parts) <= parts) hi = mid;
            else lo = mid;
        }
        lo = hi;
    }
    const double limit = lo;
    // Cuts: each band ends where the remaining work splits most evenly over the remaining parts, within
    // the bottleneck, keeping the rest feasible, and leaving at least one row per later part when rows allow.
    int start = 0;
    for (int k = 0; k < parts; ++k) {
        const int remaining = parts - k;
        int stop = height;
        if (remaining > 1 && start < height) {
            auto largestWithin = [&](int from) { // largest stop with work(from, stop) <= limit
                int a = from + 1, b = height;
                while (a < b) {
                    const int mid = a + (b - a + 1) / 2;
                    if (rows.work(from, mid) <= limit) a = mid;
                    else b = mid - 1;
                }
                return a;
            };
            int stopMax = largestWithin(start);
            int a = start + 1, b = stopMax; // smallest stop whose rest fits in remaining - 1 bands
            while (a < b) {
                const int mid = a + (b - a) / 2;
                if (bandsNeeded(rows, mid, height, limit, remaining - 1) <= remaining - 1) b = mid;
                else a = mid + 1;
            }
            const int stopMin = a;
            if (height - start >= remaining) stopMax = std::min(stopMax, height - (remaining - 1));
            stopMax = std::max(stopMax, stopMin);
            // Closest to the even share: the first stop in [stopMin, stopMax] reaching the target, or the one before.
            const double target = rows.work(start, height) / remaining;
            int lo2 = stopMin, hi2 = stopMax;
            while (lo2 < hi2) {
                const int mid = lo2 + (hi2 - lo2) / 2;
                if (rows.work(start, mid) < target) lo2 = mid + 1;
                else hi2 = mid;
            }
            stop = lo2;
            if (stop > stopMin &&
                std::fabs(rows.work(start, stop - 1) - target) <= std::fabs(rows.work(start, stop) - target))
                --stop;
        }
        out.push_back(Region{0, start, width, stop});
        start = stop;
    }
    return out;
}

namespace {

// Best cut of band axis [0, n) into a first part for p0 and a second for p1 ranks.
void bestCut(const BandWork &w, int n, int p0, int p1, int &cut, double &worst) {
    cut = 0;
    worst = INFINITY;
    // work(0, c) grows with c and work(c, n) shrinks: the best c is where w0/p0 crosses w1/p1; scan the
    // crossing by binary search and check its neighbours.
    int lo = 0, hi = n;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (w.work(0, mid) / p0 < w.work(mid, n) / p1) lo = mid + 1;
        else hi = mid;
    }
    for (int c = std::max(0, lo - 1); c <= std::min(n, lo + 1); ++c) {
        const double v = std::max(w.work(0, c) / p0, w.work(c, n) / p1);
        if (v < worst) worst = v, cut = c;
    }
}

} // namespace

RegionSplit splitRegion(const Region &r, const BandWork &rows, const BandWork &cols, int first, int second) {
    RegionSplit s;
    int rowCut, colCut;
    double rowWorst, colWorst;
    bestCut(rows, r.y1 - r.y0, first, second, rowCut, rowWorst);
    bestCut(cols, r.x1 - r.x0, first, second, colCut, colWorst);
    const bool canRow = r.y1 - r.y0 > 1, canCol = r.x1 - r.x0 > 1;
    s.vertical = (!canRow && canCol) || (canRow && canCol && colWorst < rowWorst);
    if (s.vertical) {
        s.at = r.x0 + colCut;
        s.worstPerRank = colWorst;
        s.firstPart = {r.x0, r.y0, s.at, r.y1};
        s.secondPart = {s.at, r.y0, r.x1, r.y1};
    } else {
        s.at = r.y0 + rowCut;
        s.worstPerRank = rowWorst;
        s.firstPart = {r.x0, r.y0, r.x1, s.at};
        s.secondPart = {r.x0, s.at, r.x1, r.y1};
    }
    return s;
}

std::vector<Region> recursivePartition(const Region &whole, int parts, const HistogramSource &histograms,
                                       const WorkCoefficients &k) {
    std::vector<Region> out(size_t(std::max(parts, 0)));
    struct Task {
        Region region;
        int lo, count;
    };
    std::vector<Task> stack{{whole, 0, parts}};
    while (!stack.empty()) {
        Task t = stack.back();
        stack.pop_back();
        if (t.count <= 0) continue;
        if (t.count == 1) {
            out[size_t(t.lo)] = t.region;
            continue;
        }
        const int p0 = firstHalf(t.count), p1 = t.count - p0;
        RegionSplit s;
        if (t.region.empty()) {
            s.firstPart = s.secondPart = Region{t.region.x0, t.region.y0, t.region.x0, t.region.y0};
        } else {
            const auto h = histograms(t.region);
            s = splitRegion(t.region, BandWork(h.first, k), BandWork(h.second, k), p0, p1);
        }
        stack.push_back({s.secondPart, t.lo + p0, p1});
        stack.push_back({s.firstPart, t.lo, p0});
    }
    return out;
}

} // namespace tetscan

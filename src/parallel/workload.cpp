#include "parallel/workload.h"

#include <algorithm>

namespace tetscan {

AxisHistogram::AxisHistogram(int n) : cells(n) {
    for (int q = 0; q < 3; ++q) {
        start[size_t(q)].assign(size_t(n), 0.0);
        cover[size_t(q)].assign(size_t(n), 0.0);
        perUnit[size_t(q)].assign(size_t(n), 0.0);
    }
}

void AxisHistogram::add(int lo, int hi, const std::array<double, 3> &once, const std::array<double, 3> &unit) {
    lo = std::max(lo, 0);
    hi = std::min(hi, cells - 1);
    if (lo > hi) return;
    for (size_t q = 0; q < 3; ++q) {
        start[q][size_t(lo)] += once[q];
        if (once[q] != 0 || unit[q] != 0)
            for (int c = lo; c <= hi; ++c) {
                cover[q][size_t(c)] += once[q];
                perUnit[q][size_t(c)] += unit[q];
            }
    }
}

void AxisHistogram::accumulate(const AxisHistogram &o) {
    for (size_t q = 0; q < 3; ++q)
        for (size_t c = 0; c < size_t(cells); ++c) {
            start[q][c] += o.start[q][c];
            cover[q][c] += o.cover[q][c];
            perUnit[q][c] += o.perUnit[q][c];
        }
}

std::vector<double> AxisHistogram::flatten() const {
    std::vector<double> out;
    out.reserve(size_t(cells) * 9);
    for (size_t q = 0; q < 3; ++q) {
        out.insert(out.end(), start[q].begin(), start[q].end());
        out.insert(out.end(), cover[q].begin(), cover[q].end());
        out.insert(out.end(), perUnit[q].begin(), perUnit[q].end());
    }
    return out;
}

AxisHistogram AxisHistogram::unflatten(const std::vector<double> &data, int n) {
    AxisHistogram h(n);
    size_t at = 0;
    for (size_t q = 0; q < 3; ++q) {
        for (auto *arr : {&h.start[q], &h.cover[q], &h.perUnit[q]}) {
            std::copy(data.begin() + long(at), data.begin() + long(at) + n, arr->begin());
            at += size_t(n);
        }
    }
    return h;
}

BandWork::BandWork(const AxisHistogram &h, const WorkCoefficients &k) : cells_(h.cells), k_(k) {
    for (size_t q = 0; q < 3; ++q) {
        startPrefix_[q].assign(size_t(cells_) + 1, 0.0);
        unitPrefix_[q].assign(size_t(cells_) + 1, 0.0);
        for (size_t c = 0; c < size_t(cells_); ++c) {
            startPrefix_[q][c + 1] = startPrefix_[q][c] + h.start[q][c];
            unitPrefix_[q][c + 1] = unitPrefix_[q][c] + h.perUnit[q][c];
        }
        cover_[q] = h.cover[q];
        start_[q] = h.start[q];
    }
}

std::array<double, 3> BandWork::counts(int b0, int b1) const {
    std::array<double, 3> n{0, 0, 0};
    b0 = std::max(b0, 0);
    b1 = std::min(b1, cells_);
    if (b1 <= b0) return n;
    for (size_t q = 0; q < 3; ++q) {
        // Intervals meeting [b0, b1): those starting inside, plus those covering b0 that started before it.
        const double once = startPrefix_[q][size_t(b1)] - startPrefix_[q][size_t(b0)] + cover_[q][size_t(b0)] -
                            start_[q][size_t(b0)];
        n[q] = once + unitPrefix_[q][size_t(b1)] - unitPrefix_[q][size_t(b0)];
    }
    return n;
}

double BandWork::work(int b0, int b1) const {
    const std::array<double, 3> n = counts(b0, b1);
    return k_.a * n[0] + k_.b * n[1] + k_.c * n[2];
}

AxisHistogram histogramOf(const std::vector<PixelBox> &boxes, int rx0, int ry0, int rx1, int ry1, Axis axis) {
    const int n = axis == Axis::Rows ? ry1 - ry0 : rx1 - rx0;
    AxisHistogram h(std::max(n, 0));
    for (const PixelBox &b : boxes) {
        const int x0 = std::max(b.x0, rx0), x1 = std::min(b.x1, rx1 - 1);
        const int y0 = std::max(b.y0, ry0), y1 = std::min(b.y1, ry1 - 1);
        if (x0 > x1 || y0 > y1) continue;
        const double width = double(x1 - x0 + 1), rows = double(y1 - y0 + 1);
        if (axis == Axis::Rows)
            h.add(y0 - ry0, y1 - ry0, {1.0, 0.0, 0.0}, {0.0, 1.0, width});
        else
            h.add(x0 - rx0, x1 - rx0, {1.0, rows, 0.0}, {0.0, 0.0, rows});
    }
    return h;
}

} // namespace tetscan

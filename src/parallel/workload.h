// Work estimate of the paper (section 3.1): WL = a NT + b NS + c NP for the triangles, spans and pixels of
// an image region, estimated from each triangle's screen bounding box ("the x-span length at each
// scanline is approximated by the x-span of the bounding box").
//
// Along one axis of a region, each triangle occupies an interval of rows (or columns) [lo, hi]. Every
// quantity it adds to a band [b0, b1) of that axis is a constant if the band meets the interval ("once")
// plus an amount per row or column of the overlap ("per unit"):
//   rows (y axis):     NT once 1;          NS per row 1;        NP per row = bbox width
//   columns (x axis):  NT once 1;          NS once = bbox rows; NP per column = bbox rows
// so a band's work is a sum of prefix sums of three per-cell arrays: `start` (once-amounts of intervals
// starting in the cell), `cover` (once-amounts of intervals covering the cell) and `perUnit`. These
// histograms are additive over triangles, so ranks sum them with a global reduction (MPI_Allreduce).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace tetscan {

struct WorkCoefficients {
    double a = 1.0, b = 1.0, c = 1.0; // per triangle, per span, per pixel
};

enum class Axis { Rows, Columns };

// Counts along one axis, by quantity: 0 = triangles (NT), 1 = spans (NS), 2 = pixels (NP).
struct AxisHistogram {
    int cells = 0;
    std::array<std::vector<double>, 3> start, cover, perUnit;

    explicit AxisHistogram(int n = 0);
    // Adds one triangle occupying cells [lo, hi] (inclusive, already clipped to the region) with the
    // given once- and per-unit amounts per quantity.
    void add(int lo, int hi, const std::array<double, 3> &once, const std::array<double, 3> &unit);
    // Element-wise sum (what MPI_Allreduce computes); both must have the same size.
    void accumulate(const AxisHistogram &other);
    // All arrays concatenated (9 * cells values), for the reduction, and back.
    std::vector<double> flatten() const;
    static AxisHistogram unflatten(const std::vector<double> &data, int cells);
};

// Prefix sums of an AxisHistogram: O(1) counts and work for any band [b0, b1).
class BandWork {
  public:
    BandWork(const AxisHistogram &h, const WorkCoefficients &k);
    int cells() const { return cells_; }
    // NT, NS, NP of band [b0, b1) (zero for an empty band).
    std::array<double, 3> counts(int b0, int b1) const;
    double work(int b0, int b1) const;

  private:
    int cells_;
    WorkCoefficients k_;
    std::array<std::vector<double>, 3> startPrefix_, unitPrefix_;
    std::array<std::vector<double>, 3> cover_, start_;
};

// A triangle's screen bounding box in pixels: the pixel centres it may cover, inclusive.
struct PixelBox {
    int x0, y0, x1, y1;
};

// The histograms of the triangles' boxes inside region [rx0, rx1) x [ry0, ry1) for one axis.
AxisHistogram histogramOf(const std::vector<PixelBox> &boxes, int rx0, int ry0, int rx1, int ry1, Axis axis);

} // namespace tetscan

// The "preintegrated" integrator (`--integrator preintegrated[:N]`): a pre-integration table in the style of
// Engel, Kraus and Ertl ("High-quality pre-integrated volume rendering using hardware-accelerated pixel
// shading", Graphics Hardware 2001) with the length handled as in Roettger and Ertl's opacity correction.
//
// For N x N pairs (sFront, sBack) on a uniform grid over the transfer function's control points, the exact
// segment of a reference length l (the map's unit distance) is integrated once by the accurate integrator and
// stored as its optical depth D and mean colour C / A. A segment of length L looks up D and C / A bilinearly and
// scales the depth: A = 1 - exp(-D L / l), C = (C / A) A. This is exact for a constant scalar on a grid
// value (any length) and for any segment of length l between grid values up to the bilinear interpolation;
// otherwise the shape of the transmittance along the segment is taken to be the one at length l. There is no
// error bound: its error is measured (tools/bench_tradeoff.py, docs/skipping.md), and it is no substitute for
// `accurate` where 1e-4 matters. Building the table costs N^2 accurate segments (N = 256: about 0.1 s).
#pragma once

#include "scene/integrator.h"
#include "scene/transfer_function.h"

#include <string>
#include <vector>

namespace tetscan {

class PreintegratedIntegrator final : public SegmentIntegrator {
  public:
    static constexpr int kDefaultTableSize = 256;
    static constexpr int kMaxTableSize = 4096; // 4096^2 entries of 32 bytes: 512 MiB
    // `tableSize` in [2, kMaxTableSize]; throws UsageError otherwise.
    PreintegratedIntegrator(const TransferFunction &tf, int tableSize = kDefaultTableSize);
    void addSegment(double sFront, double sBack, double length, Rgba &acc) const override;
    std::string name() const override;
    int tableSize() const { return n_; }

  private:
    // One segment whose scalars lie in the table's range.
    void lookUp(double sFront, double sBack, double length, Rgba &acc) const;
    struct Entry {
        double depth;   // optical depth of a segment of the reference length
        double rgb[3];  // its colour divided by its opacity (0 where the opacity is 0)
    };
    int n_;
    double s0_, step_, referenceLength_;
    std::vector<Entry> table_; // row sFront, column sBack
};

} // namespace tetscan

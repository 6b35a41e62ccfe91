// The "accurate" integrator (the default; SPEC section 4): the exact emission-absorption integral of a
// segment, evaluated piece by piece of the transfer function, within a derived error bound.
//
// Also holds TransferFunctionTable, the per-piece linear coefficients that both production
// integrators use instead of searching the control-point lists for every sample.
// The derivation of every formula and bound is in docs/integrators.md.
#pragma once

#include "scene/integrator.h"
#include "scene/transfer_function.h"

#include <vector>

namespace tetscan {

class ExtinctionTable; // scene/fast_extinction.h

// One interval of the scalar on which opacity and colour are both linear and opacity stays on one side
// of the clamp kMaxOpacity (so the clamped opacity is linear too). Values are evaluated from `sOrigin`,
// the left end of the interval between two control points that the piece lies in, so that the two
// pieces a clamp crossing cuts from one interval evaluate with identical arithmetic.
struct TransferFunctionPiece {
    double sOrigin = 0;
    double alpha0 = 0, alphaSlope = 0;
    double rgb0[3] = {0, 0, 0}, rgbSlope[3] = {0, 0, 0};
};

class TransferFunctionTable {
  public:
    explicit TransferFunctionTable(const TransferFunction &tf);

    // Piece k covers [boundary(k-1), boundary(k)); piece 0 and the last extend to -inf and +inf with the
    // end values (the maps are constant beyond their end points).
    int pieceCount() const { return int(pieces_.size()); }
    // The same index as std::upper_bound over the boundaries (so NaN gives the last piece), without its
    // unpredictable branches: up to kCountedBoundaries boundaries, a count of those not above s; beyond,
    // a uniform grid over [first boundary, last boundary] gives the answer at the lower edge of the cell
    // of s, then a scan moves over the few boundaries inside that cell (none for a cell between two
    // boundaries, the common case: the grid has kGridCellsPerBoundary cells per boundary).
    int pieceIndex(double s) const {
        const double *b = boundaries_.data();
        const int n = int(boundaries_.size());
        if (n <= kCountedBoundaries) {
            // Few boundaries (most maps): count those not above s, with no data-dependent branch. For sorted
            // boundaries that count is upper_bound's index; NaN counts every boundary, as upper_bound.
            int k = 0;
            for (int i = 0; i < n; ++i) k += !(s < b[i]);
            return k;
        }
        double x = (s - gridOrigin_) * gridCellsPerScalar_;
        x = x > 0 ? x : 0; // below the grid, or NaN (the scan below then moves to the end, as upper_bound)
        x = x < gridLastCell_ ? x : gridLastCell_;
        int k = gridIndex_[size_t(x)];
        while (k < n && !(s < b[k])) ++k; // rounding of x may pick a neighbouring cell: the scans correct it
        while (k > 0 && s < b[k - 1]) --k;
        return k;
    }
    const std::vector<double> &boundaries() const { return boundaries_; }
    const TransferFunctionPiece &piece(int k) const { return pieces_[size_t(k)]; }

    // Opacity (already clamped to [0, kMaxOpacity]) and colour of piece k at scalar s.
    double opacity(int k, double s) const {
        const TransferFunctionPiece &p = pieces_[size_t(k)];
        const double a = p.alpha0 + p.alphaSlope * (s - p.sOrigin);
        return a < 0 ? 0 : (a > kMaxOpacity ? kMaxOpacity : a);
    }
    void color(int k, double s, double rgb[3]) const {
        const TransferFunctionPiece &p = pieces_[size_t(k)];
        const double ds = s - p.sOrigin;
        rgb[0] = p.rgb0[0] + p.rgbSlope[0] * ds; // unrolled by hand: GCC -O2 keeps a loop of 3
        rgb[1] = p.rgb0[1] + p.rgbSlope[1] * ds;
        rgb[2] = p.rgb0[2] + p.rgbSlope[2] * ds;
    }
    double unitDistance() const { return unitDistance_; }

    // Up to this many boundaries the look-up counts them (cheaper than the grid's two dependent loads:
    // the midpoint integrator, whose look-up starts a chain of two libm calls, measured 8% slower with
    // the grid on the 3-boundary default map). The accurate integrator's block path counts lane-wise up
    // to the same number.
    static constexpr int kCountedBoundaries = 8;

  private:
    // Enough cells that a cell rarely holds a boundary when the boundaries are spread about evenly; the
    // cap keeps a map of thousands of points to a table of 64 KiB.
    static constexpr int kGridCellsPerBoundary = 8;
    static constexpr int kMaxGridCells = 16384;
    void buildGrid();

    std::vector<double> boundaries_;
    std::vector<TransferFunctionPiece> pieces_;
    double unitDistance_;
    double gridOrigin_ = 0, gridCellsPerScalar_ = 0, gridLastCell_ = 0;
    std::vector<int> gridIndex_; // upper_bound of the lower edge of each cell
};

// The tolerance the accurate integrator guarantees: the colour of every segment is within
// kAccurateRelativeError * A_seg of the exact integral (A_seg the segment's opacity), so a whole pixel,
// whatever its number of segments, is within kAccurateRelativeError per channel (the weights
// transmittance * A_seg of the segments sum to the pixel opacity, at most 1). Its size: 1e-7 is the
// oracle's own accuracy (SPEC section 4), three orders below the 1e-4 the renderer promises, leaving
// the rest of that budget to the geometry (float interpolation of depths and scalars).
constexpr double kAccurateRelativeError = 1e-7;

class AccurateIntegrator final : public SegmentIntegrator {
  public:
    explicit AccurateIntegrator(const TransferFunction &tf);
    void addSegment(double sFront, double sBack, double length, Rgba &acc) const override;
    // The block path (docs/integrators.md, "Block path"): the segments' own (C, A) four at a time in SIMD
    // lanes by the single-piece fast path with one rule per block, the other segments by segmentColor;
    // composition as addSegment's, one segment after the other. Within kAccurateRelativeError * A_seg of
    // the exact integral like addSegment, not bit for bit equal to it; 4-wide AVX2 where the CPU has it,
    // two SSE2 halves otherwise, with the same bits (no FMA either way).
    size_t addSegments(const RaySegment *segments, size_t count, Rgba &acc, double terminateBelow) const override;
    std::string name() const override { return "accurate"; }

    // The instruction sets of the block path, for the tests (all must give the same bits).
    enum class BlockIsa { kBaseline, kAvx2, kAvx512 }; // kAvx512: two blocks per pass (avx512f, dq and vl)
    static bool avx2Available();
    static bool avx512Available();
    // The widest of the three this CPU can run (all give the same bits).
    static BlockIsa bestBlockIsa();
    size_t addSegmentsWith(BlockIsa isa, const RaySegment *segments, size_t count, Rgba &acc,
                           double terminateBelow) const;
    // The block path's own (C, A) of each segment, as addSegments composites them (`contributes[i]` false:
    // nothing added, out[i] zero); returns how many were computed in SIMD lanes (the rest by segmentColor).
    size_t blockSegmentColors(BlockIsa isa, const RaySegment *segments, size_t count, Rgba *out,
                              bool *contributes) const;

    // What one segment cost: for tests (the bound picks low orders in the common case) and the benchmark.
    struct Work {
        int pieces = 0;        // pieces of the transfer function crossed with non-zero opacity
        int subPieces = 0;     // sub-pieces integrated by Gauss-Legendre quadrature
        int maxOrder = 0;      // highest Gauss-Legendre order used, 0 if every piece had a closed form
        bool fastPath = false; // the single-piece fast path (fixed rule in a proven box) took the segment
    };
    // The segment's own premultiplied colour and opacity (what addSegment composites behind `acc`).
    // Returns false, leaving `out` untouched, when the segment contributes exactly nothing.
    bool segmentColor(double sFront, double sBack, double length, Rgba &out, Work *work = nullptr) const;

  private:
    struct PieceState;
    // The common case (docs/integrators.md, "Single-piece fast path"): the segment lies in piece k and in
    // one of the boxes of (depth, opacity ratio, relative slope) where a fixed Gauss rule is proven to be
    // within the bound. Returns false, touching nothing, when the segment is outside every box.
    template <bool kTrackWork>
    bool singlePieceFast(int k, double sFront, double sBack, double length, Rgba &out, bool &contributes,
                         Work *work) const;
    // segmentColor's body; kTrackWork = false (addSegment) compiles the Work counters out.
    template <bool kTrackWork> bool colorOf(double sFront, double sBack, double length, Rgba &out, Work *work) const;
    // The rare cases, kept out of line so that the inlined fast path stays small: a constant scalar, and
    // the general path (several pieces, or outside the fast path's boxes).
    bool homogeneousColor(int k, double s, double length, Rgba &out, Work *work) const;
    bool piecewiseColor(int kFront, bool sameAsFront, double sFront, double sBack, double length, Rgba &out,
                        Work *work) const;
    void integratePiece(int k, double s1, double s2, double lengthPerScalar, PieceState &state) const;

    struct BlockKernel; // the lanes of addSegments (defined in the .cpp)

    TransferFunctionTable table_;
    const ExtinctionTable &extinction_; // g(a) = -ln(1 - a) without libm (the process-wide table)
    struct FastRules;                   // the fixed Gauss rules of the fast path (defined in the .cpp)
    static const FastRules &fastRulesInstance();
    const FastRules &fastRules_;
    double invUnitDistance_;
    BlockIsa blockIsa_; // the block path's instruction set: the widest this CPU has (bestBlockIsa)
};

} // namespace tetscan

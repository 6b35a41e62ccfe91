// The crossings of one x-span with the pixel rays of its row, computed for the whole span at once (the
// Scanline Z-buffer's per-pixel values, paper section 2): at each covered column the ray parameter t where the
// ray meets the face, from the face's edge functions as barycentric weights (perspective-correct, and on the
// face even when it is seen nearly edge-on), and the face's field at that depth. Every value is computed from
// the row's fixed origins (px = i + 0.5, u = (2 i + 1) / W - 1), so it does not depend on where the span, the
// row or the region starts (SPEC section 5); four columns go in SIMD lanes, each lane the same IEEE
// operations as a column alone.
#pragma once

#include "render/plane_depth.h"
#include "render/screen_triangle.h"
#include "render/z_list.h" // kTieTolerance

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tetscan {

// How far a crossing's depth may be from the exact intersection of its pixel's ray with the face's plane: a fifth
// of the tie window at that depth (kTieTolerance, z_list.h), kCrossingDepthAccuracy * (|t| + 1). Two crossings then
// come out in the wrong order only when their computed depths are within 2/5 of the window of each other, inside
// one tie group (repairTies), where the chain decides their order. (Found by the render fuzzer: a face seen nearly
// edge-on, 670 units deep, whose crossing at t = 0.018 near the orthographic eye plane was 3e-9 off, within 1e-9
// of its depth range but three times the tie window there, so it sorted behind a crossing 8.5e-11 in front of it
// and broke the chain.)
constexpr double kCrossingDepthAccuracy = kTieTolerance / 5;

// Barycentric coordinates from weights in double are trusted while their rounding (the weights' bound over their
// sum) stays below this: that moves a crossing by at most this share of its face's depth range. Ordinary faces sit
// near 1e-15; faces whose plane nearly contains the ray exceed it, and small faces far from the eye (the weights'
// rounding grows with the square of the distance over the face's area: 4% of the crossings of an oblique view of
// Blunt Fin, whose boundary layer has thin cells); their crossings take the plane depth instead.
constexpr double kWeightConditioning = 1e-9;

// Whether a face with these vertex depths needs its crossings' depth error tested against kCrossingDepthAccuracy
// column by column (ScreenTriangle::checkDepthAccuracy, set by TriangleSetup::completeSetup). Trusted weights put
// a depth within kWeightConditioning (hi - lo) + meanRounding of the exact one (meanRounding: 8 units of the
// largest |depth|, the weighted mean's own rounding), and such a depth lies in [lo, hi] up to that rounding, so
// |t| + 1 is at least nearest + 1, nearest the smallest |t| there less the rounding. Where that already meets the
// accuracy (with a margin for this test's own rounding) no column needs the test: faces small against their
// distance from the eye plane, all of Blunt Fin's. Deep faces close to the eye plane do.
inline bool needsDepthAccuracyTest(const double (&depth)[3]);

// A face's depth range [lo, hi] and the rounding of a weighted mean of its vertex depths (8 units of the largest).
struct DepthSpread {
    double lo, hi, meanRounding;
};
inline DepthSpread depthSpread(const double (&depth)[3]) {
    const double lo = std::min({depth[0], depth[1], depth[2]}), hi = std::max({depth[0], depth[1], depth[2]});
    return {lo, hi, 8 * 0x1p-53 * std::max(std::fabs(lo), std::fabs(hi))};
}
inline bool needsDepthAccuracyTest(const double (&depth)[3]) {
    const auto [lo, hi, meanRounding] = depthSpread(depth);
    const double nearest = std::max((lo > 0 ? lo : hi < 0 ? -hi : 0.0) - meanRounding, 0.0);
    return !(kWeightConditioning * (hi - lo) + meanRounding <= 0.999 * kCrossingDepthAccuracy * (nearest + 1));
}

// Which instruction set computes the lanes: both give the same bits (the tests compare them).
enum class SpanIsa { kBaseline, kAvx2 };
// The best this CPU has.
SpanIsa bestSpanIsa();

// The plane-depth parts of one face (plane_depth.h), computed when a column of the face first needs them (its
// weights not trusted) and kept for the face's later rows: recomputing them per span read the face's vertices,
// a cache miss per span (69% of that path's perf samples on Blunt Fin's oblique view). Valid for the face whose
// vertices are `source` (ScreenTriangle::source), so a memo can stay with a reused slot: a caller keeps one per
// slot, for one camera.
struct FacePlaneMemo {
    const RenderTriangle *source = nullptr;
    FacePlane plane;
};

// One span of a row: columns first .. last of a face (set up completely, TriangleSetup::completeSetup), whose
// crossing at column i goes to entry offset + i of the row's arrays; `memo` the face's plane-depth memo (the
// same object for each of its spans, or one that is not valid for it).
struct SpanJob {
    const ScreenTriangle *triangle;
    int64_t offset;
    int first, last;
    FacePlaneMemo *memo;
};

// What every row's crossings need of each column i of an image `width` pixels wide, computed once (the same
// expressions a column alone evaluates, so the same bits): the field's u = (2 i + 1) / W - 1 and the plane
// depth's U = planeU(i + 0.5, W) (plane_depth.h); 3 more entries for the last group of four.
class SpanColumns {
  public:
    explicit SpanColumns(int width);
    const double *u() const { return u_.data(); }
    const double *planeU() const { return planeU_.data(); }

  private:
    std::vector<double> u_, planeU_;
};

// A row's crossings, span by span, so that a caller can compute a span's crossings while its face is in cache
// (right after ScreenTriangle::rowSpan), for the row whose pixel centres lie at py, with v = 1 - 2 py / H, in an
// image of `columns`: t[offset + i] and s[offset + i] for each span's columns i. add() computes every column
// from the face's weights; a span with columns whose weights are not trusted is queued, and its columns are
// redone from the plane depth kRedoBatch spans at a time, soon after their first passes while their faces are
// still in cache, with their plane memos and vertices prefetched ahead (a span's redo rewrites only its own such
// columns, so it may come after later spans' first passes). finish() redoes the rest.
// Writes up to 3 entries past each span's last (whole groups of four): the arrays need room for them, and a
// span's neighbour in the arrays must be added after it (its crossings then overwrite that excess). The arrays
// may move between calls (each call takes them anew); `jobs` holds every span added so far, by index.
class SpanCrossingRow {
  public:
    SpanCrossingRow(SpanIsa isa, double py, double v, const SpanColumns &columns)
        : isa_(isa), py_(py), v_(v), columns_(columns) {}
    // The crossings of span jobs[k].
    void add(const SpanJob *jobs, uint32_t k, double *t, double *s);
    // The queued spans' redo; call once all of the row's spans are added.
    void finish(const SpanJob *jobs, double *t, double *s);
    static constexpr size_t kRedoBatch = 32;

  private:
    SpanIsa isa_;
    double py_, v_;
    const SpanColumns &columns_;
    uint32_t pending_[kRedoBatch];
    size_t pendingCount_ = 0;
};

// The crossings of the spans `jobs[0 .. count)` of one row at once (SpanCrossingRow, each span added in turn).
void spanCrossings(SpanIsa isa, const SpanJob *jobs, size_t count, double py, double v, const SpanColumns &columns,
                   double *t, double *s);

} // namespace tetscan

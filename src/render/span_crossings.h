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

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tetscan {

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
    int width() const { return width_; }
    const double *u() const { return u_.data(); }
    const double *planeU() const { return planeU_.data(); }

  private:
    int width_;
    std::vector<double> u_, planeU_;
};

// The crossings of the spans `jobs[0 .. count)` of the row whose pixel centres lie at py, with
// v = 1 - 2 py / H, in an image of `columns`: t[offset + i] and s[offset + i] for each span's columns i.
// Writes up to 3 entries past each span's last (whole groups of four): the arrays need room for them, and a
// span's neighbour in the arrays must come after it in `jobs` (its crossings then overwrite that excess).
// The same as spanFirstPass on each span in turn, then redoUntrustedSpans on those it returned true for.
void spanCrossings(SpanIsa isa, const SpanJob *jobs, size_t count, double py, double v, const SpanColumns &columns,
                   double *t, double *s);

// spanCrossings in two steps, so that a caller can compute a span's crossings while its face is in cache (right
// after ScreenTriangle::rowSpan): the first pass over one span, every column from the face's weights; true if
// some column's weights are not trusted, whose crossings the span then needs from the plane depth.
bool spanFirstPass(SpanIsa isa, const SpanJob &job, double py, double v, const SpanColumns &columns, double *t,
                   double *s);
// The columns with untrusted weights of the spans jobs[which[0 .. n)] (in increasing order, each one that
// spanFirstPass returned true for), after their first passes and any number of later spans' (a span's redo
// rewrites only its own such columns). Best called for up to kRedoBatch spans at a time, soon after their first
// passes, while their faces are still in cache; it prefetches their plane memos and vertices ahead.
constexpr size_t kRedoBatch = 32;
void redoUntrustedSpans(SpanIsa isa, const SpanJob *jobs, const uint32_t *which, size_t n, double py, double v,
                        const SpanColumns &columns, double *t, double *s);

} // namespace tetscan

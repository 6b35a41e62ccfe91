#include "render/span_crossings.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

// The helpers that take or return 4-double vectors are inlined into the two entry points (always_inline), so no
// such vector crosses a call and GCC's psABI note (32-byte vectors are passed differently with and without AVX)
// does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {

namespace {

// Barycentric coordinates from weights in double are trusted while their rounding (the weights' bound over
// their sum) stays below 1e-9: that moves a crossing by at most 1e-9 of its face's depth range, the relative
// tie tolerance of the renderer (kTieTolerance, scanline_renderer.cpp). Ordinary faces sit near 1e-15; only
// faces whose plane nearly contains the ray exceed it.
constexpr double kWeightConditioning = 1e-9;

// The depth of a crossing whose barycentric weights the rounding does not determine (a face whose plane
// nearly contains the ray, all weights within rounding of 0, or a small face far from the eye, whose edge
// functions cancel): the plane intersection, kept on the face; in double where its own bound is as tight as
// the weights' would have to be (kWeightConditioning of the face's depth range), else exact. Rare, so kept
// out of line.
__attribute__((noinline)) double planeCrossingDepth(const ScreenTriangle &st, double px, double py) {
    const Vec3 *p = st.source->p;
    const double lo = std::min({st.depth[0], st.depth[1], st.depth[2]});
    const double hi = std::max({st.depth[0], st.depth[1], st.depth[2]});
    double bound = INFINITY;
    double plane = st.rays->planeDepthInDouble(p[0], p[1], p[2], px, py, bound);
    if (!(bound <= kWeightConditioning * (hi - lo))) plane = st.rays->planeDepth(p[0], p[1], p[2], px, py);
    return plane >= lo ? (plane <= hi ? plane : hi) : lo; // also maps NaN to lo
}

// Four doubles in one GCC vector (AVX2: one register; baseline x86-64: two SSE2 halves, the same IEEE
// operations, so the same bits).
typedef double Lanes __attribute__((vector_size(4 * sizeof(double))));
typedef int64_t LaneMask __attribute__((vector_size(4 * sizeof(double))));

// Whether every lane of a comparison is false (no bit set).
[[gnu::always_inline]] inline bool isZero(const LaneMask &m) { return ((m[0] | m[1]) | (m[2] | m[3])) == 0; }

// The crossings of the span's columns whose weights were not trusted, again one column at a time: the plane
// depth (planeCrossingDepth), then the field at it with the lanes' expressions. Rare (faces nearly containing
// the ray), so out of line: the lanes only note that a span has such a column.
__attribute__((noinline)) void redoUntrusted(const SpanJob &job, double py, double v, double width, double *tOut,
                                             double *sOut) {
    const ScreenTriangle &st = *job.triangle;
    const EdgeFunction *e = st.edge;
    const double boundRow = ((e[0].boundA + e[0].boundC * py) + (e[1].boundA + e[1].boundC * py)) +
                            (e[2].boundA + e[2].boundC * py);
    const double boundPerX = (e[0].boundB + e[1].boundB) + e[2].boundB;
    for (int i = job.first; i <= job.last; ++i) {
        const double px = i + 0.5;
        double w[3];
        for (int k = 0; k < 3; ++k) {
            const double x = (e[k].a + e[k].c * py) + e[k].b * px;
            w[k] = x > 0 ? x : 0;
        }
        const double sum = w[0] + w[1] + w[2];
        if (sum * kWeightConditioning > boundRow + boundPerX * px) continue; // trusted: the lanes' value stands
        const double t = planeCrossingDepth(st, px, py);
        const double u = (i * 2.0 + 1.0) / width - 1.0;
        tOut[job.offset + i] = t;
        sOut[job.offset + i] = ((st.sBase.c + st.sBase.cv * v) + st.sBase.cu * u) +
                               t * ((st.sPerT.c + st.sPerT.cv * v) + st.sPerT.cu * u);
    }
}

// The crossings of one span (SpanJob) on the row at py (v its v): at column i, with px = i + 0.5 and
// u = (2 i + 1) / W - 1, the depth t from the face's edge functions clamped at 0 as barycentric weights (a convex
// combination of the vertex depths, on the face even when it is seen nearly edge-on; their rounding moves each
// coordinate by up to bound / sum, and beyond kWeightConditioning the plane depth is taken instead), then the
// face's field at that depth, s = sB + sBu u + t (sT + sTu u). Four columns at a time; every lane is the same
// IEEE operations in the same order as the scalar expressions in the comments (the linear forms at the row's
// py and v first, then at the column), so a crossing's bits depend on its pixel alone. Writes whole groups of
// four (up to 3 entries past the span).
[[gnu::always_inline]] inline void oneSpan(const SpanJob &job, double rowY, double rowV, double width, double *tOut,
                                           double *sOut) {
    const ScreenTriangle &st = *job.triangle;
    auto all = [](double x) __attribute__((always_inline)) { return Lanes{x, x, x, x}; };
    const Lanes py = all(rowY), v = all(rowV);
    const EdgeFunction *e = st.edge;
    // edgeRow_k = a + c py (as ScreenTriangle::covers evaluates it); the bounds' row part (0 + bound_0) + ...
    const Lanes er0 = all(e[0].a) + all(e[0].c) * py, er1 = all(e[1].a) + all(e[1].c) * py,
                er2 = all(e[2].a) + all(e[2].c) * py;
    const Lanes boundRow = ((all(e[0].boundA) + all(e[0].boundC) * py) +
                            (all(e[1].boundA) + all(e[1].boundC) * py)) +
                           (all(e[2].boundA) + all(e[2].boundC) * py);
    const Lanes boundPerX = (all(e[0].boundB) + all(e[1].boundB)) + all(e[2].boundB);
    const Lanes sB = all(st.sBase.c) + all(st.sBase.cv) * v, sT = all(st.sPerT.c) + all(st.sPerT.cv) * v;
    const Lanes zero = all(0), step = {0, 1, 2, 3};
    double *t = tOut + (job.offset + job.first), *s = sOut + (job.offset + job.first);
    LaneMask untrusted = {0, 0, 0, 0}; // lanes of any column whose weights the rounding does not determine
    for (int i = job.first; i <= job.last; i += 4, t += 4, s += 4) {
        const Lanes column = all(double(i)) + step; // exact
        const Lanes px = column + 0.5;
        // max(w, 0) as the scalar maxsd gives it: w > 0 ? w : 0 (0 for NaN and -0 too).
        Lanes w0 = er0 + all(e[0].b) * px, w1 = er1 + all(e[1].b) * px, w2 = er2 + all(e[2].b) * px;
        w0 = w0 > zero ? w0 : zero;
        w1 = w1 > zero ? w1 : zero;
        w2 = w2 > zero ? w2 : zero;
        const Lanes sum = w0 + w1 + w2;
        Lanes depth = (w0 * all(st.depth[0]) + w1 * all(st.depth[1]) + w2 * all(st.depth[2])) / sum;
        const LaneMask inSpan = column <= double(job.last);
        untrusted |= ~(sum * kWeightConditioning > boundRow + boundPerX * px) & inSpan;
        const Lanes u = (column * 2.0 + 1.0) / width - 1.0;
        const Lanes field = (sB + all(st.sBase.cu) * u) + depth * (sT + all(st.sPerT.cu) * u);
        std::memcpy(t, &depth, sizeof depth);
        std::memcpy(s, &field, sizeof field);
    }
    if (__builtin_expect(!isZero(untrusted), 0)) redoUntrusted(job, rowY, rowV, width, tOut, sOut);
}

[[gnu::always_inline]] inline void rowBody(const SpanJob *jobs, size_t count, double py, double v, double width,
                                           double *t, double *s) {
    for (size_t k = 0; k < count; ++k) oneSpan(jobs[k], py, v, width, t, s);
}
void rowBaseline(const SpanJob *jobs, size_t count, double py, double v, double width, double *t, double *s) {
    rowBody(jobs, count, py, v, width, t, s);
}
// AVX2 only ("fma" is not added: the bits must be the baseline's).
__attribute__((target("avx2"))) void rowAvx2(const SpanJob *jobs, size_t count, double py, double v, double width,
                                             double *t, double *s) {
    rowBody(jobs, count, py, v, width, t, s);
}

} // namespace

SpanIsa bestSpanIsa() {
    __builtin_cpu_init(); // needed when this runs before main
    return __builtin_cpu_supports("avx2") ? SpanIsa::kAvx2 : SpanIsa::kBaseline;
}

void spanCrossings(SpanIsa isa, const SpanJob *jobs, size_t count, double py, double v, int width, double *t,
                   double *s) {
    if (isa == SpanIsa::kAvx2)
        rowAvx2(jobs, count, py, v, double(width), t, s);
    else
        rowBaseline(jobs, count, py, v, double(width), t, s);
}

} // namespace tetscan

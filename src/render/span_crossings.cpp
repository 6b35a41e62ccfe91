#include "render/span_crossings.h"

#include "core/cpu_features.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

// The helpers that take or return 4-double vectors are inlined into the entry points (always_inline), so no
// such vector crosses a call and GCC's psABI note (32-byte vectors are passed differently with and without AVX)
// does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {

namespace {

// Four doubles in one GCC vector (AVX2: one register; baseline x86-64: two SSE2 halves, the same IEEE
// operations, so the same bits).
typedef double Lanes __attribute__((vector_size(4 * sizeof(double))));
typedef int64_t LaneMask __attribute__((vector_size(4 * sizeof(double))));

[[gnu::always_inline]] inline Lanes all(double x) { return Lanes{x, x, x, x}; }
// Whether every lane of a comparison is false (no bit set).
[[gnu::always_inline]] inline bool isZero(const LaneMask &m) { return ((m[0] | m[1]) | (m[2] | m[3])) == 0; }

// plane_depth.h's operations on lanes: |x| as fabs gives it (the sign bit cleared, NaN kept).
struct LaneOps {
    [[gnu::always_inline]] static Lanes abs(Lanes x) {
        const int64_t m = 0x7fffffffffffffffll; // every bit but the sign
        return (Lanes)((LaneMask)x & LaneMask{m, m, m, m});
    }
    [[gnu::always_inline]] static Lanes all(double x) { return tetscan::all(x); }
};

// A span's linear forms at its row (py, v), as ScreenTriangle::covers evaluates the edges: edgeRow_k = a + c py,
// the weights' rounding bound boundRow + boundPerX px, and the field's row parts sB = c + cv v, sT likewise.
struct SpanForms {
    Lanes er0, er1, er2, boundRow, boundPerX, sB, sT;
};
[[gnu::always_inline]] inline SpanForms spanForms(const ScreenTriangle &st, double rowY, double rowV) {
    const Lanes py = all(rowY), v = all(rowV);
    const EdgeFunction *e = st.edge;
    SpanForms f;
    f.er0 = all(e[0].a) + all(e[0].c) * py, f.er1 = all(e[1].a) + all(e[1].c) * py, f.er2 = all(e[2].a) + all(e[2].c) * py;
    // The bounds' row part (0 + bound_0) + ...
    f.boundRow = ((all(e[0].boundA) + all(e[0].boundC) * py) + (all(e[1].boundA) + all(e[1].boundC) * py)) +
                 (all(e[2].boundA) + all(e[2].boundC) * py);
    f.boundPerX = (all(e[0].boundB) + all(e[1].boundB)) + all(e[2].boundB);
    f.sB = all(st.sBase.c) + all(st.sBase.cv) * v, f.sT = all(st.sPerT.c) + all(st.sPerT.cv) * v;
    return f;
}

// The weights of four columns from px on: max(w, 0) as the scalar maxsd gives it (w > 0 ? w : 0, 0 for NaN and
// -0 too); `untrusted` marks the lanes whose rounding (the bound over the weights' sum) exceeds
// kWeightConditioning, or whose depth may be off by more than kCrossingDepthAccuracy (|t| + 1). Returns the depth
// from the weights as barycentric coordinates. Its error: the weights within `bound` of the exact ones in all (a
// clamp at 0 only brings a weight closer, the exact ones of a covered centre being >= 0) move the mean
// sum w_k z_k / sum w_k by at most bound * range / sum, and the mean's own rounding is within meanRounding.
// kTestDepth: the face is flagged (ScreenTriangle::checkDepthAccuracy; none on Blunt Fin), and the depth error is
// tested column by column (needsDepthAccuracyTest's bound, span_crossings.h). The callers choose the instance once
// per span, so that the common loop carries neither the test nor a branch for it.
template <bool kTestDepth>
[[gnu::always_inline]] inline Lanes weightDepth(const ScreenTriangle &st, const SpanForms &f, const Lanes &px,
                                                LaneMask &untrusted) {
    const EdgeFunction *e = st.edge;
    const Lanes zero = all(0);
    Lanes w0 = f.er0 + all(e[0].b) * px, w1 = f.er1 + all(e[1].b) * px, w2 = f.er2 + all(e[2].b) * px;
    w0 = w0 > zero ? w0 : zero;
    w1 = w1 > zero ? w1 : zero;
    w2 = w2 > zero ? w2 : zero;
    const Lanes sum = w0 + w1 + w2, bound = f.boundRow + f.boundPerX * px;
    const Lanes depth = (w0 * all(st.depth[0]) + w1 * all(st.depth[1]) + w2 * all(st.depth[2])) / sum;
    untrusted = ~(sum * kWeightConditioning > bound);
    if constexpr (kTestDepth) {
        const DepthSpread d = depthSpread(st.depth);
        untrusted |= ~(bound * all(d.hi - d.lo) + sum * all(d.meanRounding) <=
                       sum * (all(kCrossingDepthAccuracy) * (LaneOps::abs(depth) + 1)));
    }
    return depth;
}

// Four consecutive doubles from p.
[[gnu::always_inline]] inline Lanes load(const double *p) {
    Lanes x;
    std::memcpy(&x, p, sizeof x);
    return x;
}

// The face's field at depth t at the columns whose u (SpanColumns) is u: s = (sB + sBu u) + t (sT + sTu u).
[[gnu::always_inline]] inline Lanes fieldAt(const ScreenTriangle &st, const SpanForms &f, const Lanes &u,
                                            const Lanes &depth) {
    return (f.sB + all(st.sBase.cu) * u) + depth * (f.sT + all(st.sPerT.cu) * u);
}

// The exact plane depth (PixelRays::planeDepth) for the lanes of `need`, into `depth`: faces whose double plane
// depth is not within kWeightConditioning of their depth range, rarer still. Out of line, with the vectors by
// reference (no lane extraction in the vector code).
__attribute__((noinline)) void exactPlaneDepths(const ScreenTriangle &st, const Lanes &px, double py,
                                                const LaneMask &need, Lanes &depth) {
    const Vec3 *p = st.source->p;
    for (int l = 0; l < 4; ++l)
        if (need[l]) depth[l] = st.rays->planeDepth(p[0], p[1], p[2], px[l], py);
}

// The crossings of the span's columns whose weights were not trusted: the plane depth (plane_depth.h) in double
// where its bound is within kWeightConditioning of the face's depth range (as the weights' would have to be) and
// within kCrossingDepthAccuracy (|t| + 1), else exact, clamped to that range (which also maps NaN to its near end),
// then the field at it. The trusted columns' values stand; the lanes' test is the same as oneSpan's, bit for bit.
// Rare (small faces far from the eye, faces nearly containing the ray: 4% of the crossings of Blunt Fin's oblique
// view), so out of line and batched (SpanCrossingRow): oneSpan only notes that a span has such a column. The face's
// part of the plane depth comes from its memo (FacePlaneMemo), made on its first such span.
template <bool kTestDepth>
[[gnu::always_inline]] inline void redoBody(const SpanJob &job, double rowY, double rowV, const SpanColumns &columns,
                                            double *tOut, double *sOut) {
    const ScreenTriangle &st = *job.triangle;
    const RayBasis &basis = st.rays->basis();
    FacePlaneMemo &memo = *job.memo;
    if (memo.source != st.source) {
        memo.plane = facePlane(basis, st.source->p[0], st.source->p[1], st.source->p[2]);
        memo.source = st.source;
    }
    const FacePlane &plane = memo.plane;
    const DepthSpread spread = depthSpread(st.depth);
    const double lo = spread.lo, hi = spread.hi;
    const Lanes limit = all(kWeightConditioning * (hi - lo)), loLanes = all(lo), hiLanes = all(hi);
    const SpanForms f = spanForms(st, rowY, rowV);
    const Lanes step = {0, 1, 2, 3}, V = all(planeV(rowY, basis.height));
    double *t = tOut + (job.offset + job.first), *s = sOut + (job.offset + job.first);
    for (int i = job.first; i <= job.last; i += 4, t += 4, s += 4) {
        const Lanes column = all(double(i)) + step;
        const Lanes px = column + 0.5;
        LaneMask untrusted;
        weightDepth<kTestDepth>(st, f, px, untrusted);
        untrusted &= column <= double(job.last);
        if (isZero(untrusted)) continue;
        Lanes bound, an, ad;
        Lanes depth = planeDepthAt<Lanes, LaneOps>(basis, plane, load(columns.planeU() + i), V, bound, an, ad);
        const LaneMask inDouble = (an <= 0.5) & (ad <= 0.5) & (bound <= limit) &
                                  (bound <= all(kCrossingDepthAccuracy) * (LaneOps::abs(depth) + 1));
        const LaneMask exact = untrusted & ~inDouble;
        if (__builtin_expect(!isZero(exact), 0)) exactPlaneDepths(st, px, rowY, exact, depth);
        depth = depth >= loLanes ? (depth <= hiLanes ? depth : hiLanes) : loLanes;
        const Lanes field = fieldAt(st, f, load(columns.u() + i), depth);
        const Lanes oldT = load(t), oldS = load(s);
        const Lanes newT = untrusted ? depth : oldT, newS = untrusted ? field : oldS;
        std::memcpy(t, &newT, sizeof newT);
        std::memcpy(s, &newS, sizeof newS);
    }
}
// How far ahead the redone spans' memos and vertices are fetched. Redoing a span right after its first pass
// waited for a cache miss each time (the memo, or the face's vertices when the memo is not yet made: 69% of the
// redo's perf samples on Blunt Fin's oblique view, which has about 550 such spans per row); redone in batches
// (SpanCrossingRow::kRedoBatch), each issues those loads ahead. Deferring is safe: a redo rewrites only its own untrusted
// lanes (the rest of each group it stores is read back unchanged), in span order.
constexpr size_t kRedoPrefetchAhead = 6;

[[gnu::always_inline]] inline void prefetchRedo(const SpanJob &job) {
    __builtin_prefetch(job.memo);
    __builtin_prefetch(reinterpret_cast<const char *>(job.memo) + 64);
    __builtin_prefetch(job.triangle->source); // its vertices (72 bytes from the start)
    __builtin_prefetch(reinterpret_cast<const char *>(job.triangle->source) + 64);
}

// The redo of spans jobs[which[0 .. n)].
[[gnu::always_inline]] inline void redoBatch(const SpanJob *jobs, const uint32_t *which, size_t n, double py,
                                             double v, const SpanColumns &columns, double *t, double *s) {
    for (size_t k = 0; k < n && k < kRedoPrefetchAhead; ++k) prefetchRedo(jobs[which[k]]);
    for (size_t k = 0; k < n; ++k) {
        if (k + kRedoPrefetchAhead < n) prefetchRedo(jobs[which[k + kRedoPrefetchAhead]]);
        const SpanJob &job = jobs[which[k]];
        if (__builtin_expect(job.triangle->checkDepthAccuracy, 0)) redoBody<true>(job, py, v, columns, t, s);
        else redoBody<false>(job, py, v, columns, t, s);
    }
}
void redoBaseline(const SpanJob *jobs, const uint32_t *which, size_t n, double py, double v,
                  const SpanColumns &columns, double *t, double *s) {
    redoBatch(jobs, which, n, py, v, columns, t, s);
}
__attribute__((target("avx2"))) void redoAvx2(const SpanJob *jobs, const uint32_t *which, size_t n, double py,
                                              double v, const SpanColumns &columns, double *t, double *s) {
    redoBatch(jobs, which, n, py, v, columns, t, s);
}

// The crossings of one span (SpanJob) on the row at py (v its v): at column i, with px = i + 0.5 and
// u = (2 i + 1) / W - 1, the depth t from the face's edge functions clamped at 0 as barycentric weights (a convex
// combination of the vertex depths, on the face even when it is seen nearly edge-on; their rounding moves each
// coordinate by up to bound / sum, and beyond kWeightConditioning the plane depth is taken instead, by redoBody),
// then the face's field at that depth, s = sB + sBu u + t (sT + sTu u). Four columns at a time; every lane is the
// same IEEE operations in the same order as the scalar expressions (the linear forms at the row's py and v first,
// then at the column), so a crossing's bits depend on its pixel alone. Writes whole groups of four (up to 3 entries
// past the span).
// Returns whether a column's weights were not trusted (the span then needs redoBody).
template <bool kTestDepth>
[[gnu::always_inline]] inline bool oneSpan(const SpanJob &job, double rowY, double rowV, const SpanColumns &columns,
                                           double *tOut, double *sOut) {
    const ScreenTriangle &st = *job.triangle;
    const SpanForms f = spanForms(st, rowY, rowV);
    const Lanes step = {0, 1, 2, 3};
    double *t = tOut + (job.offset + job.first), *s = sOut + (job.offset + job.first);
    LaneMask untrusted = {0, 0, 0, 0}; // lanes of any column whose weights the rounding does not determine
    for (int i = job.first; i <= job.last; i += 4, t += 4, s += 4) {
        const Lanes column = all(double(i)) + step; // exact
        LaneMask lanes;
        const Lanes depth = weightDepth<kTestDepth>(st, f, column + 0.5, lanes);
        untrusted |= lanes & (column <= double(job.last));
        const Lanes field = fieldAt(st, f, load(columns.u() + i), depth);
        std::memcpy(t, &depth, sizeof depth);
        std::memcpy(s, &field, sizeof field);
    }
    return __builtin_expect(!isZero(untrusted), 0);
}

bool firstPassBaseline(const SpanJob &job, double py, double v, const SpanColumns &columns, double *t, double *s) {
    return oneSpan<false>(job, py, v, columns, t, s);
}
// AVX2 only ("fma" is not added: the bits must be the baseline's).
__attribute__((target("avx2"))) bool firstPassAvx2(const SpanJob &job, double py, double v,
                                                   const SpanColumns &columns, double *t, double *s) {
    return oneSpan<false>(job, py, v, columns, t, s);
}
// The same for the faces whose depths are tested column by column (weightDepth). Kept apart, chosen by the caller:
// with the choice inside, the first passes were no longer leaf functions, and their larger frames cost every span
// about 20 instructions more.
bool testedPassBaseline(const SpanJob &job, double py, double v, const SpanColumns &columns, double *t, double *s) {
    return oneSpan<true>(job, py, v, columns, t, s);
}
__attribute__((target("avx2"))) bool testedPassAvx2(const SpanJob &job, double py, double v,
                                                    const SpanColumns &columns, double *t, double *s) {
    return oneSpan<true>(job, py, v, columns, t, s);
}

} // namespace

SpanIsa bestSpanIsa() { return cpuHasAvx2() ? SpanIsa::kAvx2 : SpanIsa::kBaseline; }

SpanColumns::SpanColumns(int width) {
    const size_t n = size_t(std::max(width, 0)) + 3;
    u_.resize(n);
    planeU_.resize(n);
    const double w = width;
    for (size_t i = 0; i < n; ++i) {
        u_[i] = (double(i) * 2.0 + 1.0) / w - 1.0;
        planeU_[i] = tetscan::planeU(double(i) + 0.5, w);
    }
}

void SpanCrossingRow::add(const SpanJob *jobs, uint32_t k, double *t, double *s) {
    const SpanJob &job = jobs[k];
    bool untrusted;
    if (__builtin_expect(job.triangle->checkDepthAccuracy, 0))
        untrusted = isa_ == SpanIsa::kAvx2 ? testedPassAvx2(job, py_, v_, columns_, t, s)
                                           : testedPassBaseline(job, py_, v_, columns_, t, s);
    else
        untrusted = isa_ == SpanIsa::kAvx2 ? firstPassAvx2(job, py_, v_, columns_, t, s)
                                           : firstPassBaseline(job, py_, v_, columns_, t, s);
    if (!untrusted) return;
    pending_[pendingCount_++] = k;
    if (pendingCount_ == kRedoBatch) finish(jobs, t, s);
}

void SpanCrossingRow::finish(const SpanJob *jobs, double *t, double *s) {
    if (pendingCount_ == 0) return;
    if (isa_ == SpanIsa::kAvx2)
        redoAvx2(jobs, pending_, pendingCount_, py_, v_, columns_, t, s);
    else
        redoBaseline(jobs, pending_, pendingCount_, py_, v_, columns_, t, s);
    pendingCount_ = 0;
}

void spanCrossings(SpanIsa isa, const SpanJob *jobs, size_t count, double py, double v, const SpanColumns &columns,
                   double *t, double *s) {
    SpanCrossingRow row(isa, py, v, columns);
    for (size_t k = 0; k < count; ++k) row.add(jobs, uint32_t(k), t, s);
    row.finish(jobs, t, s);
}

} // namespace tetscan

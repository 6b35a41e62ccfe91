// What the accurate integrator's two paths share (src/scene/accurate_integrator.cpp: the scalar and
// general path; src/scene/accurate_block_kernel.cpp: the block path of addSegments): the Gauss rule type,
// the boxes of the single-piece fast path with their proven rules, and the fast path's arithmetic, written
// once for a double or a GCC vector of doubles so that the lanes repeat the scalar operations exactly.
// Internal to src/scene; the derivations are in docs/integrators.md.
#pragma once

#include "scene/accurate_integrator.h"
#include "scene/fast_extinction.h"

// The templates below take GCC vectors of doubles too; they are always inlined into their callers, so no
// such vector crosses a call and GCC's psABI note (wide vectors are passed differently with and without
// AVX) does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {
namespace accurate_detail {

// An n-point Gauss-Legendre rule on [-1, 1], stored by its symmetric pairs of nodes.
struct GaussRule {
    int order = 0;
    int pairs = 0;       // nodes +-x[i], i < pairs
    bool center = false; // odd order: a node at 0 with weight w0
    double x[10] = {}, w[10] = {}, w0 = 0;
};

// sum_{k=1}^{7} r^2k / (2k (2k+1)): mean of g over [am - h, am + h] minus g(am), r = |h| / (1 - am) <= 1/8;
// the tail is below r^16 / 272 / (1 - r^2) < 2e-17.
template <typename T> inline T meanExtinctionExcess(T r) { // T: a double or a GCC vector of doubles
    const T r2 = r * r;
    return r2 * (1.0 / 6 +
                 r2 * (1.0 / 20 + r2 * (1.0 / 42 + r2 * (1.0 / 72 + r2 * (1.0 / 110 + r2 * (1.0 / 156 + r2 / 210))))));
}

// meanExtinctionExcess for r <= 1/32 (the fast path) with four terms: the tail is below
// r^10 / (110 (1 - r^2)), relative to the mean extinction Gm >= 2 r / 3 (nu' <= 3) at most
// 1.5 r^9 / (110 (1 - r^2)) = 3.8e-16, so the depth keeps full precision.
// Pairs combined with r^4 (Estrin) and multiplications by the constants' reciprocals: a division here
// sat on the critical path of every fast segment (divsd latency is three to four multiplies).
template <typename T> inline T meanExtinctionExcessShort(T r) {
    const T r2 = r * r, r4 = r2 * r2;
    return r2 * ((1.0 / 6 + r2 * (1.0 / 20)) + r4 * (1.0 / 42 + r2 * (1.0 / 72)));
}

// ---- The single-piece fast path (docs/integrators.md, "Single-piece fast path") ----------------------
// A segment inside one piece with depth D <= kFastMaxDepth and r = |h| / (1 - am) <= kFastMaxRatio is
// integrated by one fixed Gauss-Legendre rule chosen by its relative slope nu' = 2 r / Gm (Gm the mean
// extinction, so nu' ~ the change of tau along the segment over its mean; nu' <= 2 + O(r) always). The
// a-priori bound of the docs (moments of the normalised depth profile against the rule's error on
// monomials), evaluated at the worst corner of each box (D = 1/4, r = 1/32, nu' at the limit), is
//   n = 3: nu' <= 1/8 -> 2.9e-8 A;  n = 4: nu' <= 1 -> 1.6e-8 A;  n = 5: nu' <= 3 -> 1.7e-8 A,
// each below half of kAccurateRelativeError * A (the test FastPath.AprioriBoundHoldsAtTheBoxCorners
// recomputes them). The bound grows with D, r and nu', so the corner bounds the whole box.
constexpr double kFastMaxDepth = 0.25;     // also expm1Negative's series limit: no libm call below it
constexpr double kFastMaxRatio = 1.0 / 32; // five terms of the node depth series then suffice (below)
constexpr double kFastSlope3 = 0.125, kFastSlope4 = 1.0, kFastSlope5 = 3.0;
// The dense box: kFastMaxRatio < r <= kDenseMaxRatio (thin segments of nearly opaque matter, where 1 - a
// changes by up to a quarter of itself), D <= kFastMaxDepth. The larger lambda = 2 r / (1 - r) = 2/7 of
// the corner raises the bound (n = 3 would need nu' below 1/16), so only the longer rules are used:
//   n = 4: nu' <= 1/2 -> 1.4e-8 A;  n = 5: nu' <= 2 -> 1.7e-8 A  (corner D = 1/4, r = 1/8).
// The depth's excess takes the 7-term series (r <= 1/8, its own limit) and the node depths 8 terms
// (tail below). The general path keeps its sub-pieces at r <= 0.12 (kMaxOpacityRatio), just under 1/8.
constexpr double kDenseMaxRatio = 1.0 / 8;
constexpr double kDenseSlope4 = 0.5, kDenseSlope5 = 2.0;
// The deep box: kFastMaxDepth < D <= kDeepMaxDepth, r <= kDenseMaxRatio (mostly thin segments of dense
// matter). The bound at its corner (D = 1/2, r = 1/8) is
//   n = 4: nu' <= 1/4 -> 2.2e-8 A;  n = 5: nu' <= 1 -> 2.0e-8 A.
// The node exponentials take the 12-term series (relative 2^-12 e^(1/2) / 13! = 6.5e-14 for T <= 1/2;
// the 7-term one would leave 3.2e-7), the node depths 8 terms, and the segment's own e^-D - 1 comes from
// the series at D/2, squared (expm1NegativeUpToHalf: full precision, no libm).
constexpr double kDeepMaxDepth = 0.5;
constexpr double kDeepSlope4 = 0.25, kDeepSlope5 = 1.0;
// The thick box (docs/integrators.md, "Thick box"): kDeepMaxDepth < D <= kThickMaxDepth, r <= kDenseMaxRatio,
// nu' <= kThickSlope6, one rule, n = 6 (the moderately opaque segments of long cells: 3% of Blunt Fin's seen
// from the side, which had gone through the general path's order search). The bound at its corner (D = 2,
// r = 1/8, nu' = 1/4) is 8.0e-9 A (n = 5 there: 6.7e-7 A, n = 6 at nu' = 1/2: 2.3e-7 A, both over the
// budget). Node depths take 8 terms (tail at most 1.1e-9 D <= 2.6e-9 A, as in the deep box), node and own
// exponentials expm1NegativeUpToTwo (relative 2e-17 plus rounding): total below 1.1e-8 A.
constexpr double kThickMaxDepth = 2.0;
constexpr double kThickSlope6 = 0.25;
// fastTransmittanceDeficit's kExpTerms for the thick box: not a count of terms but expm1NegativeUpToTwo.
constexpr int kExpUpToTwo = 0;
static_assert(kFastMaxDepth <= kExpm1SeriesLimit, "every exponential of the two shallow boxes is a series");
static_assert(kThickMaxDepth <= kExpm1OctavedLimit, "the thick box's exponentials are the octaved series");
static_assert(kDeepMaxDepth <= kExpm1HalvedLimit, "the deep box's own exponential is the halved series");

// The node exponentials e^-y - 1 of the two shallow boxes (0 <= y <= kFastMaxDepth = 1/4) take 7 terms of
// the Taylor series: the tail is at most y^8 / 8! and |e^-y - 1| >= y e^-y, so the relative error is below
// 4^-7 e^(1/4) / 8! = 1.94e-9; at a node of depth T <= D it moves J by at most 1.94e-9 D, the colour by
// at most 2.2e-9 A (D / A <= 1.13 for D <= 1/4). Everywhere else the 12-term series.
//
// The fast path's sum_i w_i (e^-T(x_i) - 1) (that is 2 (J - 1)): the depth T(x) of transmittanceDeficit
// with S cut after kTerms = 5 (r <= 1/32) or 8 (r <= 1/8, the dense box) terms, evaluated for each pair of
// nodes +-x at once from its even and odd parts S(y) = y E(y^2) + y^2 O(y^2), y = rho x,
//   E(z) = 1/2 + z/12 + z^2/30 [+ z^3/56],  O(z) = 1/6 + z/20 [+ z^2/42 + z^3/72]  (1 / (j (j+1)), j = 1..kTerms),
//   T(+-x) = beta [(g0 + S(-rho) + x y E) +- (g0 x + x y^2 O)].
// The tail after kTerms terms moves a node depth by at most 2 beta r^(kTerms+1) / ((kTerms+1)(kTerms+2)(1 - r));
// relative to D = 2 beta Gm with Gm >= 2 r / 3 (nu' <= 3) that is 1.5 r^kTerms / ((kTerms+1)(kTerms+2)(1 - r)):
// 1.1e-9 at r = 1/32 with 5 terms, 1.1e-9 at r = 1/8 with 8 terms; at most 1.3e-9 A of colour either way.
// The number of node pairs and the centre node are template parameters so that the rules (n = 3: one
// pair and the centre; 4: two pairs; 5: two pairs and the centre) compile to straight code.
// kExpTerms: 7 for node depths up to 1/4 (the bound above), 12 for the deep box (depths up to 1/2),
// kExpUpToTwo for the thick box (depths up to 2).
// T is a double (the scalar fast path) or a GCC vector of doubles (the block path): one expression,
// so a lane has the scalar bits for the same configuration.
template <int kPairs, bool kCenter, int kTerms, int kExpTerms, typename T>
[[gnu::always_inline]] inline T fastTransmittanceDeficit(const GaussRule &rule, T beta, T g0, T rho) {
    static_assert(kTerms == 5 || kTerms == 8, "the two node series of the fast path");
    static_assert(kExpTerms == 7 || kExpTerms == 12 || kExpTerms == kExpUpToTwo, "the three node exponentials");
    auto nodeExp = [](T y) __attribute__((always_inline)) {
        if constexpr (kExpTerms == kExpUpToTwo) return expm1NegativeUpToTwo(y);
        else return expm1NegativeTaylor<kExpTerms>(y);
    };
    auto evenPart = [](T z) __attribute__((always_inline)) {
        if constexpr (kTerms == 5) return 1.0 / 2 + z * (1.0 / 12 + z * (1.0 / 30));
        else return (1.0 / 2 + z * (1.0 / 12)) + (z * z) * (1.0 / 30 + z * (1.0 / 56));
    };
    auto oddPart = [](T z) __attribute__((always_inline)) {
        if constexpr (kTerms == 5) return 1.0 / 6 + z * (1.0 / 20);
        else return (1.0 / 6 + z * (1.0 / 20)) + (z * z) * (1.0 / 42 + z * (1.0 / 72));
    };
    const T rho2 = rho * rho;
    const T front = g0 - rho * evenPart(rho2) + rho2 * oddPart(rho2); // g0 + S(-rho)
    T sum{};
#pragma GCC unroll 3
    for (int i = 0; i < kPairs; ++i) {
        const double x = rule.x[i];
        const T y = rho * x, z = y * y;
        const T common = front + x * y * evenPart(z), odd = x * (g0 + z * oddPart(z));
        sum += rule.w[i] * (nodeExp(beta * (common + odd)) + nodeExp(beta * (common - odd)));
    }
    if (kCenter) sum += rule.w0 * nodeExp(beta * front);
    return sum;
}

} // namespace accurate_detail

// The fast path's rules (n = 3, 4, 5 and the thick box's 6), held by reference so that the hot path skips the
// guard of the function-local static.
struct AccurateIntegrator::FastRules {
    const accurate_detail::GaussRule *rules[4];
};

} // namespace tetscan

#pragma GCC diagnostic pop

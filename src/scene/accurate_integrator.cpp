// The accurate integrator: exact emission-absorption of a segment through a piecewise-linear transfer
// function. Full derivation in docs/integrators.md; the outline, per piece of the map that the segment
// crosses (opacity a and colour c linear in the scalar, hence in the distance t):
//
//  * Optical depth, closed form. With g(a) = -ln(1 - a), the depth of a piece of length dt is
//    D = dt / unitDistance * mean of g over [a1, a2], and the mean of the convex g is
//    (G(a2) - G(a1)) / (a2 - a1) with G(a) = (1 - a) ln(1 - a) + a, or, to avoid cancellation when the
//    opacity hardly changes, the series g(am) + sum_k r^2k / (2k (2k + 1)), r = h / (1 - am)
//    (am, h: midpoint and half-change of the opacity).
//  * Emission, by parts. tau e^-T = -d/dt e^-T, so C = c1 (1 - e^-D) + (c2 - c1) (J - e^-D) with
//    J = (1/dt) integral of e^-T(t) dt, the mean transmittance: one scalar integral for all channels.
//    J has no elementary form; it is computed by Gauss-Legendre quadrature whose order comes from the
//    Bernstein-ellipse bound (Trefethen, "Is Gauss quadrature better than Clenshaw-Curtis?", SIAM
//    Review 50(1), 2008, Theorem 4.5, restated with our own constant in docs/integrators.md):
//    |error| <= M (2 + 2/(4n^2 - 1)) rho^(2 - 2n) / (rho^2 - 1) for e^-T - 1 bounded by M in E_rho.
//  * Closed forms need no quadrature: constant colour (C = c A), constant opacity (J known exactly).
//  * The hot loop calls no libm in the common case: g and e^-y - 1 come from scene/fast_extinction.h
//    (table plus series, relative errors 6e-16 and 2e-17, negligible against the 1e-7 budget).
//  * The common case itself (one piece, depth <= 1/2, r <= 1/8: 99.8% of bench_integrators' thin
//    segments) skips the order search: a fixed 3-, 4- or 5-point rule chosen by the depth, r and the
//    relative slope of tau, each proven within the bound for its whole box (docs/integrators.md,
//    "Single-piece fast path").
//  * addSegments (the renderer's call) runs that fast path four segments at a time in SIMD lanes, one rule
//    per block (docs/integrators.md, "Block path"; the argument why it keeps the bound is at BlockKernel).
#include "scene/accurate_integrator.h"

#include "core/check.h"
#include "scene/fast_extinction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

// The block path's helpers that take or return 4-double vectors (Lanes, below; also the lane templates of
// the series above and in fast_extinction.h) are all inlined into runBaseline or runAvx2 (always_inline),
// so no such vector crosses a call and GCC's psABI note (32-byte vectors are passed differently with and
// without AVX) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {

namespace {

// Sub-pieces keep r = |h| / (1 - am) at most this, for three reasons (docs/integrators.md, "Splitting"):
// the depth series converges as r^2 (seven terms then leave under 1e-16 relative), the optical-depth
// polynomial at the nodes below converges as r (kDepthTerms terms leave under 2e-15 of the depth), and
// the Bernstein ellipses the bound uses need r * sigma < 1. Just under 1/8 so that rounding of the
// geometric split point cannot push a sub-piece above 1/8.
constexpr double kMaxOpacityRatio = 0.12;
// Terms of Lambda(y) = sum_{j>=1} (rho y)^j y / (j (j+1)) kept at the quadrature nodes; the tail is
// bounded by 2 r^13 / (13 * 14 * (1 - r)) per unit of beta and enters the error budget explicitly.
constexpr int kDepthTerms = 12;
// Once the transmittance in front of the rest of a segment is below this, the rest can change the
// segment's colour by at most this much (colours are in [0, 1]): a thousandth of the budget of a fully
// opaque segment, so its colour integral is skipped (its depth is still added exactly).
constexpr double kNegligibleTransmittance = kAccurateRelativeError * 1e-3;
// A sub-piece whose depth needs more than the highest order is cut to about this depth (the bound for
// e^-T - 1 grows like e^((1 + sigma) D / 2)); at depth 2 the orders 8 to 12 suffice.
constexpr double kSplitDepth = 2.0;
// (e^x - 1) / x is increasing, so for x <= 1/2 it is at most 2 (e^(1/2) - 1) = 1.29744...; rounded up.
constexpr double kExpm1SlopeHalf = 1.2975;

struct GaussRule {
    int order = 0;
    int pairs = 0;          // nodes +-x[i], i < pairs
    bool center = false;    // odd order: a node at 0 with weight w0
    double x[10] = {}, w[10] = {}, w0 = 0;
};

constexpr std::array<int, 10> kOrders = {2, 3, 4, 5, 6, 8, 10, 12, 16, 20};

// Gauss-Legendre nodes by Newton's method on P_n in long double (Golub-Welsch would do as well); the
// initial guesses cos(pi (i - 1/4) / (n + 1/2)) are within the basin of each root (Abramowitz-Stegun 22.16.6).
GaussRule makeGaussRule(int n) {
    GaussRule rule;
    rule.order = n;
    rule.pairs = n / 2;
    rule.center = (n % 2) == 1;
    const long double pi = 3.141592653589793238462643383279502884L;
    for (int i = 1; i <= (n + 1) / 2; ++i) {
        long double x = std::cos(pi * (i - 0.25L) / (n + 0.5L)), dp = 0;
        for (int it = 0; it < 100; ++it) {
            long double p0 = 1, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1, p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1);
            const long double dx = p1 / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-19L) break;
        }
        // Recompute the derivative at the converged root for the weight 2 / ((1 - x^2) P_n'(x)^2).
        long double p0 = 1, p1 = x;
        for (int k = 2; k <= n; ++k) {
            const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
            p0 = p1, p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1);
        const long double w = 2 / ((1 - x * x) * dp * dp);
        if (rule.center && i == (n + 1) / 2) {
            rule.w0 = double(w);
        } else {
            rule.x[i - 1] = double(std::fabs(x));
            rule.w[i - 1] = double(w);
        }
    }
    return rule;
}

// One (order, rho) pair the order selection tries, with its constants precomputed.
struct Candidate {
    const GaussRule *rule;
    double sigma;        // (rho + 1/rho) / 2: E_rho lies in the disc |z| <= sigma
    double onePlusSigma; // max |z + 1| over E_rho
    double ratioLimit;   // r must be below 0.9 / sigma (keeps the logarithm's singularity outside)
    double factor;       // (2 + 2 / (4 n^2 - 1)) rho^(2 - 2n) / (rho^2 - 1)
};

struct QuadratureTables {
    std::array<GaussRule, kOrders.size()> rules;
    std::vector<Candidate> candidates; // by increasing order, then decreasing rho
    QuadratureTables() {
        // For each order, the ellipse sizes worth trying: the best rho balances rho^-2n against the
        // growth of e^-T on the ellipse, and sits near 4n / (depth); these lists cover depths from 1e-4
        // to kSplitDepth (docs/integrators.md, "Choosing the order").
        const std::vector<std::vector<double>> rhos = {
            {64, 32},         {48, 32, 24, 16}, {24, 16, 12, 8}, {16, 12, 8, 6}, {12, 8, 6, 4},
            {8, 6, 4, 3},     {8, 6, 4, 3},     {6, 4, 3, 2},    {6, 4, 3, 2},   {4, 3, 2, 1.5}};
        for (size_t i = 0; i < kOrders.size(); ++i) {
            rules[i] = makeGaussRule(kOrders[i]);
            const double n = kOrders[i];
            for (double rho : rhos[i]) {
                const double sigma = 0.5 * (rho + 1 / rho);
                const double factor = (2 + 2 / (4 * n * n - 1)) * std::pow(rho, 2 - 2 * n) / (rho * rho - 1);
                candidates.push_back({&rules[i], sigma, 1 + sigma, 0.9 / sigma, factor});
            }
        }
    }
};

const QuadratureTables &quadratureTables() {
    static const QuadratureTables tables;
    return tables;
}

// sum_{k=1}^{7} r^2k / (2k (2k+1)): mean of g over [am - h, am + h] minus g(am), r = |h| / (1 - am) <= 1/8;
// the tail is below r^16 / 272 / (1 - r^2) < 2e-17.
template <typename T> inline T meanExtinctionExcess(T r) { // T: a double or a GCC vector of doubles
    const T r2 = r * r;
    return r2 * (1.0 / 6 +
                 r2 * (1.0 / 20 + r2 * (1.0 / 42 + r2 * (1.0 / 72 + r2 * (1.0 / 110 + r2 * (1.0 / 156 + r2 / 210))))));
}

// Mean of g(a) = -ln(1 - a) over [a1, a2] (both in [0, kMaxOpacity]); see the file comment.
double meanExtinction(const ExtinctionTable &g, double a1, double a2) {
    const double am = 0.5 * (a1 + a2), h = 0.5 * (a2 - a1);
    const double r = std::fabs(h) / (1 - am);
    if (r <= 0.125) return g(am) + meanExtinctionExcess(r);
    // (G(a2) - G(a1)) / (a2 - a1) with G(a) = w ln w + a, w = 1 - a; |a2 - a1| >= 0.25 (1 - am) here, so
    // the difference loses at most a few bits.
    const double w1 = 1 - a1, w2 = 1 - a2;
    return 1 + (w2 * std::log1p(-a2) - w1 * std::log1p(-a1)) / (w1 - w2);
}

// (1 - e^-D) / D - e^-D: J - e^-D for a constant opacity (where J = (1 - e^-D) / D exactly).
double constantOpacityEmissionWeight(double depth) {
    if (depth < 0.125) {
        // sum_{k>=1} (-1)^(k+1) k D^k / (k+1)!; ten terms leave below 0.125^11 * 11 / 12! < 3e-18.
        // Horner on the coefficients k / (k+1)! (no division in the loop).
        static constexpr double kCoeff[10] = {1.0 / 2,       2.0 / 6,       3.0 / 24,       4.0 / 120,
                                              5.0 / 720,     6.0 / 5040,    7.0 / 40320,    8.0 / 362880,
                                              9.0 / 3628800, 10.0 / 39916800};
        const double x = -depth;
        double p = kCoeff[9];
        for (int k = 8; k >= 0; --k) p = p * x + kCoeff[k];
        return -p * x;
    }
    const double absorbed = -expm1Negative(depth);
    return absorbed / depth - (1 - absorbed);
}

// S(y) = sum_{j=1}^{terms} y^j / (j (j+1)), by Horner.
template <int kTerms> inline double depthSeries(double y) {
    static_assert(kTerms <= kDepthTerms, "coefficients");
    static constexpr double kCoeff[kDepthTerms] = {1.0 / 2,   1.0 / 6,   1.0 / 12,  1.0 / 20,
                                                   1.0 / 30,  1.0 / 42,  1.0 / 56,  1.0 / 72,
                                                   1.0 / 90,  1.0 / 110, 1.0 / 132, 1.0 / 156};
    double p = kCoeff[kTerms - 1];
    // Fully unrolled (GCC at -O2 keeps the loop otherwise: a fifth of the fast path's instructions).
#pragma GCC unroll 12
    for (int j = kTerms - 2; j >= 0; --j) p = p * y + kCoeff[j];
    return p * y;
}

// Fewer terms suffice for a slowly varying opacity: with r <= 1/32, six terms leave a tail (per node,
// per unit of beta) of 2 r^7 / (56 (1 - r)) < 1.1e-12, accounted for in the budget like the long one.
constexpr int kShortDepthTerms = 6;
constexpr double kShortDepthRatio = 1.0 / 32;

// The lowest-cost candidate whose bound keeps the colour error of this sub-piece within `budget`, or
// nullptr. beta = dt / (2 unitDistance), g0 = g(am), r = |h| / (1 - am), dc = max colour change.
const GaussRule *chooseRule(double beta, double g0, double r, double dc, double budget) {
    // Truncating the depth polynomial moves T at every node by at most beta * 2 r^13 / (182 (1 - r)),
    // and e^-T by no more (T >= 0); J moves by as much, the colour by dc times that.
    const double r2 = r * r, r4 = r2 * r2;
    const double truncation =
        r <= kShortDepthRatio
            ? dc * beta * 2 * (r4 * r2 * r) / ((kShortDepthTerms + 1) * (kShortDepthTerms + 2) * (1 - r))
            : dc * beta * 2 * (r4 * r4 * r4 * r) / ((kDepthTerms + 1) * (kDepthTerms + 2) * (1 - r));
    const double available = budget - truncation;
    if (!(available > 0)) return nullptr;
    for (const Candidate &c : quadratureTables().candidates) {
        if (r >= c.ratioLimit) continue;
        const double y = r * c.sigma;
        // On E_rho: |T'| <= beta (g0 + |ln(1 - rho_ z)|) <= beta (g0 + y / (1 - y)), |z + 1| <= 1 + sigma.
        const double tMax = c.onePlusSigma * beta * (g0 + y / (1 - y));
        // e^x - 1 >= x: a candidate that fails with tMax in place of e^tMax - 1 fails for certain, so it is
        // rejected before any exponential (the large ellipses of the low orders mostly end here).
        if (dc * tMax * c.factor > available) continue;
        double m;
        if (tMax <= 0.5) {
            m = kExpm1SlopeHalf * tMax;
        } else if (tMax <= 2) {
            // e^x <= (1 - x/8)^-8 for 0 <= x < 8 (from e^-y >= (1 - y/8)^8): no call into libm.
            const double q = 1 / (1 - tMax / 8), q2 = q * q, q4 = q2 * q2;
            m = q4 * q4 - 1;
        } else if (tMax < 40) {
            m = std::expm1(tMax);
        } else {
            continue; // hopeless for this rho: a smaller rho or a split will do
        }
        if (dc * m * c.factor <= available) return c.rule;
    }
    return nullptr;
}

const GaussRule &highestRule() { return quadratureTables().rules.back(); }

// sum_i w_i (e^-T(x_i) - 1) over the nodes of `rule` on [-1, 1] (that is 2 (J - 1)), with the depth from
// the sub-piece's front T(x) = beta [g0 (x + 1) + x S(rho x) + S(-rho)] and S cut after kTerms terms.
template <int kTerms> double transmittanceDeficit(const GaussRule &rule, double beta, double g0, double rho) {
    const double tail = depthSeries<kTerms>(-rho);
    auto depthAt = [&](double x) { return beta * (g0 * (x + 1) + x * depthSeries<kTerms>(rho * x) + tail); };
    double sum = 0;
    for (int i = 0; i < rule.pairs; ++i) {
        const double x = rule.x[i];
        sum += rule.w[i] * (expm1Negative(depthAt(x)) + expm1Negative(depthAt(-x)));
    }
    if (rule.center) sum += rule.w0 * expm1Negative(beta * (g0 + tail));
    return sum;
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
static_assert(kOrders[1] == 3 && kOrders[2] == 4 && kOrders[3] == 5, "fast-path rules");
static_assert(kFastMaxDepth <= kExpm1SeriesLimit, "every exponential of the two shallow boxes is a series");
static_assert(kDeepMaxDepth <= kExpm1HalvedLimit, "the deep box's own exponential is the halved series");

// e^-y - 1 for 0 <= y <= kFastMaxDepth = 1/4 by 7 terms of its Taylor series, for the nodes of the fast
// path only: the tail is at most y^8 / 8! and |e^-y - 1| >= y e^-y, so the relative error is below
// 4^-7 e^(1/4) / 8! = 1.94e-9; at a node of depth T <= D it moves J by at most 1.94e-9 D, the colour by
// at most 2.2e-9 A (D / A <= 1.13 for D <= 1/4). Everywhere else the 12-term expm1Negative.
inline double expm1NegativeNode(double y) { return expm1NegativeTaylor<7>(y); }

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
// kExpTerms: 7 for node depths up to 1/4 (expm1NegativeNode), 12 for the deep box (depths up to 1/2).
template <int kPairs, bool kCenter, int kTerms, int kExpTerms = 7>
inline double fastTransmittanceDeficit(const GaussRule &rule, double beta, double g0, double rho) {
    static_assert(kTerms == 5 || kTerms == 8, "the two node series of the fast path");
    static_assert(kExpTerms == 7 || kExpTerms == 12, "the two node exponentials");
    auto nodeExp = [](double y) {
        if constexpr (kExpTerms == 7) return expm1NegativeNode(y);
        else return expm1NegativeTaylor<12>(y);
    };
    auto evenPart = [](double z) {
        if constexpr (kTerms == 5) return 1.0 / 2 + z * (1.0 / 12 + z * (1.0 / 30));
        else return (1.0 / 2 + z * (1.0 / 12)) + (z * z) * (1.0 / 30 + z * (1.0 / 56));
    };
    auto oddPart = [](double z) {
        if constexpr (kTerms == 5) return 1.0 / 6 + z * (1.0 / 20);
        else return (1.0 / 6 + z * (1.0 / 20)) + (z * z) * (1.0 / 42 + z * (1.0 / 72));
    };
    const double rho2 = rho * rho;
    const double front = g0 - rho * evenPart(rho2) + rho2 * oddPart(rho2); // g0 + S(-rho)
    double sum = 0;
#pragma GCC unroll 2
    for (int i = 0; i < kPairs; ++i) {
        const double x = rule.x[i], y = rho * x, z = y * y;
        const double common = front + x * y * evenPart(z), odd = x * (g0 + z * oddPart(z));
        sum += rule.w[i] * (nodeExp(beta * (common + odd)) + nodeExp(beta * (common - odd)));
    }
    if (kCenter) sum += rule.w0 * nodeExp(beta * front);
    return sum;
}

// fastTransmittanceDeficit for the block path, on a GCC vector of doubles T: the same expression, lane-wise.
// (A separate copy: making the scalar one generic cost the scalar path 17 instructions per segment, its
// inlining changed.)
template <int kPairs, bool kCenter, int kTerms, int kExpTerms, typename T>
[[gnu::always_inline]] inline T fastTransmittanceDeficitLanes(const GaussRule &rule, T beta, T g0, T rho) {
    static_assert(kTerms == 5 || kTerms == 8, "the two node series of the fast path");
    static_assert(kExpTerms == 7 || kExpTerms == 12, "the two node exponentials");
    auto nodeExp = [](T y) __attribute__((always_inline)) { return expm1NegativeTaylor<kExpTerms>(y); };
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
#pragma GCC unroll 2
    for (int i = 0; i < kPairs; ++i) {
        const double x = rule.x[i];
        const T y = rho * x, z = y * y;
        const T common = front + x * y * evenPart(z), odd = x * (g0 + z * oddPart(z));
        sum += rule.w[i] * (nodeExp(beta * (common + odd)) + nodeExp(beta * (common - odd)));
    }
    if (kCenter) sum += rule.w0 * nodeExp(beta * front);
    return sum;
}

} // namespace

// ---------------------------------------------------------------------------------------------------
TransferFunctionTable::TransferFunctionTable(const TransferFunction &tf) : unitDistance_(tf.unitDistance()) {
    const std::vector<double> &bps = tf.breakpoints();
    const auto &colors = tf.colorPoints();
    const auto &opacities = tf.opacityPoints();

    // The interval [p_i, p_i+1] of a map that contains (lo, hi), or -1 / size-1 beyond the ends.
    auto intervalOf = [](const auto &pts, double mid) {
        long i = -1;
        while (size_t(i + 1) < pts.size() && pts[size_t(i + 1)].s <= mid) ++i;
        return i;
    };

    auto makePiece = [&](double lo, double hi, bool finite) {
        TransferFunctionPiece p;
        if (!finite) {
            // Beyond the end points: constant end values.
            const bool front = hi <= bps.front();
            p.sOrigin = front ? bps.front() : bps.back();
            p.alpha0 = front ? opacities.front().alpha : opacities.back().alpha;
            const ColorPoint &c = front ? colors.front() : colors.back();
            p.rgb0[0] = c.r, p.rgb0[1] = c.g, p.rgb0[2] = c.b;
            return p;
        }
        const double mid = 0.5 * (lo + hi);
        p.sOrigin = lo;
        const long io = intervalOf(opacities, mid);
        if (io < 0) {
            p.alpha0 = opacities.front().alpha;
        } else if (size_t(io) + 1 >= opacities.size()) {
            p.alpha0 = opacities.back().alpha;
        } else {
            const OpacityPoint &a = opacities[size_t(io)], &b = opacities[size_t(io) + 1];
            p.alphaSlope = (b.alpha - a.alpha) / (b.s - a.s);
            p.alpha0 = a.alpha + (lo - a.s) / (b.s - a.s) * (b.alpha - a.alpha);
        }
        const long ic = intervalOf(colors, mid);
        if (ic < 0 || size_t(ic) + 1 >= colors.size()) {
            const ColorPoint &c = ic < 0 ? colors.front() : colors.back();
            p.rgb0[0] = c.r, p.rgb0[1] = c.g, p.rgb0[2] = c.b;
        } else {
            const ColorPoint &a = colors[size_t(ic)], &b = colors[size_t(ic) + 1];
            const double span = b.s - a.s, w = (lo - a.s) / span;
            const double ar[3] = {a.r, a.g, a.b}, br[3] = {b.r, b.g, b.b};
            for (int c = 0; c < 3; ++c) {
                p.rgb0[c] = ar[c] + w * (br[c] - ar[c]);
                p.rgbSlope[c] = (br[c] - ar[c]) / span;
            }
        }
        return p;
    };

    pieces_.push_back(makePiece(-HUGE_VAL, bps.front(), false));
    for (size_t i = 0; i + 1 < bps.size(); ++i) {
        const double lo = bps[i], hi = bps[i + 1];
        boundaries_.push_back(lo);
        TransferFunctionPiece p = makePiece(lo, hi, true);
        pieces_.push_back(p);
        // Where the linear opacity crosses the clamp inside the piece, cut it: on each side the clamped
        // opacity is linear (the same coefficients; opacity() clamps).
        const double aLo = p.alpha0, aHi = p.alpha0 + p.alphaSlope * (hi - lo);
        if ((aLo > kMaxOpacity) != (aHi > kMaxOpacity) && p.alphaSlope != 0) {
            const double sCross = lo + (kMaxOpacity - aLo) / p.alphaSlope;
            if (sCross > lo && sCross < hi) {
                boundaries_.push_back(sCross);
                pieces_.push_back(p);
            }
        }
    }
    boundaries_.push_back(bps.back());
    pieces_.push_back(makePiece(bps.back(), HUGE_VAL, false));
    TETSCAN_CHECK(pieces_.size() == boundaries_.size() + 1);
    buildGrid();
}

void TransferFunctionTable::buildGrid() {
    // The binary search this replaces (std::upper_bound) cost about a fifth of the fast path's instructions
    // and, on random scalars, mispredicted branches; a branch-free halving search measured slower still.
    const double lo = boundaries_.front(), hi = boundaries_.back();
    const size_t cells = std::min<size_t>(size_t(kMaxGridCells), kGridCellsPerBoundary * boundaries_.size());
    gridOrigin_ = lo;
    gridCellsPerScalar_ = hi > lo ? double(cells) / (hi - lo) : 0; // a single boundary: one cell
    if (!std::isfinite(gridCellsPerScalar_)) gridCellsPerScalar_ = 0; // a span below 1e-308: the scans do it all
    gridLastCell_ = double(cells - 1);
    gridIndex_.resize(cells);
    for (size_t c = 0; c < cells; ++c) {
        const double edge = gridCellsPerScalar_ > 0 ? lo + double(c) / gridCellsPerScalar_ : lo;
        gridIndex_[c] = int(std::upper_bound(boundaries_.begin(), boundaries_.end(), edge) - boundaries_.begin());
    }
}

// ---------------------------------------------------------------------------------------------------
struct AccurateIntegrator::PieceState {
    double rgb[3] = {0, 0, 0};
    double transmittance = 1; // in front of the current piece, within this segment
    double depth = 0;         // total optical depth so far
    Work *work = nullptr;
};

// The fast path's rules (n = 3, 4, 5), held by reference so that the hot path skips the guard of the
// function-local static.
struct AccurateIntegrator::FastRules {
    const GaussRule *rules[3];
};

const AccurateIntegrator::FastRules &AccurateIntegrator::fastRulesInstance() {
    static const FastRules fast = {
        {&quadratureTables().rules[1], &quadratureTables().rules[2], &quadratureTables().rules[3]}};
    return fast;
}

AccurateIntegrator::AccurateIntegrator(const TransferFunction &tf)
    : table_(tf), extinction_(ExtinctionTable::instance()), fastRules_(fastRulesInstance()),
      invUnitDistance_(1 / tf.unitDistance()), useAvx2_(avx2Available()) {
    quadratureTables(); // build the static tables now, not inside the first render
}

void AccurateIntegrator::integratePiece(int k, double s1, double s2, double lengthPerScalar,
                                        PieceState &state) const {
    const double invUnit = 1 / table_.unitDistance();
    double aFront = table_.opacity(k, s1);
    const double aEnd = table_.opacity(k, s2);
    if (aFront == 0 && aEnd == 0) return; // linear and zero at both ends: zero throughout
    if (state.work) ++state.work->pieces;
    const double dtPiece = std::fabs(s2 - s1) * lengthPerScalar;
    if (state.transmittance < kNegligibleTransmittance) {
        state.depth += dtPiece * invUnit * meanExtinction(extinction_, aFront, aEnd);
        return;
    }
    double cFront[3], cEnd[3];
    table_.color(k, s1, cFront);
    table_.color(k, s2, cEnd);
    const double dcPiece = std::max({std::fabs(cEnd[0] - cFront[0]), std::fabs(cEnd[1] - cFront[1]),
                                     std::fabs(cEnd[2] - cFront[2])});
    if (dcPiece == 0 || aFront == aEnd) {
        // Closed forms: constant colour (C = c A whatever the opacity does) or constant opacity.
        const double depth = dtPiece * invUnit * meanExtinction(extinction_, aFront, aEnd);
        if (depth == 0) return;
        const double absorbed = -expm1Negative(depth);
        const double weight = dcPiece == 0 ? 0 : constantOpacityEmissionWeight(depth);
        for (int c = 0; c < 3; ++c)
            state.rgb[c] += state.transmittance * (cFront[c] * absorbed + (cEnd[c] - cFront[c]) * weight);
        state.transmittance *= 1 - absorbed;
        state.depth += depth;
        return;
    }

    // General case: sub-pieces front to back, each small enough in opacity ratio and depth for the bound.
    const double slope = (aEnd - aFront) / (s2 - s1); // opacity per unit scalar, along the segment
    double sFront = s1;
    for (;;) {
        double sBack = s2, aBack = aEnd;
        double am, h, wm, r, beta, g0, depth, absorbed, dc;
        double cBack[3];
        const GaussRule *rule = nullptr;
        for (;;) {
            am = 0.5 * (aFront + aBack), h = 0.5 * (aBack - aFront), wm = 1 - am, r = std::fabs(h) / wm;
            if (r > kMaxOpacityRatio) {
                // Cut where 1 - a reaches (1 -+ q) / (1 +- q) of its front value (q = kMaxOpacityRatio):
                // geometric steps in 1 - a, the fewest sub-pieces with ratio q near the clamp.
                const double wFront = 1 - aFront, q = kMaxOpacityRatio;
                const double wCut = h > 0 ? wFront * (1 - q) / (1 + q) : wFront * (1 + q) / (1 - q);
                const double sCut = sFront + ((1 - wCut) - aFront) / slope;
                const double sNext = ((sCut - sFront) * (sCut - sBack) < 0) ? sCut : 0.5 * (sFront + sBack);
                if (sNext != sFront && sNext != sBack) {
                    sBack = sNext;
                    aBack = table_.opacity(k, sBack);
                    continue;
                }
                // No representable cut left (a sub-piece a few ulps long): accept it as it is.
            }
            const double dt = std::fabs(sBack - sFront) * lengthPerScalar;
            beta = 0.5 * dt * invUnit;
            g0 = extinction_(am);
            depth = 2 * beta * (g0 + meanExtinctionExcess(r)); // r <= kMaxOpacityRatio here
            absorbed = -expm1Negative(depth);
            if (sBack == s2) {
                cBack[0] = cEnd[0], cBack[1] = cEnd[1], cBack[2] = cEnd[2]; // the same arithmetic, done once
            } else {
                table_.color(k, sBack, cBack);
            }
            dc = std::max({std::fabs(cBack[0] - cFront[0]), std::fabs(cBack[1] - cFront[1]),
                           std::fabs(cBack[2] - cFront[2])});
            if (depth == 0) break;
            rule = chooseRule(beta, g0, r, dc, kAccurateRelativeError * absorbed);
            if (rule) break;
            const double sCut = sFront + (sBack - sFront) * std::min(0.5, kSplitDepth / depth);
            if (sCut == sFront || sCut == sBack || r > kMaxOpacityRatio) {
                rule = &highestRule(); // cannot split further in double precision
                break;
            }
            sBack = sCut;
            aBack = table_.opacity(k, sBack);
        }

        if (depth > 0) {
            // T(x) = beta [g0 (x + 1) + x S(rho_ x) + S(-rho_)], x in [-1, 1] from front to back.
            const double rhoSigned = h / wm;
            const double sum = r <= kShortDepthRatio
                                   ? transmittanceDeficit<kShortDepthTerms>(*rule, beta, g0, rhoSigned)
                                   : transmittanceDeficit<kDepthTerms>(*rule, beta, g0, rhoSigned);
            // J - e^-D = (J - 1) - (e^-D - 1), both kept small for thin pieces.
            const double weight = 0.5 * sum + absorbed;
            for (int c = 0; c < 3; ++c)
                state.rgb[c] += state.transmittance * (cFront[c] * absorbed + (cBack[c] - cFront[c]) * weight);
            state.transmittance *= 1 - absorbed;
            state.depth += depth;
            if (state.work) {
                ++state.work->subPieces;
                state.work->maxOrder = std::max(state.work->maxOrder, rule->order);
            }
        }
        if (sBack == s2) return;
        sFront = sBack, aFront = aBack;
        cFront[0] = cBack[0], cFront[1] = cBack[1], cFront[2] = cBack[2];
        if (state.transmittance < kNegligibleTransmittance) {
            state.depth += std::fabs(s2 - sFront) * lengthPerScalar * invUnit * meanExtinction(extinction_, aFront, aEnd);
            return;
        }
    }
}

// Inlined into both callers (addSegment without the Work counters, segmentColor with them): the call
// overhead and the counters were about 8% of the fast path's instructions (callgrind).
template <bool kTrackWork>
[[gnu::always_inline]] inline bool AccurateIntegrator::singlePieceFast(int k, double sFront, double sBack,
                                                                       double length, Rgba &out,
                                                                       bool &contributes, Work *work) const {
    const double aFront = table_.opacity(k, sFront), aBack = table_.opacity(k, sBack);
    if (aFront == 0 && aBack == 0) {
        contributes = false; // linear and zero at both ends: zero throughout
        return true;
    }
    const double am = 0.5 * (aFront + aBack), h = 0.5 * (aBack - aFront), wm = 1 - am;
    const double rho = h / wm, r = std::fabs(rho); // one division (|h| / wm is the same bits)
    if (!(r <= kDenseMaxRatio)) return false;
    const bool dense = r > kFastMaxRatio;
    const double g0 = extinction_(am);
    // Mean of g over the segment (the 4-term excess keeps full precision up to r = 1/32 only).
    const double meanG = g0 + (dense ? meanExtinctionExcess(r) : meanExtinctionExcessShort(r));
    const double beta = 0.5 * length * invUnitDistance_;
    const double depth = 2 * beta * meanG;
    if (!(depth <= kDeepMaxDepth)) return false;
    const bool deep = depth > kFastMaxDepth;
    const double slope = 2 * r; // nu' Gm
    const int rule = deep    ? (slope <= kDeepSlope4 * meanG ? 1 : slope <= kDeepSlope5 * meanG ? 2 : -1)
                     : dense ? (slope <= kDenseSlope4 * meanG ? 1 : slope <= kDenseSlope5 * meanG ? 2 : -1)
                             : (slope <= kFastSlope3 * meanG   ? 0
                                : slope <= kFastSlope4 * meanG ? 1
                                : slope <= kFastSlope5 * meanG ? 2
                                                               : -1);
    if (rule < 0) return false;
    contributes = depth > 0;
    if (!contributes) return true; // a faint sliver whose depth underflows
    const double absorbed = deep ? -expm1NegativeUpToHalf(depth) : -expm1NegativeTaylor<12>(depth);
    double cFront[3], cBack[3];
    table_.color(k, sFront, cFront);
    table_.color(k, sBack, cBack);
    // Changes of finite colours are zero exactly when the colours are equal (gradual underflow); | rather
    // than || keeps the three tests free of branches.
    const double dc[3] = {cBack[0] - cFront[0], cBack[1] - cFront[1], cBack[2] - cFront[2]};
    const bool colorChanges = (dc[0] != 0) | (dc[1] != 0) | (dc[2] != 0);
    double weight = 0; // J - e^-D; not needed for a constant colour (C = c A)
    if (colorChanges) {
        if (h == 0) {
            weight = constantOpacityEmissionWeight(depth);
        } else {
            const GaussRule &nodes = *fastRules_.rules[rule];
            double sum;
            if (deep) { // node depths up to 1/2: 12-term exponentials; 8-term depth series (r <= 1/8)
                sum = rule == 1 ? fastTransmittanceDeficit<2, false, 8, 12>(nodes, beta, g0, rho)
                                : fastTransmittanceDeficit<2, true, 8, 12>(nodes, beta, g0, rho);
            } else if (dense) {
                sum = rule == 1 ? fastTransmittanceDeficit<2, false, 8>(nodes, beta, g0, rho)
                                : fastTransmittanceDeficit<2, true, 8>(nodes, beta, g0, rho);
            } else {
                sum = rule == 0   ? fastTransmittanceDeficit<1, true, 5>(nodes, beta, g0, rho)
                      : rule == 1 ? fastTransmittanceDeficit<2, false, 5>(nodes, beta, g0, rho)
                                  : fastTransmittanceDeficit<2, true, 5>(nodes, beta, g0, rho);
            }
            weight = 0.5 * sum + absorbed;
        }
    }
    out = {cFront[0] * absorbed + dc[0] * weight, cFront[1] * absorbed + dc[1] * weight,
           cFront[2] * absorbed + dc[2] * weight, absorbed};
    if (kTrackWork && work) {
        ++work->pieces;
        work->fastPath = true;
        if (colorChanges && h != 0) {
            ++work->subPieces;
            work->maxOrder = std::max(work->maxOrder, fastRules_.rules[rule]->order);
        }
    }
    return true;
}

bool AccurateIntegrator::segmentColor(double sFront, double sBack, double length, Rgba &out, Work *work) const {
    return colorOf<true>(sFront, sBack, length, out, work);
}

template <bool kTrackWork>
[[gnu::always_inline]] inline bool AccurateIntegrator::colorOf(double sFront, double sBack, double length, Rgba &out,
                                                               Work *work) const {
    if (!(length > 0)) return false;
    TETSCAN_DCHECK(std::isfinite(sFront) && std::isfinite(sBack) && std::isfinite(length));
    const int kFront = table_.pieceIndex(sFront);
    if (sFront == sBack) return homogeneousColor(kFront, sFront, length, out, kTrackWork ? work : nullptr);
    // Most segments stay in the piece they start in: check that before a second look-up.
    const std::vector<double> &pieceEnds = table_.boundaries();
    const bool sameAsFront = (kFront == 0 || pieceEnds[size_t(kFront) - 1] <= sBack) &&
                             (size_t(kFront) == pieceEnds.size() || sBack < pieceEnds[size_t(kFront)]);
    if (sameAsFront) {
        bool contributes = false;
        if (singlePieceFast<kTrackWork>(kFront, sFront, sBack, length, out, contributes, work)) return contributes;
    }
    return piecewiseColor(kFront, sameAsFront, sFront, sBack, length, out, kTrackWork ? work : nullptr);
}

bool AccurateIntegrator::homogeneousColor(int k, double s, double length, Rgba &out, Work *work) const {
    // Constant scalar: a homogeneous slab, C = c (1 - e^-D) exactly.
    const double a = table_.opacity(k, s);
    if (a == 0) return false;
    const double depth = length / table_.unitDistance() * -std::log1p(-a);
    if (depth == 0) return false;
    const double absorbed = -std::expm1(-depth);
    double rgb[3];
    table_.color(k, s, rgb);
    out = {rgb[0] * absorbed, rgb[1] * absorbed, rgb[2] * absorbed, absorbed};
    if (work) ++work->pieces;
    return true;
}

bool AccurateIntegrator::piecewiseColor(int kFront, bool sameAsFront, double sFront, double sBack, double length,
                                        Rgba &out, Work *work) const {
    PieceState state;
    state.work = work;
    const double lengthPerScalar = length / std::fabs(sBack - sFront);
    const int kBack = sameAsFront ? kFront : table_.pieceIndex(sBack);
    const std::vector<double> &bounds = table_.boundaries();
    double s1 = sFront;
    if (sBack > sFront) {
        for (int k = kFront;; ++k) {
            const double s2 = (k == kBack) ? sBack : bounds[size_t(k)];
            if (s2 != s1) integratePiece(k, s1, s2, lengthPerScalar, state);
            if (k == kBack) break;
            s1 = s2;
        }
    } else {
        for (int k = kFront;; --k) {
            const double s2 = (k == kBack) ? sBack : bounds[size_t(k) - 1];
            if (s2 != s1) integratePiece(k, s1, s2, lengthPerScalar, state);
            if (k == kBack) break;
            s1 = s2;
        }
    }
    if (!(state.depth > 0)) return false;
    out = {state.rgb[0], state.rgb[1], state.rgb[2], -expm1Negative(state.depth)};
    return true;
}

void AccurateIntegrator::addSegment(double sFront, double sBack, double length, Rgba &acc) const {
    Rgba seg;
    if (!colorOf<false>(sFront, sBack, length, seg, nullptr)) return;
    const double t = 1 - acc.a;
    acc.r += t * seg.r;
    acc.g += t * seg.g;
    acc.b += t * seg.b;
    acc.a += t * seg.a;
}

// ---- The block path (docs/integrators.md, "Block path") --------------------------------------------
// Four segments at a time. Per lane (scalar) only the gathers: the piece's coefficients (one broadcast
// when the four share a piece) and g(a_k) of the extinction knot; lane-wise, in one GCC vector of four
// doubles, the piece count and same-piece test, and exactly the fast path's arithmetic, with one
// configuration (Gauss rule, node series, node exponential) for the whole block. Lanes outside every box of
// the fast path (several pieces, a constant scalar, r or D too large, too steep, a zero length) go through
// segmentColor, out of line, when composition reaches them (so a terminated ray does not pay for them).
//
// Why one configuration per block is within the bound for every lane: each lane passed the test of its
// own box (thin: D <= 1/4, r <= 1/32, nu' <= 3; dense: D <= 1/4, r <= 1/8, nu' <= 2; deep: D <= 1/2,
// r <= 1/8, nu' <= 1). Inside one box the rules' sub-boxes share the D and r ranges and are nested in nu'
// (thin 1/8 < 1 < 3, dense 1/2 < 2, deep 1/4 < 1), so the highest rule that any lane of the box needs is
// proven, at its corner, for every lane of that box; and n = 5 is proven on the whole of every box (its
// corners are the 1.74e-8, 1.69e-8, 2.04e-8 A of the tables). The block takes:
//  * a lane in the deep box: n = 5, 8-term node depths, 12-term node exponentials (the deep box's own
//    configuration, whose n = 5 corner covers the deep lanes; the other lanes are in boxes whose n = 5
//    corners are proven with the shorter 5- or 8-term depths and 7-term exponentials, and the longer ones
//    only shrink those truncation terms: r^9 / 90 <= r^6 / 42 of the depth, 6.5e-14 <= 1.94e-9 relative);
//  * else a lane with r > 1/32 (dense): n = 4 if every lane has nu' <= 1/2 (the dense n = 4 box, which
//    contains the thin n = 3 and n = 4 lanes with nu' <= 1/2: their D and r are inside it), else n = 5;
//    8-term depths, 7-term exponentials (node depths <= D <= 1/4);
//  * else (all thin): the highest of the lanes' thin rules, 5-term depths, 7-term exponentials: each lane
//    gets its own rule or a higher one of the same box.
// The a-priori bound decreases with n at every sub-box corner concerned (the test
// FastPath.BlockRulesBoundIsAtMostTheScalarRulesBound recomputes B_n for the scalar's rule and for every
// rule the block may give that lane instead), so a lane
// is never given a weaker rule than the scalar path; the extra error terms (depth series, exponentials)
// are the ones of the box the configuration belongs to or smaller. A constant opacity (h = 0) stays in its
// lane (rho = 0: the bottom corner nu = lambda = 0 of its box, where the bound is smallest) instead of the
// scalar closed form; a constant colour gives C = c A exactly as the scalar (dc = 0).
// The opacity, the depth excess series and the segment's own e^-D - 1 are picked per lane as in
// singlePieceFast, in the same order, so A is the scalar path's bits (and termination stops at the same
// segment as a loop of addSegment); only C moves, where the block's rule differs from the scalar's.
// Determinism: the blocks are the list's segments 0-3, 4-7, ...; the lanes' arithmetic is the same IEEE
// operations in AVX2 and in SSE2 halves (no FMA: the target adds "avx2" only), so the bits depend on the
// segment list alone (not on the segment alone: the block's rule depends on its neighbours).
namespace {
using Lanes = DoubleLanes;
using LaneBits = Int64Lanes;
constexpr int kLanes = 4;
// TransferFunctionTable::pieceIndex counts up to this many boundaries; the block path counts lane-wise up to
// the same number, and calls pieceIndex per lane beyond.
constexpr size_t kCountedBoundaries = size_t(TransferFunctionTable::kCountedBoundaries);

[[gnu::always_inline]] inline Lanes broadcast(double x) { return Lanes{x, x, x, x}; }
[[gnu::always_inline]] inline Lanes absLanes(Lanes x) { // fabs: clear the sign bit
    return (Lanes)((LaneBits)x & LaneBits{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX});
}
// TransferFunctionTable::opacity's clamp, lane-wise (NaN stays NaN as there).
[[gnu::always_inline]] inline Lanes clampOpacity(Lanes a) {
    const Lanes zero = broadcast(0), top = broadcast(kMaxOpacity);
    return a < zero ? zero : (a > top ? top : a);
}

enum class LaneKind : unsigned char { kNothing, kLanes, kScalar };
} // namespace

struct AccurateIntegrator::BlockKernel {
    // The own (C, A) of up to kLanes segments, and for each how composition takes it.
    struct Block {
        alignas(32) double r[kLanes], g[kLanes], b[kLanes], a[kLanes];
        LaneKind kind[kLanes];
    };

    template <int kPairs, bool kCenter, int kTerms, int kExpTerms>
    [[gnu::always_inline]] static inline Lanes deficit(const GaussRule &rule, Lanes beta, Lanes g0, Lanes rho) {
        return fastTransmittanceDeficitLanes<kPairs, kCenter, kTerms, kExpTerms, Lanes>(rule, beta, g0, rho);
    }

    [[gnu::always_inline]] static inline void colors(const AccurateIntegrator &self, const RaySegment *seg, size_t n,
                                                     Block &out) {
        RaySegment padded[kLanes];
        if (n < kLanes) { // a short block: the missing lanes repeat the last segment with length 0 (no lane)
            for (size_t j = 0; j < kLanes; ++j)
                padded[j] = j < n ? seg[j] : RaySegment{seg[n - 1].sFront, seg[n - 1].sBack, 0.0};
            seg = padded;
        }
        const Lanes sF = {seg[0].sFront, seg[1].sFront, seg[2].sFront, seg[3].sFront};
        const Lanes sB = {seg[0].sBack, seg[1].sBack, seg[2].sBack, seg[3].sBack};
        const Lanes len = {seg[0].length, seg[1].length, seg[2].length, seg[3].length};
        // colorOf's own tests: a positive length, a varying scalar, the back in the front's piece.
        const LaneBits candidate = (len > 0) & (sF != sB);
        const TransferFunctionTable &table = self.table_;
        const std::vector<double> &ends = table.boundaries();
        std::int64_t k[kLanes];
        LaneBits inPiece;
        if (ends.size() <= kCountedBoundaries) {
            // pieceIndex's count, lane-wise: k = #{i : !(s < b_i)} = size + sum of the masks (s < b_i) (-1 or 0).
            // For sorted boundaries the back lies in the front's piece exactly when its count is the same
            // (colorOf's two tests; a NaN back counts differently or fails the boxes below).
            LaneBits below = {0, 0, 0, 0}, belowBack = {0, 0, 0, 0};
            for (double b : ends) {
                const Lanes edge = broadcast(b);
                below += sF < edge;
                belowBack += sB < edge;
            }
            inPiece = candidate & (below == belowBack);
            const LaneBits kF = std::int64_t(ends.size()) + below;
            for (int j = 0; j < kLanes; ++j) k[j] = kF[j];
        } else {
            LaneBits same;
            for (int j = 0; j < kLanes; ++j) {
                const int kj = table.pieceIndex(seg[j].sFront);
                k[j] = kj;
                same[j] = ((kj == 0 || ends[size_t(kj) - 1] <= seg[j].sBack) &&
                           (size_t(kj) == ends.size() || seg[j].sBack < ends[size_t(kj)]))
                              ? -1
                              : 0;
            }
            inPiece = candidate & same;
        }
        // The pieces' coefficients: one broadcast when the four lanes share their piece (along a ray the
        // common case), else a gather per lane. Lanes outside their piece compute on regardless (discarded).
        Lanes origin, alpha0, alphaSlope, rgb0[3], rgbSlope[3];
        if (k[0] == k[1] && k[0] == k[2] && k[0] == k[3]) {
            const TransferFunctionPiece &p = table.piece(int(k[0]));
            origin = broadcast(p.sOrigin), alpha0 = broadcast(p.alpha0), alphaSlope = broadcast(p.alphaSlope);
            for (int c = 0; c < 3; ++c) rgb0[c] = broadcast(p.rgb0[c]), rgbSlope[c] = broadcast(p.rgbSlope[c]);
        } else {
            const TransferFunctionPiece *p[kLanes] = {&table.piece(int(k[0])), &table.piece(int(k[1])),
                                                      &table.piece(int(k[2])), &table.piece(int(k[3]))};
            origin = Lanes{p[0]->sOrigin, p[1]->sOrigin, p[2]->sOrigin, p[3]->sOrigin};
            alpha0 = Lanes{p[0]->alpha0, p[1]->alpha0, p[2]->alpha0, p[3]->alpha0};
            alphaSlope = Lanes{p[0]->alphaSlope, p[1]->alphaSlope, p[2]->alphaSlope, p[3]->alphaSlope};
            for (int c = 0; c < 3; ++c) {
                rgb0[c] = Lanes{p[0]->rgb0[c], p[1]->rgb0[c], p[2]->rgb0[c], p[3]->rgb0[c]};
                rgbSlope[c] = Lanes{p[0]->rgbSlope[c], p[1]->rgbSlope[c], p[2]->rgbSlope[c], p[3]->rgbSlope[c]};
            }
        }
        // The fast path's arithmetic (singlePieceFast), lane-wise, in the same order: the opacities, depth
        // and A of a lane are singlePieceFast's bits (the depth excess and e^-D - 1 picked per lane as there).
        const Lanes dsF = sF - origin, dsB = sB - origin;
        const Lanes aFront = clampOpacity(alpha0 + alphaSlope * dsF), aBack = clampOpacity(alpha0 + alphaSlope * dsB);
        const Lanes am = 0.5 * (aFront + aBack), h = 0.5 * (aBack - aFront), wm = 1 - am;
        const Lanes rho = h / wm, r = absLanes(rho);
        const Lanes g0 = self.extinction_.lanes(am);
        const LaneBits dense = r > kFastMaxRatio;
        const Lanes meanG = g0 + (dense ? meanExtinctionExcess(r) : meanExtinctionExcessShort(r));
        const Lanes beta = 0.5 * len * self.invUnitDistance_;
        const Lanes depth = 2 * beta * meanG;
        const LaneBits deep = depth > kFastMaxDepth;
        // The union of the boxes (each box's highest slope limit, that of its n = 5 rule).
        const Lanes slope = 2 * r;
        const Lanes limit = deep ? broadcast(kDeepSlope5) : (dense ? broadcast(kDenseSlope5) : broadcast(kFastSlope5));
        const LaneBits fits =
            inPiece & (r <= kDenseMaxRatio) & (depth <= kDeepMaxDepth) & (slope <= limit * meanG);
        const LaneBits contributes = depth > 0;
        const LaneBits lanes = fits & contributes;
        // Per lane: bit 0 computed here, bit 1 contributes nothing (a zero opacity or an underflowing depth,
        // as in singlePieceFast), bits 2-6 what the block's configuration needs (see above).
        const LaneBits code = (lanes & 1) | ((fits & ~contributes) & 2) | ((lanes & deep) & 4) | ((lanes & dense) & 8) |
                              ((lanes & (slope > kDenseSlope4 * meanG)) & 16) |
                              ((lanes & (slope > kFastSlope3 * meanG)) & 32) |
                              ((lanes & (slope > kFastSlope4 * meanG)) & 64);
        std::int64_t flags = 0;
        for (int j = 0; j < kLanes; ++j) {
            const std::int64_t c = size_t(j) < n ? code[j] : 2; // a padding lane: nothing
            out.kind[j] = (c & 1) ? LaneKind::kLanes : (c & 2) ? LaneKind::kNothing : LaneKind::kScalar;
            flags |= c;
        }
        if (!(flags & 1)) return;
        const GaussRule *const *rules = self.fastRules_.rules; // n = 3, 4, 5
        Lanes absorbed, sum;
        if (flags & 4) { // a deep lane: the deep box's configuration, n = 5
            absorbed = deep ? -expm1NegativeUpToHalf(depth) : -expm1NegativeTaylor<12>(depth);
            sum = deficit<2, true, 8, 12>(*rules[2], beta, g0, rho);
        } else {
            absorbed = -expm1NegativeTaylor<12>(depth);
            if (flags & 8) { // a dense lane: n = 4 if every lane has nu' <= 1/2, else n = 5
                sum = (flags & 16) ? deficit<2, true, 8, 7>(*rules[2], beta, g0, rho)
                                   : deficit<2, false, 8, 7>(*rules[1], beta, g0, rho);
            } else { // all thin: the highest of the lanes' rules
                sum = (flags & 64)   ? deficit<2, true, 5, 7>(*rules[2], beta, g0, rho)
                      : (flags & 32) ? deficit<2, false, 5, 7>(*rules[1], beta, g0, rho)
                                     : deficit<1, true, 5, 7>(*rules[0], beta, g0, rho);
            }
        }
        const Lanes weight = 0.5 * sum + absorbed; // J - e^-D
        double *channels[3] = {out.r, out.g, out.b};
        for (int c = 0; c < 3; ++c) {
            const Lanes cFront = rgb0[c] + rgbSlope[c] * dsF, cBack = rgb0[c] + rgbSlope[c] * dsB;
            const Lanes value = cFront * absorbed + (cBack - cFront) * weight;
            std::memcpy(channels[c], &value, sizeof value);
        }
        std::memcpy(out.a, &absorbed, sizeof absorbed);
    }

    [[gnu::always_inline]] static inline size_t run(const AccurateIntegrator &self, const RaySegment *segments,
                                                    size_t count, Rgba &acc, double terminateBelow) {
        Rgba pixel = acc; // in registers across the blocks
        size_t done = 0;
        while (done < count) {
            if (1.0 - pixel.a < terminateBelow) break; // before each segment, as the default loop
            const size_t n = std::min<size_t>(kLanes, count - done);
            Block block;
            colors(self, segments + done, n, block);
            for (size_t j = 0; j < n; ++j) {
                if (j > 0 && 1.0 - pixel.a < terminateBelow) { // (j = 0 was checked before the block)
                    acc = pixel;
                    return done + j;
                }
                Rgba seg;
                if (block.kind[j] == LaneKind::kLanes) {
                    seg = {block.r[j], block.g[j], block.b[j], block.a[j]};
                } else if (block.kind[j] == LaneKind::kNothing ||
                           !self.segmentColor(segments[done + j].sFront, segments[done + j].sBack,
                                              segments[done + j].length, seg)) {
                    continue; // nothing to add: the pixel keeps its bits, as with addSegment
                }
                const double t = 1 - pixel.a; // addSegment's composition
                pixel.r += t * seg.r;
                pixel.g += t * seg.g;
                pixel.b += t * seg.b;
                pixel.a += t * seg.a;
            }
            done += n;
        }
        acc = pixel;
        return done;
    }

    // The own (C, A) of every segment as run composites them (blockSegmentColors).
    [[gnu::always_inline]] static inline size_t colorList(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba *out, bool *contributes) {
        size_t inLanes = 0;
        for (size_t base = 0; base < count; base += kLanes) {
            const size_t n = std::min<size_t>(kLanes, count - base);
            Block block;
            colors(self, segments + base, n, block);
            for (size_t j = 0; j < n; ++j) {
                const RaySegment &s = segments[base + j];
                Rgba &o = out[base + j];
                o = {};
                if (block.kind[j] == LaneKind::kLanes) {
                    o = {block.r[j], block.g[j], block.b[j], block.a[j]};
                    ++inLanes;
                }
                contributes[base + j] = block.kind[j] == LaneKind::kLanes ||
                                        (block.kind[j] == LaneKind::kScalar &&
                                         self.segmentColor(s.sFront, s.sBack, s.length, o));
            }
        }
        return inLanes;
    }
    static size_t colorListBaseline(const AccurateIntegrator &self, const RaySegment *segments, size_t count,
                                    Rgba *out, bool *contributes) {
        return colorList(self, segments, count, out, contributes);
    }
    __attribute__((target("avx2"))) static size_t colorListAvx2(const AccurateIntegrator &self,
                                                                const RaySegment *segments, size_t count, Rgba *out,
                                                                bool *contributes) {
        return colorList(self, segments, count, out, contributes);
    }

    static size_t runBaseline(const AccurateIntegrator &self, const RaySegment *segments, size_t count, Rgba &acc,
                              double terminateBelow) {
        return run(self, segments, count, acc, terminateBelow);
    }
    // AVX2 only ("fma" is not added: contraction would change the bits between the two versions).
    __attribute__((target("avx2"))) static size_t runAvx2(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba &acc, double terminateBelow) {
        return run(self, segments, count, acc, terminateBelow);
    }
};

bool AccurateIntegrator::avx2Available() {
    __builtin_cpu_init(); // needed when this runs before main (a static integrator)
    return __builtin_cpu_supports("avx2");
}

size_t AccurateIntegrator::addSegmentsWith(BlockIsa isa, const RaySegment *segments, size_t count, Rgba &acc,
                                           double terminateBelow) const {
    TETSCAN_CHECK(isa == BlockIsa::kBaseline || avx2Available());
    return isa == BlockIsa::kAvx2 ? BlockKernel::runAvx2(*this, segments, count, acc, terminateBelow)
                                  : BlockKernel::runBaseline(*this, segments, count, acc, terminateBelow);
}

size_t AccurateIntegrator::blockSegmentColors(BlockIsa isa, const RaySegment *segments, size_t count, Rgba *out,
                                              bool *contributes) const {
    TETSCAN_CHECK(isa == BlockIsa::kBaseline || avx2Available());
    return isa == BlockIsa::kAvx2 ? BlockKernel::colorListAvx2(*this, segments, count, out, contributes)
                                  : BlockKernel::colorListBaseline(*this, segments, count, out, contributes);
}

size_t AccurateIntegrator::addSegments(const RaySegment *segments, size_t count, Rgba &acc,
                                       double terminateBelow) const {
    return useAvx2_ ? BlockKernel::runAvx2(*this, segments, count, acc, terminateBelow)
                    : BlockKernel::runBaseline(*this, segments, count, acc, terminateBelow);
}

} // namespace tetscan

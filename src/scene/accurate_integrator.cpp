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
//  * The common case itself (one piece, depth <= 2, r <= 1/8: 99.8% of bench_integrators' thin
//    segments) skips the order search: a fixed 3-, 4-, 5- or 6-point rule chosen by the depth, r and the
//    relative slope of tau, each proven within the bound for its whole box (docs/integrators.md,
//    "Single-piece fast path").
//  * addSegments (the renderer's call; src/scene/accurate_block_kernel.cpp) runs that fast path four segments
//    at a time in SIMD lanes, one rule per block (docs/integrators.md, "Block path"; the argument why it
//    keeps the bound is at BlockKernel).
#include "scene/accurate_integrator.h"

#include "core/check.h"
#include "scene/accurate_integrator_detail.h"
#include "scene/fast_extinction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace tetscan {

namespace {

using namespace accurate_detail;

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

static_assert(kOrders[1] == 3 && kOrders[2] == 4 && kOrders[3] == 5 && kOrders[4] == 6, "fast-path rules");

// fastTransmittanceDeficit for one segment, left to GCC's inlining heuristics: the shared template is
// always inlined (the lanes need it), which in the seven call sites of singlePieceFast doubled the code of
// addSegment (0xb40 to 0x1b4d bytes).
template <int kPairs, bool kCenter, int kTerms, int kExpTerms>
inline double scalarTransmittanceDeficit(const GaussRule &rule, double beta, double g0, double rho) {
    return fastTransmittanceDeficit<kPairs, kCenter, kTerms, kExpTerms>(rule, beta, g0, rho);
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

const AccurateIntegrator::FastRules &AccurateIntegrator::fastRulesInstance() {
    static const FastRules fast = {{&quadratureTables().rules[1], &quadratureTables().rules[2],
                                    &quadratureTables().rules[3], &quadratureTables().rules[4]}};
    return fast;
}

AccurateIntegrator::AccurateIntegrator(const TransferFunction &tf)
    : table_(tf), extinction_(ExtinctionTable::instance()), fastRules_(fastRulesInstance()),
      invUnitDistance_(1 / tf.unitDistance()), blockIsa_(bestBlockIsa()) {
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
    if (!(depth <= kThickMaxDepth)) return false;
    const bool thick = depth > kDeepMaxDepth, deep = depth > kFastMaxDepth;
    const double slope = 2 * r; // nu' Gm
    const int rule = thick   ? (slope <= kThickSlope6 * meanG ? 3 : -1)
                     : deep  ? (slope <= kDeepSlope4 * meanG ? 1 : slope <= kDeepSlope5 * meanG ? 2 : -1)
                     : dense ? (slope <= kDenseSlope4 * meanG ? 1 : slope <= kDenseSlope5 * meanG ? 2 : -1)
                             : (slope <= kFastSlope3 * meanG   ? 0
                                : slope <= kFastSlope4 * meanG ? 1
                                : slope <= kFastSlope5 * meanG ? 2
                                                               : -1);
    if (rule < 0) return false;
    contributes = depth > 0;
    if (!contributes) return true; // a faint sliver whose depth underflows
    const double absorbed = thick  ? -expm1NegativeUpToTwo(depth)
                            : deep ? -expm1NegativeUpToHalf(depth)
                                   : -expm1NegativeTaylor<12>(depth);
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
            if (thick) { // node depths up to 2: the octaved exponentials; 8-term depth series (r <= 1/8)
                sum = scalarTransmittanceDeficit<3, false, 8, kExpUpToTwo>(nodes, beta, g0, rho);
            } else if (deep) { // node depths up to 1/2: 12-term exponentials; 8-term depth series (r <= 1/8)
                sum = rule == 1 ? scalarTransmittanceDeficit<2, false, 8, 12>(nodes, beta, g0, rho)
                                : scalarTransmittanceDeficit<2, true, 8, 12>(nodes, beta, g0, rho);
            } else if (dense) {
                sum = rule == 1 ? scalarTransmittanceDeficit<2, false, 8, 7>(nodes, beta, g0, rho)
                                : scalarTransmittanceDeficit<2, true, 8, 7>(nodes, beta, g0, rho);
            } else {
                sum = rule == 0   ? scalarTransmittanceDeficit<1, true, 5, 7>(nodes, beta, g0, rho)
                      : rule == 1 ? scalarTransmittanceDeficit<2, false, 5, 7>(nodes, beta, g0, rho)
                                  : scalarTransmittanceDeficit<2, true, 5, 7>(nodes, beta, g0, rho);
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
    // (The piece loop below would never reach the piece of a NaN, nor end a segment of infinite length.)
    if (!integrableSegment(sFront, sBack, length)) return false;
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

} // namespace tetscan

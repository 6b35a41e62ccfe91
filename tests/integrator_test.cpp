// The production integrators against closed forms and against a long-double reference written here,
// independent of the implementation (its own map evaluation, its own quadrature nodes).
#include "core/error.h"
#include "scene/accurate_integrator.h"
#include "scene/fast_extinction.h"
#include "scene/integrator.h"
#include "scene/midpoint_integrator.h"
#include "scene/transfer_function.h"

#include <gtest/gtest.h>

// The lane tests pass 4-double GCC vectors to always-inlined helpers; no vector crosses a real call, so GCC's
// psABI note (such vectors are passed differently with and without AVX) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace tetscan {
namespace {

using Real = long double;

// ---- The reference: piecewise-linear maps in long double, adaptive Gauss-Legendre (below).
struct ReferenceTf {
    std::vector<ColorPoint> colors;
    std::vector<OpacityPoint> opacities;
    Real unit;
    explicit ReferenceTf(const TransferFunction &tf)
        : colors(tf.colorPoints()), opacities(tf.opacityPoints()), unit(tf.unitDistance()) {}

    template <typename P, typename F> static Real interpolate(const std::vector<P> &pts, Real s, F value) {
        if (s <= pts.front().s) return value(pts.front());
        if (s >= pts.back().s) return value(pts.back());
        size_t k = 0;
        while (k + 1 < pts.size() && pts[k + 1].s <= s) ++k;
        const P &a = pts[k], &b = pts[k + 1];
        return value(a) + (s - Real(a.s)) / (Real(b.s) - Real(a.s)) * (value(b) - value(a));
    }
    Real alpha(Real s) const {
        return std::min<Real>(interpolate(opacities, s, [](const OpacityPoint &p) { return Real(p.alpha); }),
                              Real(kMaxOpacity));
    }
    Real tau(Real s) const { return -std::log1p(-alpha(s)) / unit; }
    Real color(Real s, int c) const {
        return interpolate(colors, s, [c](const ColorPoint &p) { return Real(c == 0 ? p.r : c == 1 ? p.g : p.b); });
    }
    // Scalars where the integrand is not smooth: control points and clamp crossings.
    std::vector<Real> kinks() const {
        std::vector<Real> k;
        for (const auto &c : colors) k.push_back(c.s);
        for (size_t i = 0; i < opacities.size(); ++i) {
            k.push_back(opacities[i].s);
            if (i + 1 < opacities.size()) {
                const Real a0 = opacities[i].alpha, a1 = opacities[i + 1].alpha, m = Real(kMaxOpacity);
                if ((a0 - m) * (a1 - m) < 0)
                    k.push_back(opacities[i].s + (m - a0) / (a1 - a0) * (Real(opacities[i + 1].s) - opacities[i].s));
            }
        }
        return k;
    }
};

struct Gauss {
    std::vector<Real> x, w;
    explicit Gauss(int n) {
        for (int i = 0; i < n; ++i) {
            Real z = std::cos(3.14159265358979323846264L * (i + 0.75L) / (n + 0.5L)), dp = 0;
            for (int it = 0; it < 60; ++it) {
                Real p0 = 1, p1 = z;
                for (int k = 2; k <= n; ++k) {
                    Real p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                    p0 = p1, p1 = p2;
                }
                dp = n * (z * p1 - p0) / (z * z - 1);
                z -= p1 / dp;
            }
            x.push_back(z);
            w.push_back(2 / ((1 - z * z) * dp * dp));
        }
    }
};

struct RefResult {
    Real rgb[3] = {0, 0, 0}, a = 0;
};

// Adaptive: an interval is accepted when one 12-point Gauss-Legendre rule over it and one over each half
// agree to 1e-16 (colour and depth); otherwise each half is refined, front half first so that the depth
// in front of every node is known. The depth from the interval start to a node has its own rule.
struct RefInterval {
    Real rgb[3] = {0, 0, 0}, depth = 0;
};

RefResult referenceSegment(const ReferenceTf &tf, double sF, double sB, double length) {
    static const Gauss gauss(12);
    const Real kAccept = 1e-16L; // far below the 1e-7 the integrator is checked against
    auto scalarAt = [&](Real t) { return sF + (Real(sB) - sF) * (t / length); };
    auto depthOver = [&](Real t0, Real t1) {
        const Real h = (t1 - t0) / 2, m = (t1 + t0) / 2;
        Real sum = 0;
        for (size_t p = 0; p < gauss.x.size(); ++p) sum += gauss.w[p] * tf.tau(scalarAt(m + h * gauss.x[p]));
        return h * sum;
    };
    auto once = [&](Real t0, Real t1, Real depthFront) {
        RefInterval r;
        const Real h = (t1 - t0) / 2, m = (t1 + t0) / 2;
        for (size_t q = 0; q < gauss.x.size(); ++q) {
            const Real t = m + h * gauss.x[q], s = scalarAt(t);
            const Real weight = h * gauss.w[q] * tf.tau(s) * std::exp(-(depthFront + depthOver(t0, t)));
            for (int ch = 0; ch < 3; ++ch) r.rgb[ch] += weight * tf.color(s, ch);
        }
        r.depth = depthOver(t0, t1);
        return r;
    };
    std::function<RefInterval(Real, Real, Real, const RefInterval &, int)> refine =
        [&](Real t0, Real t1, Real depthFront, const RefInterval &whole, int level) {
            const Real tm = (t0 + t1) / 2;
            const RefInterval front = once(t0, tm, depthFront);
            const RefInterval back = once(tm, t1, depthFront + front.depth);
            RefInterval both;
            Real diff = std::fabs(front.depth + back.depth - whole.depth);
            for (int ch = 0; ch < 3; ++ch) {
                both.rgb[ch] = front.rgb[ch] + back.rgb[ch];
                diff = std::max(diff, std::fabs(both.rgb[ch] - whole.rgb[ch]));
            }
            both.depth = front.depth + back.depth;
            if (diff < kAccept || level > 60) return both;
            const RefInterval f = refine(t0, tm, depthFront, front, level + 1);
            const RefInterval b = refine(tm, t1, depthFront + f.depth, back, level + 1);
            for (int ch = 0; ch < 3; ++ch) both.rgb[ch] = f.rgb[ch] + b.rgb[ch];
            both.depth = f.depth + b.depth;
            return both;
        };

    std::vector<Real> cuts = {0, Real(length)};
    if (sF != sB)
        for (Real k : tf.kinks()) {
            const Real t = (k - sF) / (Real(sB) - sF) * length;
            if (t > 0 && t < length) cuts.push_back(t);
        }
    std::sort(cuts.begin(), cuts.end());
    RefResult r;
    Real depth = 0;
    for (size_t c = 0; c + 1 < cuts.size(); ++c) {
        const RefInterval whole = once(cuts[c], cuts[c + 1], depth);
        const RefInterval got = refine(cuts[c], cuts[c + 1], depth, whole, 0);
        for (int ch = 0; ch < 3; ++ch) r.rgb[ch] += got.rgb[ch];
        depth += got.depth;
    }
    r.a = -std::expm1(-depth);
    return r;
}

double maxChannelError(const Rgba &got, const RefResult &want) {
    return double(std::max({std::fabs(got.r - want.rgb[0]), std::fabs(got.g - want.rgb[1]),
                            std::fabs(got.b - want.rgb[2]), std::fabs(got.a - want.a)}));
}

Rgba segmentOf(const SegmentIntegrator &integrator, double sF, double sB, double length) {
    Rgba acc;
    integrator.addSegment(sF, sB, length, acc);
    return acc;
}

TransferFunction rampTf(double unit = 1.0) {
    return TransferFunction({{0, 0.1, 0.2, 0.9}, {1, 0.9, 0.5, 0.1}}, {{0, 0.0}, {1, 0.8}}, unit);
}

// A random map with 2 to 7 points per list, steps included, on [0, 1].
TransferFunction randomTf(std::mt19937_64 &rng) {
    std::uniform_real_distribution<double> u(0, 1);
    auto scalars = [&](int n) {
        std::vector<double> s(static_cast<size_t>(n));
        for (double &v : s) v = u(rng);
        std::sort(s.begin(), s.end());
        if (n > 2 && u(rng) < 0.3) s[1] = s[2]; // a step
        return s;
    };
    std::uniform_int_distribution<int> count(2, 7);
    std::vector<ColorPoint> colors;
    for (double s : scalars(count(rng))) colors.push_back({s, u(rng), u(rng), u(rng)});
    std::vector<OpacityPoint> opacities;
    for (double s : scalars(count(rng))) {
        double a = u(rng);
        if (u(rng) < 0.15) a = 0;
        if (u(rng) < 0.1) a = 1;
        opacities.push_back({s, a});
    }
    return TransferFunction(colors, opacities, std::exp(std::uniform_real_distribution<double>(-2, 1)(rng)));
}

// ---- Closed forms --------------------------------------------------------------------------------
TEST(Integrator, HomogeneousSlabMatchesClosedForm) {
    const TransferFunction tf = rampTf(0.5);
    for (const char *name : {"accurate", "midpoint"}) {
        auto integ = makeIntegrator(name, tf);
        for (double s : {-1.0, 0.0, 0.3, 0.77, 1.0, 2.0})
            for (double length : {1e-6, 0.01, 0.4, 3.0}) {
                const Rgba got = segmentOf(*integ, s, s, length);
                double c[3];
                tf.color(s, c);
                const double alpha = 1 - std::exp(-tf.extinction(s) * length);
                // Both are exact here; 4 ulps of a value in [0, 1] cover the differently ordered arithmetic.
                const double tol = 4 * 2.2e-16;
                EXPECT_NEAR(got.a, alpha, tol) << name << " s=" << s << " L=" << length;
                EXPECT_NEAR(got.r, c[0] * alpha, tol);
                EXPECT_NEAR(got.g, c[1] * alpha, tol);
                EXPECT_NEAR(got.b, c[2] * alpha, tol);
            }
    }
}

TEST(Integrator, LinearFieldThroughOneLinearPieceMatchesReference) {
    const TransferFunction tf = rampTf();
    const ReferenceTf ref(tf);
    AccurateIntegrator accurate(tf);
    for (double length : {0.01, 0.3, 1.0, 4.0}) {
        const Rgba got = segmentOf(accurate, 0.2, 0.9, length);
        const RefResult want = referenceSegment(ref, 0.2, 0.9, length);
        EXPECT_LE(maxChannelError(got, want), kAccurateRelativeError * double(want.a)) << "L=" << length;
        // And back to front along the same line: a different integral, equally exact.
        const Rgba back = segmentOf(accurate, 0.9, 0.2, length);
        const RefResult wantBack = referenceSegment(ref, 0.9, 0.2, length);
        EXPECT_LE(maxChannelError(back, wantBack), kAccurateRelativeError * double(wantBack.a));
        EXPECT_NEAR(back.a, got.a, 1e-15); // opacity does not depend on the direction
    }
}

TEST(Integrator, LinearOpacityDepthHasClosedForm) {
    // Opacity 0 -> a over the segment, constant colour: A = 1 - exp(-L/u * ((1-a) ln(1-a) + a) / a).
    const double a = 0.6, u = 0.7, length = 1.3;
    const TransferFunction tf({{0, 0.25, 0.5, 0.75}}, {{0, 0.0}, {1, a}}, u);
    AccurateIntegrator accurate(tf);
    const Rgba got = segmentOf(accurate, 0, 1, length);
    const double depth = length / u * ((1 - a) * std::log(1 - a) + a) / a;
    const double alpha = 1 - std::exp(-depth);
    EXPECT_NEAR(got.a, alpha, 1e-15);
    EXPECT_NEAR(got.r, 0.25 * alpha, 1e-15);
    EXPECT_NEAR(got.b, 0.75 * alpha, 1e-15);
}

TEST(Integrator, SegmentCrossingSeveralBreakpointsAndASteps) {
    // Five opacity points with a step at 0.5, colours with their own breakpoints, scalars beyond both ends.
    const TransferFunction tf({{0.1, 1, 0, 0}, {0.35, 0, 1, 0}, {0.8, 0, 0, 1}},
                              {{0, 0.05}, {0.25, 0.4}, {0.5, 0.1}, {0.5, 0.9}, {0.75, 0.3}, {1, 0.6}}, 0.5);
    const ReferenceTf ref(tf);
    AccurateIntegrator accurate(tf);
    MidpointIntegrator midpoint(tf);
    for (auto [sF, sB] : {std::pair{-0.5, 1.5}, std::pair{1.5, -0.5}, std::pair{0.3, 0.7}, std::pair{0.5, 0.2}}) {
        const RefResult want = referenceSegment(ref, sF, sB, 0.8);
        const Rgba got = segmentOf(accurate, sF, sB, 0.8);
        AccurateIntegrator::Work work;
        Rgba own;
        ASSERT_TRUE(accurate.segmentColor(sF, sB, 0.8, own, &work));
        EXPECT_GE(work.pieces, 3) << "the segment crosses several pieces";
        EXPECT_LE(maxChannelError(got, want), kAccurateRelativeError * double(want.a)) << sF << " -> " << sB;
        // The paper's one sample cannot see the breakpoints: its error here is large.
        EXPECT_GT(maxChannelError(segmentOf(midpoint, sF, sB, 0.8), want), 1e-3);
    }
}

TEST(Integrator, ZeroOpacityLeavesThePixelUnchangedBitForBit) {
    const TransferFunction transparent({{0, 1, 1, 1}, {1, 0, 0, 0}}, {{0, 0.0}, {1, 0.0}}, 1.0);
    // Zero on [0, 0.4], non-zero beyond: a segment inside the zero part contributes nothing either.
    const TransferFunction partly({{0, 1, 1, 1}, {1, 0, 0, 0}}, {{0, 0.0}, {0.4, 0.0}, {1, 0.9}}, 1.0);
    for (const char *name : {"accurate", "midpoint"})
        for (const TransferFunction *tf : {&transparent, &partly}) {
            auto integ = makeIntegrator(name, *tf);
            Rgba acc{0.1, -0.0, 0.3, 0.25}, before = acc;
            integ->addSegment(0.0, 0.4, 2.0, acc);
            integ->addSegment(0.4, 0.0, 5.0, acc);
            integ->addSegment(0.2, 0.2, 1.0, acc);
            integ->addSegment(-3.0, 0.1, 1.0, acc);
            EXPECT_EQ(std::memcmp(&acc, &before, sizeof acc), 0) << name;
        }
}

TEST(Integrator, ZeroLengthContributesNothing) {
    const TransferFunction tf = rampTf();
    for (const char *name : {"accurate", "midpoint"}) {
        auto integ = makeIntegrator(name, tf);
        Rgba acc{0.2, 0.3, 0.4, 0.5}, before = acc;
        integ->addSegment(0.1, 0.9, 0.0, acc);
        integ->addSegment(0.5, 0.5, 0.0, acc);
        EXPECT_EQ(std::memcmp(&acc, &before, sizeof acc), 0) << name;
    }
}

// A segment whose scalars or length are not finite (which validated meshes never produce) contributes nothing, in
// every integrator and through the block path: the accurate integrator's piece loop used to spin for ever on a NaN
// back scalar (it never reached the piece a NaN "lies" in).
TEST(Integrator, NonFiniteSegmentsContributeNothingAndReturn) {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const TransferFunction tf({{0.1, 1, 0, 0}, {0.35, 0, 1, 0}, {0.8, 0, 0, 1}},
                              {{0.1, 0.05}, {0.5, 0.6}, {0.9, 0.2}}, 1.0);
    const RaySegment bad[] = {{0.5, nan, 1.0}, {nan, 0.5, 1.0}, {nan, nan, 1.0}, {0.2, inf, 1.0},
                              {-inf, 0.7, 1.0}, {0.3, 0.6, inf}, {0.3, 0.3, inf}, {0.3, 0.6, nan}};
    for (const char *name : {"accurate", "midpoint", "preintegrated"}) {
        auto integ = makeIntegrator(name, tf);
        for (const RaySegment &b : bad) {
            Rgba acc{0.1, 0.2, 0.3, 0.4}, before = acc;
            integ->addSegment(b.sFront, b.sBack, b.length, acc);
            EXPECT_EQ(std::memcmp(&acc, &before, sizeof acc), 0)
                << name << ": (" << b.sFront << ", " << b.sBack << ", " << b.length << ")";
        }
        // A ray with the bad segments among good ones: the same pixel as the good ones alone (block path).
        std::vector<RaySegment> mixed, good;
        for (int i = 0; i < 24; ++i) {
            const RaySegment g{0.15 + 0.03 * i, 0.17 + 0.03 * i, 0.05};
            good.push_back(g);
            mixed.push_back(g);
            mixed.push_back(bad[size_t(i) % (sizeof bad / sizeof bad[0])]);
        }
        Rgba withBad, withoutBad;
        integ->addSegments(mixed.data(), mixed.size(), withBad, 0.0);
        integ->addSegments(good.data(), good.size(), withoutBad, 0.0);
        EXPECT_EQ(std::memcmp(&withBad, &withoutBad, sizeof withBad), 0) << name;
        EXPECT_GT(withoutBad.a, 0.0) << name;
    }
}

TEST(Integrator, OpacityOneIsClampedAndFinite) {
    const double u = 2.0;
    const TransferFunction opaque({{0, 0.5, 0.6, 0.7}}, {{0, 1.0}, {1, 1.0}}, u);
    AccurateIntegrator accurate(opaque);
    for (double length : {u, 10 * u}) {
        const Rgba got = segmentOf(accurate, 0.1, 0.9, length);
        const double alpha = 1 - std::pow(1 - kMaxOpacity, length / u); // tau = -ln(1e-6) / u
        EXPECT_NEAR(got.a, alpha, 1e-15);
        EXPECT_NEAR(got.g, 0.6 * alpha, 1e-15);
    }
    // A ramp into the clamp: opacity crosses 1 - 1e-6 inside the segment, colour varies.
    const TransferFunction ramp({{0, 1, 0, 0}, {1, 0, 0, 1}}, {{0, 0.9}, {1, 1.0}}, 0.05);
    const ReferenceTf ref(ramp);
    AccurateIntegrator rampIntegrator(ramp);
    for (auto [sF, sB] : {std::pair{0.9, 1.0}, std::pair{1.0, 0.0}, std::pair{0.99999, 0.999999}}) {
        const RefResult want = referenceSegment(ref, sF, sB, 0.3);
        const Rgba got = segmentOf(rampIntegrator, sF, sB, 0.3);
        EXPECT_TRUE(std::isfinite(got.r) && std::isfinite(got.a));
        EXPECT_LE(maxChannelError(got, want), kAccurateRelativeError * double(want.a)) << sF << " -> " << sB;
    }
}

TEST(Integrator, ManySmallSegmentsCompositeToOneLong) {
    const TransferFunction tf({{0, 0.1, 0.2, 0.9}, {0.5, 0.9, 0.9, 0.2}, {1, 0.9, 0.5, 0.1}},
                              {{0, 0.1}, {0.6, 0.7}, {1, 0.3}}, 0.4);
    for (const char *name : {"accurate"}) {
        auto integ = makeIntegrator(name, tf);
        const double sF = 0.05, sB = 0.95, length = 1.7;
        const Rgba whole = segmentOf(*integ, sF, sB, length);
        Rgba acc;
        const int n = 1000;
        for (int i = 0; i < n; ++i) {
            const double s0 = sF + (sB - sF) * i / n, s1 = sF + (sB - sF) * (i + 1) / n;
            integ->addSegment(s0, s1, length / n, acc);
        }
        EXPECT_NEAR(acc.r, whole.r, 1e-6);
        EXPECT_NEAR(acc.g, whole.g, 1e-6);
        EXPECT_NEAR(acc.b, whole.b, 1e-6);
        EXPECT_NEAR(acc.a, whole.a, 1e-6);
    }
}

TEST(Integrator, RandomSegmentsStayWithinTheBoundAndMidpointErrorIsReported) {
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> u(0, 1);
    double worstAccurate = 0, worstRelative = 0, worstMidpoint = 0;
    const int kTfs = 60, kSegments = 50; // 3000 segments
    for (int t = 0; t < kTfs; ++t) {
        const TransferFunction tf = randomTf(rng);
        const ReferenceTf ref(tf);
        AccurateIntegrator accurate(tf);
        MidpointIntegrator midpoint(tf);
        for (int i = 0; i < kSegments; ++i) {
            const double sF = u(rng) * 1.4 - 0.2, sB = (u(rng) < 0.1) ? sF : u(rng) * 1.4 - 0.2;
            const double length = std::exp(std::uniform_real_distribution<double>(-6, 1.5)(rng));
            const RefResult want = referenceSegment(ref, sF, sB, length);
            const double errAccurate = maxChannelError(segmentOf(accurate, sF, sB, length), want);
            worstAccurate = std::max(worstAccurate, errAccurate);
            if (want.a > 0) worstRelative = std::max(worstRelative, errAccurate / double(want.a));
            worstMidpoint = std::max(worstMidpoint, maxChannelError(segmentOf(midpoint, sF, sB, length), want));
            // The documented guarantee, plus a few ulps of rounding in the closed forms.
            ASSERT_LE(errAccurate, kAccurateRelativeError * double(want.a) + 1e-14)
                << "tf " << t << " segment " << sF << " -> " << sB << " L=" << length;
        }
    }
    std::printf("[ measured ] accurate: max error %.3g (max %.3g of the segment opacity); midpoint: max error %.3g\n",
                worstAccurate, worstRelative, worstMidpoint);
    EXPECT_LE(worstAccurate, 1e-6);
    EXPECT_GT(worstMidpoint, 100 * worstAccurate);
}

TEST(Integrator, PixelOfThousandsOfSegmentsWithin1e6OfReference) {
    std::mt19937_64 rng(7);
    const TransferFunction tf = randomTf(rng);
    const ReferenceTf ref(tf);
    AccurateIntegrator accurate(tf);
    // A ray through 3000 cells of a smooth field: segment ends share scalars.
    Rgba acc;
    Real refRgb[3] = {0, 0, 0}, refA = 0;
    double s = 0.5;
    std::normal_distribution<double> step(0, 0.02);
    for (int i = 0; i < 3000; ++i) {
        const double next = std::clamp(s + step(rng), -0.1, 1.1), length = 0.002;
        accurate.addSegment(s, next, length, acc);
        const RefResult seg = referenceSegment(ref, s, next, length);
        for (int c = 0; c < 3; ++c) refRgb[c] += (1 - refA) * seg.rgb[c];
        refA += (1 - refA) * seg.a;
        s = next;
    }
    EXPECT_NEAR(acc.r, double(refRgb[0]), 1e-6);
    EXPECT_NEAR(acc.g, double(refRgb[1]), 1e-6);
    EXPECT_NEAR(acc.b, double(refRgb[2]), 1e-6);
    EXPECT_NEAR(acc.a, double(refA), 1e-6);
}

TEST(Integrator, CommonCaseUsesALowOrder) {
    // A thin segment inside one piece: the bound must not demand more than a handful of nodes.
    const TransferFunction tf = rampTf(1.0);
    AccurateIntegrator accurate(tf);
    AccurateIntegrator::Work work;
    Rgba out;
    ASSERT_TRUE(accurate.segmentColor(0.40, 0.42, 0.05, out, &work));
    EXPECT_EQ(work.pieces, 1);
    EXPECT_EQ(work.subPieces, 1);
    EXPECT_GE(work.maxOrder, 2);
    EXPECT_LE(work.maxOrder, 4);
}

TEST(Integrator, SameInputsGiveSameBits) {
    std::mt19937_64 rng(3);
    const TransferFunction tf = randomTf(rng);
    auto a = makeIntegrator("accurate", tf), b = makeIntegrator("accurate", tf);
    Rgba x, y;
    for (int i = 0; i < 100; ++i) {
        const double s0 = 0.01 * i, s1 = 1 - 0.007 * i;
        a->addSegment(s0, s1, 0.03, x);
        b->addSegment(s0, s1, 0.03, y);
    }
    EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
}

TEST(Integrator, FactoryKnowsTheNamesAndRejectsOthers) {
    const TransferFunction tf = rampTf();
    EXPECT_EQ(std::string(kDefaultIntegrator), "accurate");
    for (const std::string &name : integratorNames()) EXPECT_EQ(makeIntegrator(name, tf)->name(), name);
    try {
        makeIntegrator("simpson", tf);
        FAIL() << "expected UsageError";
    } catch (const UsageError &e) {
        EXPECT_STREQ(e.what(), "unknown integrator \"simpson\" (known: accurate, midpoint, preintegrated[:N])");
        EXPECT_EQ(e.exitCode(), kExitUsage);
    }
}

// ---- The libm-free helpers of the hot path (scene/fast_extinction.h) -------------------------------
// Rounding allowance on top of each stated truncation bound: every helper is a table value (within
// 1 ulp) plus a Horner sum of at most 12 steps whose partial sums stay within a factor 2 of the result,
// so 16 ulps of the result (16 * 2^-53 = 1.8e-15 relative) covers the rounding with margin.
constexpr double kHelperRounding = 16 * 0x1p-53;

TEST(TransferFunctionTable, PieceIndexIsTheUpperBoundOfTheBoundaries) {
    // The look-up (a count of the boundaries up to 8 of them, a grid above) must give exactly
    // std::upper_bound's index: at every boundary and its neighbours,
    // at the grid's cell edges, far outside, at +-inf and NaN, on random maps with steps and clamp
    // crossings, on a single-point map, and on a map whose points are a few ulps apart.
    std::mt19937_64 rng(20261215);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    std::vector<TransferFunction> maps;
    for (int t = 0; t < 60; ++t) maps.push_back(randomTf(rng));
    maps.push_back(TransferFunction({{0.5, 1, 1, 1}}, {{0.5, 0.5}}, 1.0));
    const double x = 0.3;
    maps.push_back(TransferFunction({{x, 0, 0, 0}, {std::nextafter(x, 1.0), 1, 1, 1}, {1, 1, 1, 1}},
                                    {{x, 0.0}, {std::nextafter(std::nextafter(x, 1.0), 1.0), 1.0}}, 1.0));
    maps.push_back(TransferFunction({{-1e300, 0, 0, 0}, {1e300, 1, 1, 1}}, {{0, 0.0}, {1e-300, 1.0}}, 1.0));
    // Many points (the grid rather than the count of boundaries): uneven gaps, steps, clamp crossings.
    std::vector<ColorPoint> manyColors;
    std::vector<OpacityPoint> manyOpacities;
    double at = 0;
    for (int i = 0; i < 60; ++i) {
        at += i % 7 == 3 ? 0.0 : std::exp(std::uniform_real_distribution<double>(-12, 0)(rng));
        manyColors.push_back({at, 0.5, 0.5, 0.5});
        manyOpacities.push_back({at + 1e-3, i % 2 == 0 ? 0.0 : 1.0});
    }
    maps.push_back(TransferFunction(manyColors, manyOpacities, 1.0));
    size_t checked = 0, gridMaps = 0;
    for (const TransferFunction &tf : maps) {
        const TransferFunctionTable table(tf);
        const std::vector<double> &b = table.boundaries();
        gridMaps += b.size() > 8 ? 1 : 0;
        std::vector<double> probes = {-HUGE_VAL, HUGE_VAL, std::numeric_limits<double>::quiet_NaN(), -1e308, 1e308,
                                      0.0, -0.0};
        for (double v : b)
            for (double p : {v, std::nextafter(v, -HUGE_VAL), std::nextafter(v, HUGE_VAL)}) probes.push_back(p);
        const double lo = b.front(), hi = b.back();
        for (int c = 0; c <= 64; ++c) probes.push_back(lo + (hi - lo) * c / 64); // around the cell edges
        for (int i = 0; i < 2000; ++i) probes.push_back(lo + (hi - lo) * u(rng));
        for (double p : probes) {
            const int want = int(std::upper_bound(b.begin(), b.end(), p) - b.begin());
            ASSERT_EQ(table.pieceIndex(p), want) << "s = " << p << " of " << b.size() << " boundaries";
            ++checked;
        }
    }
    EXPECT_GT(checked, size_t(100000));
    EXPECT_GE(gridMaps, size_t(5)); // both ways of the look-up are exercised (the count up to 8 boundaries)
}

TEST(FastExtinction, MatchesLongDoubleLogFromZeroToTheClamp) {
    const ExtinctionTable &g = ExtinctionTable::instance();
    std::vector<double> as = {0.0, 1e-300, 1e-17, 1e-9, 1e-4, 1.0 / 256, std::nextafter(1.0 / 256, 1.0),
                              std::nextafter(1.0 / 256, 0.0), 0.5, 0.75, 1 - 1e-3, kMaxOpacity,
                              std::nextafter(kMaxOpacity, 0.0)};
    // Both ends of every knot's slice (w = 2^e (1 + j/128)), where |v| is largest.
    for (int e = -20; e < 0; ++e)
        for (int j = 0; j < 128; ++j) {
            const double w = std::ldexp(1 + j / 128.0, e);
            for (double x : {std::nextafter(w, 0.0), w, std::nextafter(w, 2.0)})
                if (1 - x >= 0 && 1 - x <= kMaxOpacity) as.push_back(1 - x);
        }
    std::mt19937_64 rng(11);
    for (int i = 0; i < 20000; ++i) {
        // Log-uniform in a near 0 and in 1 - a near 1.
        const double x = std::exp(std::uniform_real_distribution<double>(std::log(1e-6), 0)(rng));
        as.push_back(x <= kMaxOpacity ? x : kMaxOpacity);
        as.push_back(1 - x <= kMaxOpacity ? 1 - x : kMaxOpacity);
    }
    double worst = 0;
    for (double a : as) {
        const Real want = -std::log1p(-Real(a));
        const double got = g(a);
        if (a == 0) {
            EXPECT_EQ(got, 0.0);
            continue;
        }
        const double rel = double(std::fabs(got - want) / want);
        worst = std::max(worst, rel);
        ASSERT_LE(rel, ExtinctionTable::kRelativeError + kHelperRounding) << "a = " << a;
    }
    std::printf("[ measured ] fast extinction: max relative error %.3g over %zu opacities\n", worst, as.size());
}

TEST(FastExtinction, Expm1SeriesMatchesLongDoubleAndJoinsLibmAtTheSwitch) {
    std::vector<double> ys = {0.0, 1e-300, 1e-12, 1e-3, 0.1, kExpm1SeriesLimit, std::nextafter(kExpm1SeriesLimit, 0.0),
                              std::nextafter(kExpm1SeriesLimit, 1.0), 0.5, 3.0};
    std::mt19937_64 rng(12);
    for (int i = 0; i < 20000; ++i) ys.push_back(kExpm1SeriesLimit * std::uniform_real_distribution<double>(0, 1)(rng));
    for (double y : ys) {
        const Real want = std::expm1(-Real(y));
        const double got = expm1Negative(y);
        if (y == 0) {
            EXPECT_EQ(got, 0.0);
            continue;
        }
        ASSERT_LE(double(std::fabs(got - want) / -want), kExpm1RelativeError + kHelperRounding) << "y = " << y;
    }
    // The two sides of the switch differ by no more than the two errors (the function itself is continuous).
    const double below = expm1Negative(std::nextafter(kExpm1SeriesLimit, 0.0));
    const double above = expm1Negative(std::nextafter(kExpm1SeriesLimit, 1.0));
    EXPECT_LE(std::fabs(above - below), 4 * 0x1p-53 + 2 * kHelperRounding);
}

// Thin segments inside one piece (the common case the helpers speed up), with opacities near 0 and near
// the clamp, and lengths that put the depth on both sides of the series switch at depth 1/4.
TEST(FastExtinction, NodeExponentialSeriesStayWithinTheirStatedBounds) {
    // The fast path's node exponentials: 7 terms for depths up to 1/4 (stated relative error 1.94e-9) and
    // 12 terms for the deep box's depths up to 1/2 (stated 6.5e-14), each plus rounding (16 ulps). The
    // 7-term series would be 3.2e-7 off at 1/2: that is why the deep box takes 12 terms.
    std::mt19937_64 rng(20261216);
    double worst7 = 0, worst12 = 0, worst7Deep = 0;
    for (int i = 0; i <= 20000; ++i) {
        const double y = i == 0 ? 0.5 : 0.5 * std::uniform_real_distribution<double>(0, 1)(rng);
        if (y == 0) continue;
        const Real exact = std::expm1(-Real(y));
        const double rel12 = double(std::fabs((expm1NegativeTaylor<12>(y) - exact) / exact));
        const double rel7 = double(std::fabs((expm1NegativeTaylor<7>(y) - exact) / exact));
        worst12 = std::max(worst12, rel12);
        // The deep box's own e^-D - 1 (series at D/2, squared): full precision up to 1/2.
        ASSERT_LE(double(std::fabs((expm1NegativeUpToHalf(y) - exact) / exact)),
                  kExpm1RelativeError + 8 * std::numeric_limits<double>::epsilon())
            << "y = " << y;
        (y <= 0.25 ? worst7 : worst7Deep) = std::max(y <= 0.25 ? worst7 : worst7Deep, rel7);
    }
    std::printf("[ measured ] node series: 7 terms %.3g (y <= 1/4), %.3g (y <= 1/2); 12 terms %.3g (y <= 1/2)\n",
                worst7, worst7Deep, worst12);
    // The thick box's exponentials (series at y/8, squared three times): full precision up to 2, the end included.
    double worstOctaved = 0;
    for (int i = 0; i <= 20000; ++i) {
        const double y = i == 0 ? 2.0 : 2 * std::uniform_real_distribution<double>(0, 1)(rng);
        if (y == 0) continue;
        const Real exact = std::expm1(-Real(y));
        worstOctaved = std::max(worstOctaved, double(std::fabs((expm1NegativeUpToTwo(y) - exact) / exact)));
    }
    std::printf("[ measured ] octaved exponential (y <= 2): %.3g\n", worstOctaved);
    EXPECT_LE(worstOctaved, kExpm1RelativeError + 8 * std::numeric_limits<double>::epsilon());
    const double ulps = 16 * std::numeric_limits<double>::epsilon();
    EXPECT_LE(worst7, 1.94e-9 + ulps);
    EXPECT_LE(worst12, 6.5e-14 + ulps);
    EXPECT_GT(worst7Deep, 1e-7); // the short series really would not do in the deep box
}

TEST(Integrator, ThinSegmentsNearOpacityZeroAndOneStayWithinTheBound) {
    const TransferFunction faint({{0, 0.1, 0.2, 0.9}, {1, 0.9, 0.5, 0.1}}, {{0, 0.0}, {1, 0.01}}, 1.0);
    const TransferFunction dense({{0, 0.1, 0.2, 0.9}, {1, 0.9, 0.5, 0.1}}, {{0, 0.99}, {1, 1.0}}, 1.0);
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(0, 1);
    for (const TransferFunction *tf : {&faint, &dense}) {
        const ReferenceTf ref(*tf);
        AccurateIntegrator accurate(*tf);
        for (int i = 0; i < 400; ++i) {
            const double sF = u(rng), sB = std::clamp(sF + 0.02 * (u(rng) - 0.5), 0.0, 1.0);
            const double length = std::exp(std::uniform_real_distribution<double>(-9, 0)(rng));
            const RefResult want = referenceSegment(ref, sF, sB, length);
            const double err = maxChannelError(segmentOf(accurate, sF, sB, length), want);
            ASSERT_LE(err, kAccurateRelativeError * double(want.a) + 1e-14) << sF << " -> " << sB << " L=" << length;
        }
    }
}

TEST(Integrator, ColourIsContinuousAcrossTheFastPathSwitches) {
    // Depth 1/4 (series / libm exponential) reached by varying the length; opacity 1/256 (direct series /
    // knot table) reached by varying the scalar. Either side must be within the bound of the reference,
    // so the jump across a switch is at most twice the bound.
    const TransferFunction tf({{0, 0.1, 0.2, 0.9}, {1, 0.9, 0.5, 0.1}}, {{0, 0.0}, {1, 0.02}}, 1.0);
    const ReferenceTf ref(tf);
    AccurateIntegrator accurate(tf);
    const double sF = 0.5, sB = 0.51, g = double(-std::log1p(-Real(0.0101)));
    const double switchLength = kExpm1SeriesLimit / g;
    for (double scale : {1 - 1e-9, 1 + 1e-9, 1 - 1e-3, 1 + 1e-3}) {
        const double length = switchLength * scale;
        const RefResult want = referenceSegment(ref, sF, sB, length);
        EXPECT_LE(maxChannelError(segmentOf(accurate, sF, sB, length), want), kAccurateRelativeError * double(want.a))
            << "L=" << length;
    }
    const double sSwitch = (1.0 / 256) / 0.02; // opacity 1/256
    for (double d : {-1e-6, -1e-12, 1e-12, 1e-6}) {
        const double s0 = sSwitch + d - 0.001, s1 = sSwitch + d + 0.001;
        const RefResult want = referenceSegment(ref, s0, s1, 0.3);
        EXPECT_LE(maxChannelError(segmentOf(accurate, s0, s1, 0.3), want), kAccurateRelativeError * double(want.a))
            << "s = " << s0 << " -> " << s1;
    }
}


// ---- The single-piece fast path (docs/integrators.md, "Single-piece fast path") --------------------
// The a-priori bound of the docs, recomputed here in long double with the test's own Gauss nodes: for a
// rule of n nodes on [0, 1] and the normalised depth profile P (P(0) = 0, P(1) = 1, Taylor coefficients
// majorised by those of Pi below), |J - Q_n| <= sum_{m >= 2n} |E_n[t^m]| [t^m] exp(D Pi(t)).
Real fastPathBound(int n, Real depth, Real nu, Real lambda) {
    const Gauss gauss(n);
    constexpr int kM = 160;
    Real sigma = 0, lambdaPower = 1; // sigma = sum_j lambda^(j-1) / (j (j+1))
    for (int j = 1; j < 400; ++j, lambdaPower *= lambda) sigma += lambdaPower / (Real(j) * (j + 1));
    std::vector<Real> pi(kM + 1, 0), c(kM + 1, 0);
    pi[1] = 1 + nu * sigma;
    lambdaPower = 1;
    for (int j = 1; j < kM; ++j, lambdaPower *= lambda) pi[size_t(j) + 1] = nu * lambdaPower / (Real(j) * (j + 1));
    c[0] = 1; // c_m = [t^m] exp(D Pi(t)), from (exp)' = D Pi' exp
    for (int m = 1; m <= kM; ++m) {
        Real sum = 0;
        for (int i = 1; i <= m; ++i) sum += i * pi[size_t(i)] * c[size_t(m - i)];
        c[size_t(m)] = depth * sum / m;
    }
    Real bound = 0;
    for (int m = 2 * n; m <= kM; ++m) {
        Real rule = 0;
        for (size_t i = 0; i < gauss.x.size(); ++i) rule += gauss.w[i] / 2 * std::pow((gauss.x[i] + 1) / 2, Real(m));
        bound += std::fabs(1 / Real(m + 1) - rule) * c[size_t(m)];
    }
    // Beyond kM: Cauchy on |t| = 2 (inside the radius 1 / lambda) gives c_m <= exp(D Pi(2)) 2^-m, and
    // |E_n[t^m]| <= 1.
    Real pi2 = 0;
    for (int m = 1; m <= kM; ++m) pi2 += pi[size_t(m)] * std::pow(Real(2), Real(m));
    return bound + std::exp(depth * pi2) * std::pow(Real(2), Real(-kM));
}

// One box of the fast path (accurate_integrator.cpp): optical depth <= depth, r <= rMax, and per Gauss rule
// n the largest relative slope nu' it takes. In the bound's variables lambda = 2 rho / (1 + rho) <= 2 r / (1 - r)
// and nu = |lambda| / Gm <= nu' / (1 - r). The bound grows with D, nu and lambda, so each corner bounds its
// box: each rule's corner must be within half the budget, and one step beyond (`beyond`: a rule and the
// next slope limit) over the whole budget, so the limits are not vacuous.
struct RuleLimit {
    int n;
    Real slope;
};
void expectBoxCornersWithinBudget(const char *box, Real depth, Real r, std::initializer_list<RuleLimit> rules,
                                  std::initializer_list<RuleLimit> beyond) {
    const Real lambda = 2 * r / (1 - r);
    const Real absorbed = -std::expm1(-depth);
    for (const RuleLimit &rule : rules) {
        const Real bound = fastPathBound(rule.n, depth, rule.slope / (1 - r), lambda) / absorbed;
        std::printf("[ measured ] %s n=%d, nu' <= %.3g: a-priori bound %.3g of A\n", box, rule.n,
                    double(rule.slope), double(bound));
        EXPECT_LE(bound, 0.5L * kAccurateRelativeError) << box << " n=" << rule.n;
    }
    for (const RuleLimit &rule : beyond)
        EXPECT_GT(fastPathBound(rule.n, depth, rule.slope / (1 - r), lambda) / absorbed, kAccurateRelativeError)
            << box << " n=" << rule.n << " beyond nu' = " << double(rule.slope);
}

TEST(FastPath, AprioriBoundHoldsAtTheBoxCorners) {
    // The thin box: D <= 1/4, r <= 1/32, nu' <= 1/8 (n = 3), 1 (n = 4), 3 (n = 5).
    expectBoxCornersWithinBudget("fast path", 0.25, 1.0L / 32, {{3, 0.125L}, {4, 1.0L}, {5, 3.0L}},
                                 {{3, 1.0L}, {4, 3.0L}});
}

TEST(FastPath, DenseBoxAprioriBoundHoldsAtItsCorners) {
    // The dense box: 1/32 < r <= 1/8, D <= 1/4; n = 4 up to nu' = 1/2, n = 5 up to nu' = 2. Beyond: why n = 3
    // is not used in this box and why the limits sit where they do.
    expectBoxCornersWithinBudget("dense box", 0.25, 1.0L / 8, {{4, 0.5L}, {5, 2.0L}},
                                 {{3, 0.125L}, {4, 1.0L}, {5, 3.0L}});
}

TEST(FastPath, DeepBoxAprioriBoundHoldsAtItsCorners) {
    // The deep box: 1/4 < D <= 1/2, r <= 1/8; n = 4 up to nu' = 1/4, n = 5 up to nu' = 1.
    expectBoxCornersWithinBudget("deep box", 0.5, 1.0L / 8, {{4, 0.25L}, {5, 1.0L}},
                                 {{3, 0.0625L}, {4, 1.0L}, {5, 2.0L}});
}

TEST(FastPath, ThickBoxAprioriBoundHoldsAtItsCorner) {
    // The thick box: 1/2 < D <= 2, r <= 1/8; n = 6 up to nu' = 1/4. Beyond: n = 5 at the corner (why six
    // nodes), n = 6 at nu' = 1/2 (why the slope limit) and at D = 4 (why the depth limit).
    expectBoxCornersWithinBudget("thick box", 2.0, 1.0L / 8, {{6, 0.25L}}, {{5, 0.25L}, {6, 0.5L}});
    const Real r = 1.0L / 8, lambda = 2 * r / (1 - r);
    EXPECT_GT(fastPathBound(6, 4.0L, 0.25L / (1 - r), lambda) / -std::expm1(-4.0L), kAccurateRelativeError);
}

// A segment of the ramp map a(s) = s (unit distance 1) with mid-opacity am, half-change h (signed: h < 0
// runs down the ramp) and optical depth `depth`: its length comes from the reference mean extinction.
struct RampSegment {
    double sFront, sBack, length;
};
RampSegment rampSegment(double am, double h, double depth) {
    const Real a1 = am - h, a2 = am + h;
    auto bigG = [](Real a) { return (1 - a) * std::log1p(-a) + a; }; // antiderivative of -ln(1 - a)
    const Real meanG = h == 0 ? -std::log1p(-Real(am)) : (bigG(a2) - bigG(a1)) / (a2 - a1);
    return {double(a1), double(a2), double(depth / meanG)};
}
// The relative slope nu' = 2 r / Gm of a ramp segment (the fast path's third box coordinate).
double rampSlope(double am, double h) {
    const RampSegment seg = rampSegment(am, h, 1.0); // length = 1 / Gm
    return 2 * std::fabs(h) / (1 - am) * seg.length;
}
// The |h| at mid-opacity am where nu' reaches `slope` (bisection: nu' grows with |h|).
double halfChangeForSlope(double am, double slope) {
    double lo = 0, hi = am;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (rampSlope(am, mid) < slope ? lo : hi) = mid;
    }
    return lo;
}

// The map under a ramp segment that is worst for the colour: the opacity ramp a(s) = s, the colour from black
// to white across the segment alone (dc about 1), just beyond both ends.
TransferFunction blackToWhiteAcross(const RampSegment &seg) {
    const double lo = std::min(seg.sFront, seg.sBack), hi = std::max(seg.sFront, seg.sBack);
    return TransferFunction({{lo - 1e-3 * (hi - lo), 0, 0, 0}, {hi + 1e-3 * (hi - lo), 1, 1, 1}},
                            {{0, 0.0}, {1, 1.0}}, 1.0);
}

// A segment through the scalar path (segmentColor) against the long-double reference.
struct ScalarCheck {
    bool integrated = false;
    Rgba own;
    AccurateIntegrator::Work work;
    RefResult want;
    double error = 0; // the largest channel error
};
ScalarCheck checkScalar(const AccurateIntegrator &accurate, const TransferFunction &tf, const RampSegment &seg) {
    ScalarCheck c;
    c.integrated = accurate.segmentColor(seg.sFront, seg.sBack, seg.length, c.own, &c.work);
    c.want = referenceSegment(ReferenceTf(tf), seg.sFront, seg.sBack, seg.length);
    c.error = maxChannelError(c.own, c.want);
    return c;
}

TEST(FastPath, BothSidesOfEverySwitchAgainstTheReference) {
    // The opacity ramp a(s) = s; the colour ramps from black to white across each segment alone (its map
    // points just outside the segment), so the colour change dc is about 1, the worst the bound allows.
    auto rampWithColourAcross = [](double s0, double s1) {
        const double lo = std::min(s0, s1), hi = std::max(s0, s1), margin = 1e-3 * (hi - lo);
        return TransferFunction({{lo - margin, 0, 0, 0}, {hi + margin, 1, 1, 1}}, {{0, 0.0}, {1, 1.0}}, 1.0);
    };
    struct Case {
        const char *what;
        double am, h, depth;
        bool fast;
        int order; // expected Gauss order (0: a closed form)
    };
    const double kIn = 1 - 1e-6, kOut = 1 + 1e-6; // either side of a limit, far beyond rounding
    std::vector<Case> cases = {
        {"ratio 1/32, inside", 0.5, 0.5 / 32 * kIn, 0.2, true, 3},
        // Beyond r = 1/32 the dense box takes over (n = 4 for these gentle slopes), up to r = 1/8.
        {"ratio 1/32, outside", 0.5, 0.5 / 32 * kOut, 0.2, true, 4},
        {"dense, ratio 1/32, inside", 0.999, 0.001 / 32 * kIn, 0.2, true, 3},
        {"dense, ratio 1/32, outside", 0.999, 0.001 / 32 * kOut, 0.2, true, 4},
        {"ratio 1/8, inside", 0.5, 0.5 / 8 * kIn, 0.25 * kIn, true, 4},
        {"ratio 1/8, outside", 0.5, 0.5 / 8 * kOut, 0.2, false, 0},
        {"dense, ratio 1/8, inside", 0.999, 0.001 / 8 * kIn, 0.25 * kIn, true, 4},
        {"dense, ratio 1/8, outside", 0.999, 0.001 / 8 * kOut, 0.2, false, 0},
        {"ratio 1/8, depth 1/4, outside: the deep box", 0.5, 0.5 / 8 * kIn, 0.25 * kOut, true, 5}, // nu' = 0.36
        // The dense box's slope switches (r is between 1/32 and 1/8 here: checked below).
        {"dense box, slope 1/2, inside", 0.25, halfChangeForSlope(0.25, 0.5 * kIn), 0.25 * kIn, true, 4},
        {"dense box, slope 1/2, outside", 0.25, halfChangeForSlope(0.25, 0.5 * kOut), 0.25 * kIn, true, 5},
        {"dense box, slope 2, inside", 0.08, halfChangeForSlope(0.08, 2 * kIn), 0.25 * kIn, true, 5},
        {"dense box, slope 2, outside", 0.08, halfChangeForSlope(0.08, 2 * kOut), 0.2, false, 0},
        {"depth 1/4, inside", 0.3, 0.003, 0.25 * kIn, true, 3},
        // Beyond depth 1/4 the deep box takes over (n = 4 for these gentle slopes), up to depth 1/2.
        {"depth 1/4, outside", 0.3, 0.003, 0.25 * kOut, true, 4},
        {"depth 1/2, inside", 0.3, 0.003, 0.5 * kIn, true, 4},
        // Beyond depth 1/2 the thick box (n = 6) takes over, up to depth 2 and nu' = 1/4.
        {"depth 1/2, outside", 0.3, 0.003, 0.5 * kOut, true, 6},
        {"depth 2, inside", 0.3, 0.003, 2 * kIn, true, 6},
        {"depth 2, outside", 0.3, 0.003, 2 * kOut, false, 0},
        {"thick, ratio 1/8, inside", 0.999, 0.001 / 8 * kIn, 2 * kIn, true, 6},
        {"thick, ratio 1/8, outside", 0.999, 0.001 / 8 * kOut, 2 * kIn, false, 0},
        {"thick box, slope 1/4, inside", 0.3, halfChangeForSlope(0.3, 0.25 * kIn), 2 * kIn, true, 6},
        {"thick box, slope 1/4, outside", 0.3, halfChangeForSlope(0.3, 0.25 * kOut), 0.5 * kOut, false, 0},
        {"deep, ratio 1/8, inside", 0.999, 0.001 / 8 * kIn, 0.5 * kIn, true, 4},
        {"deep, ratio 1/8, outside", 0.999, 0.001 / 8 * kOut, 0.5 * kIn, false, 0},
        {"deep box, slope 1/4, inside", 0.3, halfChangeForSlope(0.3, 0.25 * kIn), 0.5 * kIn, true, 4},
        {"deep box, slope 1/4, outside", 0.3, halfChangeForSlope(0.3, 0.25 * kOut), 0.5 * kIn, true, 5},
        {"deep box, slope 1, inside", 0.2, halfChangeForSlope(0.2, kIn), 0.5 * kIn, true, 5},
        {"deep box, slope 1, outside", 0.2, halfChangeForSlope(0.2, kOut), 0.5 * kIn, false, 0},
        {"dense, depth 1/4, inside", 0.9999, 1e-6, 0.25 * kIn, true, 3},
        {"dense, depth 1/4, outside", 0.9999, 1e-6, 0.25 * kOut, true, 4},
        {"dense, depth 1/2, outside", 0.9999, 1e-6, 0.5 * kOut, true, 6},
        {"dense, depth 2, outside", 0.9999, 1e-6, 2 * kOut, false, 0},
        {"faint, slope 1/8, inside", 0.01, halfChangeForSlope(0.01, 0.125 * kIn), 0.25 * kIn, true, 3},
        {"faint, slope 1/8, outside", 0.01, halfChangeForSlope(0.01, 0.125 * kOut), 0.25 * kIn, true, 4},
        {"faint, slope 1, inside", 0.01, halfChangeForSlope(0.01, kIn), 0.25 * kIn, true, 4},
        {"faint, slope 1, outside", 0.01, halfChangeForSlope(0.01, kOut), 0.25 * kIn, true, 5},
        {"faint, from opacity 0", 0.01, 0.01, 0.25 * kIn, true, 5},
        {"faint, from opacity 0, thin", 1e-6, 1e-6, 1e-5, true, 5},
    };
    for (const Case &c : cases) {
        const double r = c.h / (1 - c.am);
        if (std::strncmp(c.what, "dense box", 9) == 0) {
            EXPECT_TRUE(r > 1.0 / 32 && r < 1.0 / 8) << c.what << ": r = " << r; // the intended box
        }
        if (std::strncmp(c.what, "deep box", 8) == 0 || std::strncmp(c.what, "thick box", 9) == 0) {
            EXPECT_LT(r, 1.0 / 8) << c.what << ": r = " << r;
        }
        for (double sign : {1.0, -1.0}) { // up and down the ramp: both directions of the field
            const RampSegment seg = rampSegment(c.am, sign * c.h, c.depth);
            const TransferFunction tf = rampWithColourAcross(seg.sFront, seg.sBack);
            const ReferenceTf ref(tf);
            const AccurateIntegrator accurate(tf);
            AccurateIntegrator::Work work;
            Rgba own;
            ASSERT_TRUE(accurate.segmentColor(seg.sFront, seg.sBack, seg.length, own, &work)) << c.what;
            EXPECT_EQ(work.fastPath, c.fast) << c.what << " sign " << sign;
            if (c.fast) {
                EXPECT_EQ(work.maxOrder, c.order) << c.what << " sign " << sign;
            }
            const RefResult want = referenceSegment(ref, seg.sFront, seg.sBack, seg.length);
            EXPECT_LE(maxChannelError(own, want), kAccurateRelativeError * double(want.a))
                << c.what << " sign " << sign << ": " << seg.sFront << " -> " << seg.sBack << " L=" << seg.length;
            EXPECT_NEAR(double(want.a), 1 - std::exp(-c.depth), 1e-12) << c.what; // the segment is the intended one
        }
    }
    // Constant opacity, varying colour: the closed form J = (1 - e^-D) / D, on both sides of depth 1/8 (its
    // series switch), 1/4 (the series limit of e^-D - 1, the shallow boxes), 1/2 (the deep box) and 2 (the
    // thick box), both directions.
    const TransferFunction flat({{0, 0.1, 0.2, 0.9}, {1, 0.9, 0.5, 0.1}}, {{0, 0.4}, {1, 0.4}}, 1.0);
    const ReferenceTf flatRef(flat);
    AccurateIntegrator flatIntegrator(flat);
    const double g = double(-std::log1p(-Real(0.4)));
    for (double depth : {0.125 * kIn, 0.125 * kOut, 0.25 * kIn, 0.25 * kOut, 0.5 * kIn, 0.5 * kOut, 2 * kIn, 2 * kOut})
        for (auto [sF, sB] : {std::pair{0.2, 0.3}, std::pair{0.3, 0.2}}) {
            AccurateIntegrator::Work work;
            Rgba own;
            ASSERT_TRUE(flatIntegrator.segmentColor(sF, sB, depth / g, own, &work));
            EXPECT_EQ(work.fastPath, depth < 2) << "D=" << depth;
            EXPECT_EQ(work.maxOrder, 0) << "D=" << depth;
            const RefResult want = referenceSegment(flatRef, sF, sB, depth / g);
            EXPECT_LE(maxChannelError(own, want), kAccurateRelativeError * double(want.a)) << "D=" << depth;
        }
}

TEST(FastPath, RandomThinSegmentsOfRandomMapsStayWithinTheBound) {
    // Segments short enough to stay inside one piece and the depth box most of the time, on the random
    // maps (steps, clamps, zero stretches), faint to opaque; each within the bound, fast path or not.
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> u(0, 1);
    int fast = 0, total = 0;
    double worstRelative = 0;
    for (int t = 0; t < 40; ++t) {
        const TransferFunction tf = randomTf(rng);
        const ReferenceTf ref(tf);
        AccurateIntegrator accurate(tf);
        for (int i = 0; i < 40; ++i) {
            const double sF = u(rng), sB = sF + std::exp(std::uniform_real_distribution<double>(-12, -3)(rng)) *
                                                    (u(rng) < 0.5 ? -1 : 1);
            const double length = tf.unitDistance() * std::exp(std::uniform_real_distribution<double>(-9, 0)(rng));
            AccurateIntegrator::Work work;
            Rgba own;
            if (!accurate.segmentColor(sF, sB, length, own, &work)) own = Rgba{};
            const RefResult want = referenceSegment(ref, sF, sB, length);
            const double err = maxChannelError(own, want);
            if (want.a > 0) worstRelative = std::max(worstRelative, err / double(want.a));
            ASSERT_LE(err, kAccurateRelativeError * double(want.a) + 1e-14)
                << "tf " << t << " segment " << sF << " -> " << sB << " L=" << length;
            fast += work.fastPath ? 1 : 0;
            ++total;
        }
    }
    std::printf("[ measured ] fast path took %d of %d thin segments; max error %.3g of the segment opacity\n", fast,
                total, worstRelative);
    EXPECT_GT(fast, total / 2); // the path is exercised, not bypassed
}

TEST(FastPath, DenseThinSegmentsWithTheWorstColourChangeStayWithinTheBound) {
    // The dense and deep boxes' range: mid-opacity from 0.05 to 0.99999, r from 1/32 to 1/8, depth up to 1/2,
    // the colour ramping from black to white across the segment alone (dc about 1, the worst case).
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> u(0, 1);
    int dense = 0, total = 0;
    double worstRelative = 0;
    for (int i = 0; i < 600; ++i) {
        const double am = 1 - std::exp(std::uniform_real_distribution<double>(std::log(1e-5), std::log(0.95))(rng));
        const double r = 1.0 / 32 + (1.0 / 8 - 1.0 / 32) * u(rng), h = r * (1 - am) * (u(rng) < 0.5 ? -1 : 1);
        if (std::fabs(h) >= am) continue; // the front or back opacity would be negative
        const RampSegment seg = rampSegment(am, h, 0.5 * u(rng)); // the dense and the deep box
        const TransferFunction tf = blackToWhiteAcross(seg);
        const ScalarCheck c = checkScalar(AccurateIntegrator(tf), tf, seg);
        ASSERT_TRUE(c.integrated);
        worstRelative = std::max(worstRelative, c.error / double(c.want.a));
        ASSERT_LE(c.error, kAccurateRelativeError * double(c.want.a))
            << seg.sFront << " -> " << seg.sBack << " L=" << seg.length;
        dense += c.work.fastPath ? 1 : 0;
        ++total;
    }
    std::printf("[ measured ] dense box took %d of %d segments; max error %.3g of the segment opacity\n", dense,
                total, worstRelative);
    EXPECT_GT(total, 500);
    EXPECT_GT(dense, total / 2); // most have nu' <= 2 and take the box (the rest the general path)
}

bool sameBits(const Rgba &x, const Rgba &y) { return std::memcmp(&x, &y, sizeof x) == 0; }

TEST(FastPath, ThickSegmentsWithTheWorstColourChangeStayWithinTheBound) {
    // The thick box's range and around it: depth 1/2 to 2.2, mid-opacity 0.05 to 0.99999, r up to 1/8, nu' up to
    // about 1/2, the colour ramping from black to white across the segment alone (dc about 1, the worst case).
    // Scalar path and block path (the four lanes of one block, both instruction sets), each against the
    // long-double reference; the block's opacity is the scalar's bits.
    std::mt19937_64 rng(20261225);
    std::uniform_real_distribution<double> u(0, 1);
    const bool avx2 = AccurateIntegrator::avx2Available();
    int thick = 0, total = 0;
    double worstRelative = 0, worstBlock = 0;
    for (int i = 0; i < 400; ++i) {
        const double am = 1 - std::exp(std::uniform_real_distribution<double>(std::log(1e-5), std::log(0.95))(rng));
        const double depth = 0.5 + 1.7 * u(rng);
        // |h| from r up to 1/8 or from nu' up to 1/2, whichever is smaller (so both limits are crossed).
        const double h = std::min({0.125 * u(rng) * (1 - am), halfChangeForSlope(am, 0.5 * u(rng)), 0.9 * am}) *
                         (u(rng) < 0.5 ? -1 : 1);
        const RampSegment seg = rampSegment(am, h, depth);
        const TransferFunction tf = blackToWhiteAcross(seg);
        const AccurateIntegrator accurate(tf);
        const ScalarCheck c = checkScalar(accurate, tf, seg);
        ASSERT_TRUE(c.integrated);
        const RefResult &want = c.want;
        worstRelative = std::max(worstRelative, c.error / double(want.a));
        ASSERT_LE(c.error, kAccurateRelativeError * double(want.a))
            << seg.sFront << " -> " << seg.sBack << " L=" << seg.length;
        if (c.work.fastPath) {
            EXPECT_EQ(c.work.maxOrder, 6);
            EXPECT_LE(depth, 2.0);
            ++thick;
        }
        ++total;
        // The same segment in every lane of a block (and half as long in lane 2: a shallower box's lane).
        const RaySegment block[4] = {{seg.sFront, seg.sBack, seg.length},
                                     {seg.sBack, seg.sFront, seg.length},
                                     {seg.sFront, seg.sBack, 0.5 * seg.length},
                                     {seg.sFront, seg.sBack, seg.length}};
        Rgba lanes[4], lanesAvx2[4];
        bool contributes[4], contributesAvx2[4];
        accurate.blockSegmentColors(AccurateIntegrator::BlockIsa::kBaseline, block, 4, lanes, contributes);
        if (avx2) {
            accurate.blockSegmentColors(AccurateIntegrator::BlockIsa::kAvx2, block, 4, lanesAvx2, contributesAvx2);
            for (int j = 0; j < 4; ++j) EXPECT_TRUE(sameBits(lanes[j], lanesAvx2[j])) << "lane " << j;
        }
        for (int j = 0; j < 4; ++j) {
            ASSERT_TRUE(contributes[j]);
            Rgba scalar;
            ASSERT_TRUE(accurate.segmentColor(block[j].sFront, block[j].sBack, block[j].length, scalar));
            EXPECT_EQ(std::memcmp(&lanes[j].a, &scalar.a, sizeof scalar.a), 0) << "lane " << j;
            const RefResult laneWant = j == 0 || j == 3 ? want
                                                        : referenceSegment(ReferenceTf(tf), block[j].sFront,
                                                                           block[j].sBack, block[j].length);
            const double laneErr = maxChannelError(lanes[j], laneWant);
            worstBlock = std::max(worstBlock, laneErr / double(laneWant.a));
            ASSERT_LE(laneErr, kAccurateRelativeError * double(laneWant.a)) << "lane " << j << " of segment " << i;
        }
    }
    std::printf("[ measured ] thick box took %d of %d segments; max error %.3g (scalar), %.3g (block lanes) of "
                "the segment opacity\n",
                thick, total, worstRelative, worstBlock);
    EXPECT_GT(thick, total / 2);
    EXPECT_LT(thick, total); // some are beyond a limit (D > 2 or nu' > 1/4): the general path
}

TEST(BlockPath, ThickLanesLeaveTheOtherLanesBits) {
    // The thick box's lanes take a pass of their own, so a block's other lanes keep the rule their own lanes
    // choose: each shallow lane has the same bits whether its neighbour is a thick lane or a fallback (a segment
    // across a piece boundary), and the thick lane is within the bound and computed in lanes.
    std::mt19937_64 rng(20261226);
    std::uniform_real_distribution<double> u(0, 1);
    const TransferFunction tf({{0, 0.1, 0.2, 0.9}, {0.5, 0.9, 0.5, 0.1}, {1, 0.2, 0.8, 0.3}},
                              {{0, 0.0}, {0.5, 0.4}, {1, 0.9}}, 1.0);
    const ReferenceTf ref(tf);
    const AccurateIntegrator accurate(tf);
    using Isa = AccurateIntegrator::BlockIsa;
    std::vector<Isa> isas = {Isa::kBaseline};
    if (AccurateIntegrator::avx2Available()) isas.push_back(Isa::kAvx2);
    int checked = 0;
    for (int i = 0; i < 200; ++i) {
        RaySegment withThick[4], withFallback[4];
        const int thickLane = i % 4;
        for (int j = 0; j < 4; ++j) {
            const double s = 0.55 + 0.4 * u(rng);
            // Thin and deep lanes (depth up to 1/2 in this piece: g <= 2.3, lengths up to 0.2).
            withThick[j] = withFallback[j] = {s, s + 0.01 * (u(rng) - 0.5), 0.2 * u(rng)};
        }
        // The thick lane: depth 0.6 to 1.9 (opacity 0.4 + (s - 0.5) there), nu' below 0.02.
        const double s = 0.6 + 0.3 * u(rng), g = -std::log1p(-(0.4 + (s - 0.5)));
        withThick[thickLane] = {s, s + 0.002, (0.6 + 1.3 * u(rng)) / g};
        withFallback[thickLane] = {0.3, 0.7, 0.1}; // across the boundary at 0.5
        for (Isa isa : isas) {
            Rgba a[4], b[4];
            bool ca[4], cb[4];
            accurate.blockSegmentColors(isa, withThick, 4, a, ca);
            accurate.blockSegmentColors(isa, withFallback, 4, b, cb);
            for (int j = 0; j < 4; ++j) {
                if (j == thickLane) continue;
                EXPECT_TRUE(sameBits(a[j], b[j])) << "block " << i << " lane " << j;
                ++checked;
            }
            const RaySegment &t = withThick[thickLane];
            AccurateIntegrator::Work work;
            Rgba scalar;
            ASSERT_TRUE(accurate.segmentColor(t.sFront, t.sBack, t.length, scalar, &work));
            EXPECT_TRUE(work.fastPath && work.maxOrder == 6) << "block " << i; // the intended box
            EXPECT_EQ(std::memcmp(&a[thickLane].a, &scalar.a, sizeof scalar.a), 0) << "block " << i;
            const RefResult want = referenceSegment(ref, t.sFront, t.sBack, t.length);
            ASSERT_TRUE(ca[thickLane]);
            EXPECT_LE(maxChannelError(a[thickLane], want), kAccurateRelativeError * double(want.a)) << "block " << i;
        }
    }
    // The thick lanes really are in lanes: a block of four of them is computed in lanes entirely.
    const RaySegment four[4] = {{0.7, 0.701, 1.2}, {0.75, 0.751, 1.3}, {0.8, 0.799, 1.1}, {0.6, 0.602, 1.4}};
    for (const RaySegment &f : four) {
        AccurateIntegrator::Work work;
        Rgba out;
        ASSERT_TRUE(accurate.segmentColor(f.sFront, f.sBack, f.length, out, &work));
        EXPECT_TRUE(work.fastPath && work.maxOrder == 6) << f.sFront; // the thick box
    }
    Rgba out[4];
    bool contributes[4];
    for (Isa isa : isas) EXPECT_EQ(accurate.blockSegmentColors(isa, four, 4, out, contributes), 4u);
    EXPECT_GT(checked, 500);
}

TEST(FastPath, ZeroOpacityAndUnderflowLeaveThePixelUnchangedBitForBit) {
    // Zero on [0, 0.4] then a ramp: segments in the zero part, and a sliver whose depth underflows to 0.
    const TransferFunction tf({{0, 1, 1, 1}, {1, 0, 0, 0}}, {{0, 0.0}, {0.4, 0.0}, {1, 0.9}}, 1.0);
    AccurateIntegrator accurate(tf);
    Rgba acc{0.1, -0.0, 0.3, 0.25}, before = acc;
    accurate.addSegment(0.1, 0.3, 0.01, acc);
    accurate.addSegment(0.3, 0.1, 0.01, acc);
    // The smallest length there is: half of it (beta) rounds to 0, so the depth is exactly 0.
    const double sliver = std::numeric_limits<double>::denorm_min();
    accurate.addSegment(0.41, 0.42, sliver, acc);
    EXPECT_EQ(std::memcmp(&acc, &before, sizeof acc), 0);
    Rgba out;
    EXPECT_FALSE(accurate.segmentColor(0.41, 0.42, sliver, out));
    // A segment just above it that does contribute goes through the same path (the test is not vacuous).
    AccurateIntegrator::Work work;
    EXPECT_TRUE(accurate.segmentColor(0.41, 0.42, 1e-300, out, &work));
    EXPECT_TRUE(work.fastPath);
}

// ---- The block path: addSegments (docs/integrators.md, "Block path") ------------------------------
// The default loop of addSegment with its termination check, written out here as the renderer did it.
size_t loopOfAddSegment(const SegmentIntegrator &integ, const std::vector<RaySegment> &segs, Rgba &acc,
                        double terminateBelow) {
    for (size_t i = 0; i < segs.size(); ++i) {
        if (1.0 - acc.a < terminateBelow) return i;
        integ.addSegment(segs[i].sFront, segs[i].sBack, segs[i].length, acc);
    }
    return segs.size();
}

// A ray's segments on a map over [0, 1]: mostly thin ones (the fast path), some long ones crossing pieces,
// constant scalars (cell data), zero lengths and opaque stretches (the fallback), in random order, so
// that blocks mix lanes and fallbacks.
std::vector<RaySegment> randomRay(std::mt19937_64 &rng, double unit, size_t count) {
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<RaySegment> segs;
    double s = u(rng);
    for (size_t i = 0; i < count; ++i) {
        const double kind = u(rng);
        RaySegment seg;
        if (kind < 0.75) { // thin: the scalar moves a little, as along a ray through a fine mesh
            const double next = std::clamp(s + std::exp(std::uniform_real_distribution<double>(-12, -3)(rng)) *
                                                   (u(rng) < 0.5 ? -1 : 1),
                                           -0.05, 1.05);
            seg = {s, next, unit * std::exp(std::uniform_real_distribution<double>(-9, -1)(rng))};
            s = next;
        } else if (kind < 0.85) {
            seg = {u(rng), u(rng), unit * std::exp(std::uniform_real_distribution<double>(-5, 1)(rng))};
        } else if (kind < 0.92) {
            seg = {s, s, unit * 0.01};
        } else if (kind < 0.96) {
            seg = {s, s + 1e-4, 0.0};
        } else {
            seg = {s, s + 1e-3, unit * 3};
        }
        segs.push_back(seg);
    }
    return segs;
}

TEST(BlockPath, AddSegmentsEqualsALoopOfAddSegmentForEveryIntegrator) {
    // midpoint and preintegrated use the default addSegments: the loop's bits. accurate: the same stopping
    // segment and the same opacity bits (its lanes compute A exactly as the scalar fast path), colours
    // within twice the pixel bound (each within kAccurateRelativeError * A_pixel of the exact pixel).
    std::mt19937_64 rng(20261220);
    std::vector<std::string> names = integratorNames();
    names.push_back("preintegrated:64");
    double worst = 0;
    int stopped = 0;
    for (int t = 0; t < 12; ++t) {
        const TransferFunction tf = randomTf(rng);
        for (const std::string &name : names) {
            auto integ = makeIntegrator(name, tf);
            for (int ray = 0; ray < 12; ++ray) {
                const std::vector<RaySegment> segs = randomRay(rng, tf.unitDistance(), size_t(1 + ray * 7));
                for (double terminateBelow : {0.0, 1e-3, 0.3}) {
                    Rgba loop{0.0, -0.0, 0.0, 0.0}, block = loop;
                    const size_t loopDone = loopOfAddSegment(*integ, segs, loop, terminateBelow);
                    const size_t blockDone = integ->addSegments(segs.data(), segs.size(), block, terminateBelow);
                    ASSERT_EQ(blockDone, loopDone) << name << " map " << t << " ray " << ray;
                    stopped += loopDone < segs.size() ? 1 : 0;
                    if (name != "accurate") {
                        EXPECT_TRUE(sameBits(block, loop)) << name;
                        continue;
                    }
                    EXPECT_EQ(std::memcmp(&block.a, &loop.a, sizeof loop.a), 0) << "map " << t << " ray " << ray;
                    const double err = std::max({std::fabs(block.r - loop.r), std::fabs(block.g - loop.g),
                                                 std::fabs(block.b - loop.b)});
                    worst = std::max(worst, err);
                    EXPECT_LE(err, 2 * kAccurateRelativeError * loop.a + 1e-15) << "map " << t << " ray " << ray;
                }
            }
        }
    }
    std::printf("[ measured ] accurate addSegments against its addSegment loop: max %.3g per channel; %d walks "
                "stopped early\n",
                worst, stopped);
    EXPECT_GT(stopped, 50); // termination is exercised
}

TEST(BlockPath, LanesAreWithinTheBoundOfTheReferenceAndGiveTheScalarOpacity) {
    // Three maps: random ones (up to 14 boundaries: the lane-wise count and the per-lane look-up), the ramp
    // a(s) = s with a colour zigzag every 0.05 (20 pieces: the look-up grid; dc up to 1 within a piece, and
    // r, D over the thin, dense and deep boxes), and the rays of randomRay, in lists of 1 to 11 segments (short
    // blocks). Every lane is checked against the long-double reference (1e-7 A), its opacity against the
    // scalar fast path's bits, and both instruction sets against each other bit for bit.
    std::mt19937_64 rng(20261221);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<ColorPoint> zigzag;
    for (int i = 0; i <= 20; ++i) zigzag.push_back({0.05 * i, double(i % 2), double((i + 1) % 2), 0.5});
    const TransferFunction ramp(zigzag, {{0, 0.0}, {1, 1.0}}, 1.0);
    size_t lanes = 0, total = 0, mixedBlocks = 0, shortBlocks = 0;
    double worstRelative = 0;
    const bool avx2 = AccurateIntegrator::avx2Available();
    for (int t = 0; t < 40; ++t) {
        const TransferFunction tf = t % 2 == 0 ? randomTf(rng) : ramp;
        const ReferenceTf ref(tf);
        const AccurateIntegrator accurate(tf);
        const size_t count = size_t(1 + t % 11);
        std::vector<RaySegment> segs;
        if (t % 2 == 0) {
            segs = randomRay(rng, tf.unitDistance(), count);
        } else {
            for (size_t i = 0; i < count; ++i) {
                if (u(rng) < 0.15) { // across pieces: a fallback lane
                    segs.push_back({u(rng), u(rng), 0.1 * u(rng)});
                    continue;
                }
                // Mid-opacity 0.05 to 0.99999, r up to 1/8, depth up to 1/2 (thin, dense and deep boxes), a
                // quarter up to 2.5 (the thick box, and beyond it).
                const double am =
                    1 - std::exp(std::uniform_real_distribution<double>(std::log(1e-5), std::log(0.95))(rng));
                const double h = std::min(0.125 * u(rng) * (1 - am), 0.9 * am) * (u(rng) < 0.5 ? -1 : 1);
                const RampSegment r = rampSegment(am, h, (u(rng) < 0.25 ? 2.5 : 0.5) * u(rng));
                segs.push_back({r.sFront, r.sBack, r.length});
            }
        }
        std::vector<Rgba> out(count), outAvx2(count);
        std::unique_ptr<bool[]> contributes(new bool[count]), contributesAvx2(new bool[count]);
        const size_t inLanes = accurate.blockSegmentColors(AccurateIntegrator::BlockIsa::kBaseline, segs.data(),
                                                           count, out.data(), contributes.get());
        if (avx2) {
            EXPECT_EQ(accurate.blockSegmentColors(AccurateIntegrator::BlockIsa::kAvx2, segs.data(), count,
                                                  outAvx2.data(), contributesAvx2.get()),
                      inLanes);
            for (size_t i = 0; i < count; ++i) {
                EXPECT_TRUE(sameBits(out[i], outAvx2[i])) << "segment " << i;
                EXPECT_EQ(contributes[i], contributesAvx2[i]);
            }
        }
        lanes += inLanes;
        total += count;
        shortBlocks += count % 4 != 0 ? 1 : 0;
        for (size_t base = 0; base < count; base += 4) {
            int fast = 0, other = 0;
            for (size_t i = base; i < std::min(count, base + 4); ++i) {
                AccurateIntegrator::Work work;
                Rgba scalar;
                const bool scalarContributes = accurate.segmentColor(segs[i].sFront, segs[i].sBack, segs[i].length,
                                                                     scalar, &work);
                (work.fastPath ? fast : other) += 1;
                ASSERT_EQ(contributes[i], scalarContributes) << "map " << t << " segment " << i;
                if (!scalarContributes) continue;
                EXPECT_EQ(std::memcmp(&out[i].a, &scalar.a, sizeof scalar.a), 0) << "map " << t << " segment " << i;
                const RefResult want = referenceSegment(ref, segs[i].sFront, segs[i].sBack, segs[i].length);
                const double err = maxChannelError(out[i], want);
                if (want.a > 0) worstRelative = std::max(worstRelative, err / double(want.a));
                ASSERT_LE(err, kAccurateRelativeError * double(want.a) + 1e-14)
                    << "map " << t << " segment " << i << ": " << segs[i].sFront << " -> " << segs[i].sBack
                    << " L=" << segs[i].length;
            }
            mixedBlocks += fast > 0 && other > 0 ? 1 : 0;
        }
    }
    std::printf("[ measured ] block path: %zu of %zu segments in SIMD lanes, %zu blocks mixing lanes and "
                "fallbacks; max error %.3g of the segment opacity%s\n",
                lanes, total, mixedBlocks, worstRelative, avx2 ? "" : " (no AVX2 here: baseline only)");
    EXPECT_GT(lanes, total / 2);
    EXPECT_GT(mixedBlocks, 5u);
    EXPECT_GT(shortBlocks, 20u);
}

// addSegmentsWith(isa) for every instruction set this CPU has, and addSegments (the run-time dispatch), against
// the baseline: the same returned count and the same pixel bits, on the rays of randomRay over random maps and
// the thresholds of early termination (blockSegmentColors compares the lanes alone, above). A CPU without AVX2
// checks the dispatch alone.
TEST(BlockPath, EveryIsaGivesTheBaselineBitsThroughComposition) {
    using Isa = AccurateIntegrator::BlockIsa;
    std::vector<Isa> isas{Isa::kBaseline};
    if (AccurateIntegrator::avx2Available()) isas.push_back(Isa::kAvx2);
    std::mt19937_64 rng(20261223);
    int segments = 0;
    for (int t = 0; t < 16; ++t) {
        const TransferFunction tf = randomTf(rng);
        const AccurateIntegrator accurate(tf);
        for (int ray = 0; ray < 16; ++ray) {
            const std::vector<RaySegment> segs = randomRay(rng, tf.unitDistance(), size_t(1 + ray * 5));
            segments += int(segs.size());
            for (double terminateBelow : {0.0, 1e-3, 0.3}) {
                Rgba baseline{0.0, -0.0, 0.0, 0.0};
                const size_t baselineDone =
                    accurate.addSegmentsWith(Isa::kBaseline, segs.data(), segs.size(), baseline, terminateBelow);
                Rgba dispatched{0.0, -0.0, 0.0, 0.0};
                ASSERT_EQ(accurate.addSegments(segs.data(), segs.size(), dispatched, terminateBelow), baselineDone);
                EXPECT_TRUE(sameBits(dispatched, baseline)) << "map " << t << " ray " << ray << " (dispatch)";
                for (Isa isa : isas) {
                    Rgba acc{0.0, -0.0, 0.0, 0.0};
                    ASSERT_EQ(accurate.addSegmentsWith(isa, segs.data(), segs.size(), acc, terminateBelow), baselineDone)
                        << "map " << t << " ray " << ray;
                    EXPECT_TRUE(sameBits(acc, baseline)) << "map " << t << " ray " << ray << " isa " << int(isa);
                }
            }
        }
    }
    std::printf("[ measured ] %zu instruction set(s) and the dispatch through composition: %d segments, the "
                "baseline's bits\n", isas.size(), segments);
}

TEST(BlockPath, TerminationStopsAtTheSameSegmentAsTheLoop) {
    // 30 segments of opacity about 0.2 each: 1 - acc.a falls by a factor 0.8 per segment, so each threshold
    // stops the walk at a known segment; the thresholds put the stop at every position of a block and in the
    // short last block. The accurate integrator's opacities are the scalar bits, so the stop is the same.
    const TransferFunction tf({{0, 1, 0, 0}, {1, 0, 0, 1}}, {{0, 0.3}, {1, 0.5}}, 1.0);
    std::vector<RaySegment> segs;
    for (int i = 0; i < 30; ++i) segs.push_back({0.01 * i, 0.01 * i + 0.005, 0.5});
    std::set<size_t> positions;
    for (const std::string &name : integratorNames()) {
        auto integ = makeIntegrator(name, tf);
        for (int stop = 1; stop <= 30; ++stop) {
            // Between the transmittance after `stop` segments and after stop - 1 (its geometric middle).
            Rgba probe;
            loopOfAddSegment(*integ, std::vector<RaySegment>(segs.begin(), segs.begin() + stop), probe, 0.0);
            Rgba before;
            loopOfAddSegment(*integ, std::vector<RaySegment>(segs.begin(), segs.begin() + stop - 1), before, 0.0);
            const double threshold = std::sqrt((1 - probe.a) * (1 - before.a));
            Rgba loop, block;
            const size_t loopDone = loopOfAddSegment(*integ, segs, loop, threshold);
            const size_t blockDone = integ->addSegments(segs.data(), segs.size(), block, threshold);
            EXPECT_EQ(loopDone, size_t(stop)) << name; // the threshold does what it is meant to
            EXPECT_EQ(blockDone, loopDone) << name << " stop " << stop;
            EXPECT_EQ(std::memcmp(&block.a, &loop.a, sizeof loop.a), 0) << name << " stop " << stop;
            positions.insert(loopDone % 4);
        }
        // No termination at all (threshold 0) and at once (threshold just below 1: the first check passes).
        Rgba none;
        EXPECT_EQ(integ->addSegments(segs.data(), segs.size(), none, 0.0), segs.size());
        Rgba full{0, 0, 0, 1};
        EXPECT_EQ(integ->addSegments(segs.data(), segs.size(), full, 0.5), 0u) << name;
        EXPECT_EQ(full.a, 1.0);
    }
    EXPECT_EQ(positions.size(), 4u); // every position inside a block
}

// A ray of thin segments only (randomRay's first kind): blocks whose four lanes are all in the fast path's
// boxes, the case addSegments composites straight from the block's vectors.
std::vector<RaySegment> thinRay(std::mt19937_64 &rng, double unit, size_t count) {
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<RaySegment> segs;
    double s = 0.05 + 0.9 * u(rng);
    for (size_t i = 0; i < count; ++i) {
        const double next = std::clamp(
            s + std::exp(std::uniform_real_distribution<double>(-12, -4)(rng)) * (u(rng) < 0.5 ? -1 : 1), 0.0, 1.0);
        segs.push_back({s, next, unit * std::exp(std::uniform_real_distribution<double>(-9, -2)(rng))});
        s = next;
    }
    return segs;
}

// addSegments (either instruction set) is the composition, in order and with the loop's termination test, of
// the segments' own (C, A) that blockSegmentColors reports: the same returned count and the same pixel bits,
// whether a block's four lanes were composited from its vectors at once or lane by lane among fallbacks.
TEST(BlockPath, AddSegmentsIsTheCompositionOfTheBlockColours) {
    using Isa = AccurateIntegrator::BlockIsa;
    std::vector<Isa> isas = {Isa::kBaseline};
    if (AccurateIntegrator::avx2Available()) isas.push_back(Isa::kAvx2);
    std::mt19937_64 rng(20261224);
    size_t allLaneBlocks = 0, otherBlocks = 0, stops = 0;
    for (int t = 0; t < 24; ++t) {
        const TransferFunction tf = randomTf(rng);
        const AccurateIntegrator accurate(tf);
        for (int ray = 0; ray < 12; ++ray) {
            const size_t count = size_t(1 + ray * 9);
            const std::vector<RaySegment> segs =
                ray % 2 == 0 ? thinRay(rng, tf.unitDistance(), count) : randomRay(rng, tf.unitDistance(), count);
            for (Isa isa : isas) {
                std::vector<Rgba> own(count);
                std::unique_ptr<bool[]> contributes(new bool[count]);
                accurate.blockSegmentColors(isa, segs.data(), count, own.data(), contributes.get());
                if (isa == Isa::kBaseline) {
                    for (size_t base = 0; base + 4 <= count; base += 4) {
                        bool all = true;
                        for (size_t i = base; i < base + 4; ++i) {
                            AccurateIntegrator::Work work;
                            Rgba scalar;
                            accurate.segmentColor(segs[i].sFront, segs[i].sBack, segs[i].length, scalar, &work);
                            all = all && work.fastPath;
                        }
                        (all ? allLaneBlocks : otherBlocks) += 1;
                    }
                }
                // Thresholds: none, two fixed ones, and one between the transmittances before and after each
                // of the first segments (a stop at every position of the first blocks).
                std::vector<double> thresholds = {0.0, 1e-3, 0.3};
                Rgba probe;
                for (size_t i = 0; i < std::min<size_t>(count, 9); ++i) {
                    const double before = 1 - probe.a;
                    if (contributes[i])
                        probe = {probe.r + before * own[i].r, probe.g + before * own[i].g, probe.b + before * own[i].b,
                                 probe.a + before * own[i].a};
                    if (1 - probe.a < before) thresholds.push_back(0.5 * (before + (1 - probe.a)));
                }
                for (double terminateBelow : thresholds) {
                    Rgba want{0.0, -0.0, 0.0, 0.0}, got = want;
                    size_t wantDone = count;
                    for (size_t i = 0; i < count; ++i) {
                        if (1.0 - want.a < terminateBelow) {
                            wantDone = i;
                            break;
                        }
                        if (!contributes[i]) continue;
                        const double tr = 1 - want.a;
                        want.r += tr * own[i].r;
                        want.g += tr * own[i].g;
                        want.b += tr * own[i].b;
                        want.a += tr * own[i].a;
                    }
                    const size_t gotDone = accurate.addSegmentsWith(isa, segs.data(), count, got, terminateBelow);
                    ASSERT_EQ(gotDone, wantDone) << "map " << t << " ray " << ray;
                    EXPECT_TRUE(sameBits(got, want))
                        << "map " << t << " ray " << ray << " threshold " << terminateBelow;
                    stops += gotDone < count ? 1 : 0;
                }
            }
        }
    }
    std::printf("[ measured ] composition of the block colours: %zu blocks of four fast-path lanes, %zu other "
                "blocks, %zu walks stopped early\n",
                allLaneBlocks, otherBlocks, stops);
    EXPECT_GT(allLaneBlocks, 200u); // both ways of compositing a block are exercised
    EXPECT_GT(otherBlocks, 50u);
    EXPECT_GT(stops, 100u);
}

// The block path keeps the coefficients of the last piece that a whole block shared and reloads them when the
// piece changes: blocks in pieces 1, 1, 2, 1, 3, 3, 2, 4, then a block across two pieces (a gather), a block
// with a fallback lane and one in piece 1 again, on a map of five boundaries (two groups of the lane-wise
// count) whose neighbouring pieces have opposite colours. Every lane against the scalar path: the same opacity
// bits, the colour within the two paths' bounds (a stale piece would be off by the colour change, about 0.1 A).
TEST(BlockPath, BlocksInChangingPiecesTakeTheirOwnPiecesCoefficients) {
    const TransferFunction tf({{0, 0, 0, 0}, {0.25, 1, 0, 1}, {0.5, 0, 1, 0}, {0.75, 1, 1, 0}, {1, 0, 0, 1}},
                              {{0, 0.2}, {1, 0.6}}, 1.0);
    const AccurateIntegrator accurate(tf);
    ASSERT_EQ(TransferFunctionTable(tf).boundaries().size(), 5u);
    std::vector<RaySegment> segs;
    auto block = [&](double centre) {
        for (int i = 0; i < 4; ++i) segs.push_back({centre + 0.002 * i, centre + 0.002 * i + 0.001, 0.05});
    };
    for (int piece : {1, 1, 2, 1, 3, 3, 2, 4}) block(0.25 * piece - 0.125);
    for (double s : {0.24, 0.245, 0.26, 0.265}) segs.push_back({s, s + 0.001, 0.05}); // pieces 1 and 2
    block(0.125);
    segs[segs.size() - 2] = {0.1, 0.6, 0.05}; // across pieces: segmentColor
    block(0.125);
    using Isa = AccurateIntegrator::BlockIsa;
    std::vector<Isa> isas = {Isa::kBaseline};
    if (AccurateIntegrator::avx2Available()) isas.push_back(Isa::kAvx2);
    for (Isa isa : isas) {
        std::vector<Rgba> out(segs.size());
        std::unique_ptr<bool[]> contributes(new bool[segs.size()]);
        const size_t inLanes =
            accurate.blockSegmentColors(isa, segs.data(), segs.size(), out.data(), contributes.get());
        EXPECT_EQ(inLanes, segs.size() - 1);
        for (size_t i = 0; i < segs.size(); ++i) {
            Rgba scalar;
            ASSERT_TRUE(accurate.segmentColor(segs[i].sFront, segs[i].sBack, segs[i].length, scalar));
            ASSERT_TRUE(contributes[i]);
            EXPECT_EQ(std::memcmp(&out[i].a, &scalar.a, sizeof scalar.a), 0) << "segment " << i;
            const double err = std::max({std::fabs(out[i].r - scalar.r), std::fabs(out[i].g - scalar.g),
                                         std::fabs(out[i].b - scalar.b)});
            EXPECT_LE(err, 2 * kAccurateRelativeError * scalar.a) << "segment " << i;
        }
    }
}

TEST(FastExtinction, LaneVersionsHaveTheScalarBits) {
    // The lane versions of g(a), e^-y - 1 (7 and 12 terms, and the halved one) against the scalar ones, bit
    // for bit, on both sides of the direct limit 1/256, every slice end, the clamp and random values.
    const ExtinctionTable &g = ExtinctionTable::instance();
    std::mt19937_64 rng(20261222);
    std::vector<double> opacities = {0.0, 1e-300, 1.0 / 256, std::nextafter(1.0 / 256, 1.0), 0.5, kMaxOpacity};
    for (int e = 1; e <= 20; ++e)
        for (int j = 0; j <= 128; j += 3) {
            const double w = std::ldexp(1 + j / 128.0, -e);
            for (double a : {1 - w, std::nextafter(1 - w, 0.0), std::nextafter(1 - w, 1.0)})
                if (a >= 0 && a <= kMaxOpacity) opacities.push_back(a);
        }
    for (int i = 0; i < 4000; ++i) {
        opacities.push_back(std::uniform_real_distribution<double>(0, kMaxOpacity)(rng));
        opacities.push_back(1 - std::exp(std::uniform_real_distribution<double>(std::log(1e-6), 0)(rng)));
    }
    while (opacities.size() % 4) opacities.push_back(0.25);
    for (size_t i = 0; i < opacities.size(); i += 4) {
        const DoubleLanes a = {opacities[i], opacities[i + 1], opacities[i + 2], opacities[i + 3]};
        const DoubleLanes lanes = g.lanes(a);
        const DoubleLanes y = a * 0.5; // depths in [0, 1/2]
        const DoubleLanes e7 = expm1NegativeTaylor<7>(y), e12 = expm1NegativeTaylor<12>(y);
        const DoubleLanes half = expm1NegativeUpToHalf(y), octaved = expm1NegativeUpToTwo(4 * y);
        for (int j = 0; j < 4; ++j) {
            const double scalar = g(a[j]), lane = lanes[j];
            ASSERT_EQ(std::memcmp(&scalar, &lane, sizeof lane), 0) << "a = " << a[j];
            const double s7 = expm1NegativeTaylor<7>(y[j]), s12 = expm1NegativeTaylor<12>(y[j]);
            const double sHalf = expm1NegativeUpToHalf(y[j]);
            const double l7 = e7[j], l12 = e12[j], lHalf = half[j];
            ASSERT_EQ(std::memcmp(&s7, &l7, sizeof l7), 0) << "y = " << y[j];
            ASSERT_EQ(std::memcmp(&s12, &l12, sizeof l12), 0) << "y = " << y[j];
            ASSERT_EQ(std::memcmp(&sHalf, &lHalf, sizeof lHalf), 0) << "y = " << y[j];
            const double sOctaved = expm1NegativeUpToTwo(4 * y[j]), lOctaved = octaved[j];
            ASSERT_EQ(std::memcmp(&sOctaved, &lOctaved, sizeof lOctaved), 0) << "y = " << 4 * y[j];
        }
    }
}

TEST(FastPath, BlockRulesBoundIsAtMostTheScalarRulesBound) {
    // The block path gives a lane its own box's rule or a higher one of the same box (docs/integrators.md,
    // "Block path"). At the corner of each scalar rule's sub-box (the box's D and r limits, the rule's nu'
    // limit), the a-priori bound of every rule the block may give that lane instead is at most the scalar
    // rule's bound and within half the budget: the bound decreases with n on all boxes concerned.
    struct SubBox {
        const char *box;
        Real depth, r, slope;
        int scalarRule;
        std::vector<int> blockRules;
    };
    const std::vector<SubBox> corners = {
        {"thin", 0.25, 1.0L / 32, 0.125L, 3, {4, 5}}, {"thin", 0.25, 1.0L / 32, 1.0L, 4, {5}},
        {"thin", 0.25, 1.0L / 32, 3.0L, 5, {}},       {"dense", 0.25, 1.0L / 8, 0.5L, 4, {5}},
        {"dense", 0.25, 1.0L / 8, 2.0L, 5, {}},       {"deep", 0.5, 1.0L / 8, 0.25L, 4, {5}},
        {"deep", 0.5, 1.0L / 8, 1.0L, 5, {}},
    };
    for (const SubBox &c : corners) {
        const Real lambda = 2 * c.r / (1 - c.r), nu = c.slope / (1 - c.r), absorbed = -std::expm1(-c.depth);
        const Real scalarBound = fastPathBound(c.scalarRule, c.depth, nu, lambda) / absorbed;
        EXPECT_LE(scalarBound, 0.5L * kAccurateRelativeError) << c.box;
        for (int n : c.blockRules) {
            const Real bound = fastPathBound(n, c.depth, nu, lambda) / absorbed;
            std::printf("[ measured ] %s, nu' <= %.3g: scalar n=%d %.3g of A, block n=%d %.3g of A\n", c.box,
                        double(c.slope), c.scalarRule, double(scalarBound), n, double(bound));
            EXPECT_LE(bound, scalarBound) << c.box << " n=" << n;
        }
    }
}

} // namespace
} // namespace tetscan

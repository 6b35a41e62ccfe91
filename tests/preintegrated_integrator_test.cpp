// The pre-integration table integrator: exact where its construction says it is (a constant scalar on a grid
// value at any length; the reference length between grid values), converging with the table size elsewhere,
// and named and refused by the factory like the others.
#include "core/error.h"
#include "scene/accurate_integrator.h"
#include "scene/integrator.h"
#include "scene/preintegrated_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <array>
#include <random>
#include <vector>

namespace tetscan {
namespace {

TransferFunction mapWithSteps() {
    return TransferFunction({{0, 0.1, 0.2, 0.9}, {4, 0.9, 0.9, 0.3}, {10, 0.8, 0.1, 0.1}},
                            {{0, 0.0}, {3, 0.4}, {6, 0.1}, {10, 0.9}}, 2.0);
}

Rgba exactSegment(const AccurateIntegrator &exact, double s0, double s1, double length) {
    Rgba out;
    exact.segmentColor(s0, s1, length, out);
    return out;
}

double maxChannelDifference(const Rgba &a, const Rgba &b) {
    return std::max({std::fabs(a.r - b.r), std::fabs(a.g - b.g), std::fabs(a.b - b.b), std::fabs(a.a - b.a)});
}

// Relative rounding of the table's log/exp round trip and the bilinear sums: a few ulps of values <= 1.
constexpr double kRoundTrip = 1e-13;

TEST(Preintegrated, ConstantScalarOnAGridValueIsExactAtAnyLength) {
    const TransferFunction tf = mapWithSteps();
    const PreintegratedIntegrator table(tf, 11); // grid step 1 over [0, 10]
    const AccurateIntegrator exact(tf);
    for (double s : {1.0, 3.0, 7.0, 10.0})
        for (double length : {0.01, 0.5, 2.0, 9.0}) {
            Rgba got;
            table.addSegment(s, s, length, got);
            EXPECT_LT(maxChannelDifference(got, exactSegment(exact, s, s, length)), kRoundTrip) << s << " " << length;
        }
}

TEST(Preintegrated, ReferenceLengthBetweenGridValuesIsExact) {
    const TransferFunction tf = mapWithSteps();
    const PreintegratedIntegrator table(tf, 11);
    const AccurateIntegrator exact(tf);
    for (double s0 : {0.0, 2.0, 5.0})
        for (double s1 : {1.0, 4.0, 9.0}) {
            Rgba got;
            table.addSegment(s0, s1, tf.unitDistance(), got);
            EXPECT_LT(maxChannelDifference(got, exactSegment(exact, s0, s1, tf.unitDistance())), kRoundTrip);
        }
}

// At the reference length only the bilinear interpolation errs, and it shrinks with the table; at other
// lengths the transmittance's shape along the segment is the reference one's, an error no table size removes
// (printed: it is what bench_tradeoff measures on real meshes).
TEST(Preintegrated, InterpolationErrorShrinksWithTheTableSize) {
    const TransferFunction tf = mapWithSteps();
    const AccurateIntegrator exact(tf);
    std::mt19937_64 rng(3);
    // Scalars inside the map's range (a part beyond it is looked up as a shorter constant piece, which is
    // the length approximation again, not interpolation).
    std::uniform_real_distribution<double> s(0, 10), len(0.25, 4.0);
    std::vector<std::array<double, 3>> segments(400);
    for (auto &g : segments) g = {s(rng), s(rng), len(rng) * tf.unitDistance()};
    double previous = HUGE_VAL;
    for (int n : {8, 64, 512}) {
        const PreintegratedIntegrator table(tf, n);
        double atReference = 0, atOtherLengths = 0;
        for (const auto &g : segments) {
            Rgba got, other;
            table.addSegment(g[0], g[1], tf.unitDistance(), got);
            atReference = std::max(atReference, maxChannelDifference(got, exactSegment(exact, g[0], g[1], tf.unitDistance())));
            table.addSegment(g[0], g[1], g[2], other);
            atOtherLengths = std::max(atOtherLengths, maxChannelDifference(other, exactSegment(exact, g[0], g[1], g[2])));
        }
        std::printf("table %d: max error %.3g at the reference length, %.3g at lengths 0.25 to 4 of it\n", n,
                    atReference, atOtherLengths);
        EXPECT_LT(atReference, previous / 4) << n; // bilinear: error ~ step^2 away from the map's kinks
        EXPECT_GT(atOtherLengths, atReference) << n;
        previous = atReference;
    }
}

TEST(Preintegrated, ZeroOpacityLeavesThePixelUntouched) {
    const TransferFunction tf({{0, 1, 1, 1}, {1, 1, 1, 1}}, {{0, 0}, {1, 0}}, 1.0);
    const PreintegratedIntegrator table(tf, 16);
    Rgba acc{0.25, 0.5, 0.125, 0.5};
    const Rgba before = acc;
    table.addSegment(0.2, 0.7, 3.0, acc);
    EXPECT_EQ(std::memcmp(&acc, &before, sizeof acc), 0);
}

TEST(Preintegrated, FactoryNamesAndRefusals) {
    const TransferFunction tf = mapWithSteps();
    EXPECT_EQ(makeIntegrator("preintegrated", tf)->name(), "preintegrated");
    EXPECT_EQ(makeIntegrator("preintegrated:64", tf)->name(), "preintegrated:64");
    auto refused = [&](const std::string &name, const std::string &message) {
        try {
            makeIntegrator(name, tf);
            ADD_FAILURE() << name << ": expected UsageError";
        } catch (const UsageError &e) {
            EXPECT_EQ(std::string(e.what()), message);
            EXPECT_EQ(e.exitCode(), kExitUsage);
        }
    };
    refused("preintegrated:1", "preintegrated table size must be between 2 and 4096, not 1");
    refused("preintegrated:5000", "preintegrated table size must be between 2 and 4096, not 5000");
    refused("preintegrated:x", "integrator \"preintegrated:x\": the table size after \"preintegrated:\" must be a whole number");
    refused("preintegrated:", "integrator \"preintegrated:\": the table size after \"preintegrated:\" must be a whole number");
}

} // namespace
} // namespace tetscan

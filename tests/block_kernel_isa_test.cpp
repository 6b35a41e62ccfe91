// The accurate integrator's block path on every instruction set (docs/integrators.md, "Block path" and
// "AVX-512: two blocks per pass"): the AVX-512 kernel, which computes two consecutive blocks of four segments per
// pass, must give the AVX2 and baseline kernels' bits for every output (the composited pixel, the count of
// composited segments, each segment's own colour and whether it contributes), on rays built to reach every
// branch: consecutive blocks of different configurations, short last blocks, pieces shared and not, more
// boundaries than the lane-wise count takes, non-finite segments, termination inside either block of a pass.
#include "scene/accurate_integrator.h"
#include "scene/integrator.h"
#include "scene/transfer_function.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace tetscan {
namespace {

using Isa = AccurateIntegrator::BlockIsa;

// The instruction sets the AVX-512 kernel is compared with (baseline always; AVX2 where the CPU has it).
std::vector<Isa> referenceIsas() {
    std::vector<Isa> isas{Isa::kBaseline};
    if (AccurateIntegrator::avx2Available()) isas.push_back(Isa::kAvx2);
    return isas;
}

const char *isaName(Isa isa) { return isa == Isa::kBaseline ? "baseline" : isa == Isa::kAvx2 ? "avx2" : "avx512"; }

// The AVX-512 kernel's instructions trap on a CPU (or OS) without them, so its comparisons can only run where they
// exist; elsewhere the skip says why, and the other tests here and in integrator_test still compare the AVX2 and
// baseline kernels.
#define SKIP_WITHOUT_AVX512()                                                                                        \
    do {                                                                                                              \
        if (!AccurateIntegrator::avx512Available())                                                                  \
            GTEST_SKIP() << "this CPU (or OS) lacks avx512f, avx512dq or avx512vl: the AVX-512 kernel cannot run here"; \
    } while (0)

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(const Rgba &a, const Rgba &b) {
    return sameBits(a.r, b.r) && sameBits(a.g, b.g) && sameBits(a.b, b.b) && sameBits(a.a, b.a);
}
std::string show(const Rgba &c) {
    char text[160];
    std::snprintf(text, sizeof text, "{%a, %a, %a, %a}", c.r, c.g, c.b, c.a);
    return text;
}

// Sorted scalars in [0, 1], a step (two equal) now and then.
std::vector<double> sortedScalars(std::mt19937_64 &rng, int n) {
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> s(size_t(n), 0.0);
    for (double &v : s) v = u(rng);
    std::sort(s.begin(), s.end());
    if (n > 2 && u(rng) < 0.3) s[1] = s[2];
    return s;
}

// A map with `colourPoints` and `opacityPoints` points on [0, 1]: opacities random, some 0 and some 1 (clamp
// crossings), unit distance over a range so that the same lengths are thin in one map and thick in another.
TransferFunction randomMap(std::mt19937_64 &rng, int colourPoints, int opacityPoints) {
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<ColorPoint> colors;
    for (double s : sortedScalars(rng, colourPoints)) colors.push_back({s, u(rng), u(rng), u(rng)});
    std::vector<OpacityPoint> opacities;
    for (double s : sortedScalars(rng, opacityPoints)) {
        double a = u(rng);
        if (u(rng) < 0.15) a = 0;
        if (u(rng) < 0.1) a = 1;
        opacities.push_back({s, a});
    }
    return TransferFunction(colors, opacities, std::exp(std::uniform_real_distribution<double>(-2, 1)(rng)));
}

// The maps of the tests: the default one (one opacity piece, two colour pieces), a constant colour, few pieces
// (the lane-wise count of one group of four boundaries), 5 to 8 boundaries (two groups), and more than 8 (the
// per-lane pieceIndex), each asserted by its boundary count.
struct NamedMap {
    std::string name;
    TransferFunction tf;
};
std::vector<NamedMap> testMaps(std::mt19937_64 &rng) {
    std::vector<NamedMap> maps;
    maps.push_back({"default", defaultTransferFunction(0.0, 1.0, 1.0)});
    maps.push_back({"default, short unit", defaultTransferFunction(0.0, 1.0, 0.05)});
    maps.push_back({"constant colour", TransferFunction({{0, 0.3, 0.6, 0.9}}, {{0, 0.0}, {1, 0.9}}, 0.5)});
    for (int i = 0; i < 3; ++i) maps.push_back({"few pieces", randomMap(rng, 3, 3)});
    for (int i = 0; i < 3; ++i) maps.push_back({"two groups", randomMap(rng, 4, 5)});
    for (int i = 0; i < 3; ++i) maps.push_back({"many pieces", randomMap(rng, 9, 12)});
    return maps;
}

// A ray of `count` segments, block by block (four at a time, as the kernel takes them) in one style per block, so
// that consecutive blocks often take different configurations: thin, dense (opacity near 1), long (deep and
// thick), coherent (each front the previous back, in one piece for long stretches), random (pieces crossed),
// degenerate (constant scalars, zero or negative lengths, NaN and infinite values).
std::vector<RaySegment> randomRay(std::mt19937_64 &rng, size_t count) {
    std::uniform_real_distribution<double> u(0, 1);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    std::vector<RaySegment> ray(count);
    double s = u(rng);
    for (size_t base = 0; base < count; base += 4) {
        const int style = int(u(rng) * 6);
        for (size_t j = base; j < std::min(count, base + 4); ++j) {
            RaySegment &seg = ray[j];
            switch (style) {
            case 0: // thin: short, small scalar change
            case 1: { // coherent: the same but continuing the previous segment
                const double front = style == 1 ? s : u(rng);
                seg = {front, std::clamp(front + 0.004 * (u(rng) - 0.5), 0.0, 1.0), 0.001 + 0.02 * u(rng)};
                break;
            }
            case 2: { // dense: scalars where the random maps often reach opacity 1
                const double front = 0.9 + 0.1 * u(rng);
                seg = {front, std::clamp(front + 0.01 * (u(rng) - 0.5), 0.0, 1.0), std::exp(-7 + 6 * u(rng))};
                break;
            }
            case 3: { // long: deep and thick depths, and beyond the fast path
                const double front = u(rng);
                seg = {front, std::clamp(front + 0.02 * (u(rng) - 0.5), 0.0, 1.0), std::exp(-3 + 4 * u(rng))};
                break;
            }
            case 4: // random: often across pieces
                seg = {u(rng), u(rng), std::exp(-6 + 6 * u(rng))};
                break;
            default: { // degenerate, mixed with thin ones
                const double front = u(rng);
                seg = {front, front + 0.003 * (u(rng) - 0.5), 0.01 * u(rng)};
                switch (int(u(rng) * 20)) { // about a third of these stay thin segments
                case 0: case 1: case 2: seg.sBack = seg.sFront; break; // constant scalar
                case 3: case 4: seg.length = 0; break;
                case 5: seg.length = -0.01; break;
                case 6: case 7: seg.sBack = nan; break;
                case 8: seg.sFront = nan; break;
                case 9: seg.sFront = inf, seg.sBack = -inf; break;
                case 10: seg.length = inf; break;
                case 11: seg.length = nan; break;
                case 12: seg.sFront = -0.5, seg.sBack = 1.5; break; // beyond the map's ends
                default: break;
                }
                break;
            }
            }
            s = std::isfinite(seg.sBack) ? seg.sBack : u(rng);
        }
    }
    return ray;
}

// A starting pixel: empty, partly filled, or (a caller's own acc, which the kernel must take on the per-segment
// path) with an opacity outside [0, 1].
Rgba startingPixel(std::mt19937_64 &rng) {
    std::uniform_real_distribution<double> u(0, 1);
    const double pick = u(rng);
    if (pick < 0.4) return Rgba{};
    if (pick < 0.8) return Rgba{0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.9 * u(rng)};
    const double outside[] = {-0.25, 1.0 + 1e-9, 1.5, -1e-300};
    return Rgba{u(rng), u(rng), u(rng), outside[int(u(rng) * 4) % 4]};
}

TEST(BlockKernelIsa, Avx512CompositesTheBitsOfEveryOtherIsaOnRandomRays) {
    SKIP_WITHOUT_AVX512();
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> u(0, 1);
    const double thresholds[] = {0.0, 1e-5, 0.5};
    size_t rays = 0, stopped = 0, segments = 0;
    for (const NamedMap &map : testMaps(rng)) {
        const AccurateIntegrator accurate(map.tf);
        for (int r = 0; r < 120; ++r) {
            const size_t count = r < 12 ? size_t(r) : size_t(u(rng) * 201); // 0 to 200 segments
            const std::vector<RaySegment> ray = randomRay(rng, count);
            const Rgba start = startingPixel(rng);
            for (double terminateBelow : thresholds) {
                Rgba wide = start;
                const size_t done = accurate.addSegmentsWith(Isa::kAvx512, ray.data(), count, wide, terminateBelow);
                for (Isa isa : referenceIsas()) {
                    Rgba reference = start;
                    const size_t expected = accurate.addSegmentsWith(isa, ray.data(), count, reference, terminateBelow);
                    ASSERT_EQ(done, expected) << map.name << ", ray " << r << " of " << count << " segments, threshold "
                                              << terminateBelow << ", against " << isaName(isa);
                    ASSERT_TRUE(sameBits(wide, reference))
                        << map.name << ", ray " << r << ", threshold " << terminateBelow << ": avx512 " << show(wide)
                        << ", " << isaName(isa) << " " << show(reference);
                }
                ++rays;
                stopped += done < count ? 1 : 0;
                segments += count;
            }
        }
    }
    // The rays must have reached early termination often (inside both blocks of a pass), or the replay went untested.
    EXPECT_GT(stopped, rays / 10) << stopped << " of " << rays << " rays stopped early";
    std::printf("[ info ] %zu rays (%zu segments), %zu stopped early: every ISA the same bits\n", rays, segments,
                stopped);
}

TEST(BlockKernelIsa, Avx512GivesEveryOtherIsasSegmentColours) {
    SKIP_WITHOUT_AVX512();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    size_t inLanes = 0, total = 0;
    for (const NamedMap &map : testMaps(rng)) {
        const AccurateIntegrator accurate(map.tf);
        for (int r = 0; r < 150; ++r) {
            const size_t count = r < 12 ? size_t(r) : size_t(u(rng) * 201);
            const std::vector<RaySegment> ray = randomRay(rng, count);
            std::vector<Rgba> wide(count);
            const std::unique_ptr<bool[]> wideContributes(new bool[count + 1]);
            bool *wideFlags = wideContributes.get();
            const size_t wideLanes = accurate.blockSegmentColors(Isa::kAvx512, ray.data(), count, wide.data(), wideFlags);
            for (Isa isa : referenceIsas()) {
                std::vector<Rgba> out(count);
                const std::unique_ptr<bool[]> contributes(new bool[count + 1]);
                bool *flags = contributes.get();
                ASSERT_EQ(wideLanes, accurate.blockSegmentColors(isa, ray.data(), count, out.data(), flags))
                    << map.name << ", ray " << r << ", against " << isaName(isa);
                for (size_t i = 0; i < count; ++i) {
                    ASSERT_EQ(wideFlags[i], flags[i]) << map.name << ", ray " << r << ", segment " << i;
                    ASSERT_TRUE(sameBits(wide[i], out[i]))
                        << map.name << ", ray " << r << ", segment " << i << " {" << ray[i].sFront << ", "
                        << ray[i].sBack << ", " << ray[i].length << "}: avx512 " << show(wide[i]) << ", "
                        << isaName(isa) << " " << show(out[i]);
                }
            }
            inLanes += wideLanes;
            total += count;
        }
    }
    // Most segments in lanes and some not: both the lanes and the scalar fallback were compared.
    EXPECT_GT(inLanes, total / 3);
    EXPECT_LT(inLanes, total);
    std::printf("[ info ] %zu of %zu segments in lanes\n", inLanes, total);
}

TEST(BlockKernelIsa, TheTestMapsHaveTheirBoundaryCounts) {
    // Both tests draw their maps from these seeds: each set must reach the three ways of finding a lane's piece.
    for (unsigned seed : {20261214u, 7u}) {
        std::mt19937_64 rng(seed);
        int oneGroup = 0, twoGroups = 0, perLane = 0;
        for (const NamedMap &map : testMaps(rng)) {
            const size_t boundaries = TransferFunctionTable(map.tf).boundaries().size();
            oneGroup += boundaries <= 4 ? 1 : 0;
            twoGroups += boundaries > 4 && boundaries <= size_t(TransferFunctionTable::kCountedBoundaries) ? 1 : 0;
            perLane += boundaries > size_t(TransferFunctionTable::kCountedBoundaries) ? 1 : 0;
        }
        EXPECT_GE(oneGroup, 1) << "seed " << seed << ": no map with at most 4 boundaries";
        EXPECT_GE(twoGroups, 1) << "seed " << seed << ": no map with 5 to 8 boundaries";
        EXPECT_GE(perLane, 1) << "seed " << seed << ": no map with more than 8 boundaries";
    }
}

// Termination at every position of both blocks of a pass: the threshold set just above the transmittance before
// segment i of a ray of equal thin segments, so the ray stops exactly there on every ISA.
TEST(BlockKernelIsa, Avx512StopsAtEveryPositionOfAPassLikeTheOtherIsas) {
    SKIP_WITHOUT_AVX512();
    const TransferFunction tf = defaultTransferFunction(0.0, 1.0, 1.0);
    const AccurateIntegrator accurate(tf);
    std::vector<RaySegment> ray;
    for (int i = 0; i < 24; ++i) ray.push_back({0.6 + 0.001 * i, 0.6 + 0.001 * (i + 1), 0.3});
    for (size_t stop = 1; stop < ray.size(); ++stop) {
        // The transmittance before segment `stop`, from the baseline's own composition of the first `stop`.
        Rgba before;
        ASSERT_EQ(accurate.addSegmentsWith(Isa::kBaseline, ray.data(), stop, before, 0.0), stop);
        const double threshold = 1 - before.a;
        const double above = std::nextafter(threshold, 1.0);
        for (double terminateBelow : {threshold, above}) {
            Rgba wide;
            const size_t done = accurate.addSegmentsWith(Isa::kAvx512, ray.data(), ray.size(), wide, terminateBelow);
            if (terminateBelow == above) {
                EXPECT_EQ(done, stop) << "threshold just above the transmittance";
            }
            for (Isa isa : referenceIsas()) {
                Rgba reference;
                EXPECT_EQ(done, accurate.addSegmentsWith(isa, ray.data(), ray.size(), reference, terminateBelow))
                    << "stop " << stop << ", " << isaName(isa);
                EXPECT_TRUE(sameBits(wide, reference)) << "stop " << stop << ", " << isaName(isa);
            }
        }
    }
}

} // namespace
} // namespace tetscan

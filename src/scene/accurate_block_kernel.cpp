// The accurate integrator's block path (addSegments, the renderer's call): the single-piece fast path of
// src/scene/accurate_integrator.cpp four segments at a time in SIMD lanes, one proven rule per block
// (docs/integrators.md, "Block path"; the argument why it keeps the bound is below, above BlockKernel).
// The arithmetic the lanes share with the scalar fast path is in accurate_integrator_detail.h.
#include "core/check.h"
#include "scene/accurate_integrator.h"
#include "scene/accurate_integrator_detail.h"
#include "scene/fast_extinction.h"

#include <algorithm>
#include <cstddef> // offsetof
#include <cstdint>
#include <cstring>
#include <emmintrin.h> // _mm_movemask_pd (SSE2, part of x86-64)
#include <limits>
#include <vector>

// The block path's helpers that take or return 4-double vectors (Lanes, below; also the lane templates of
// accurate_integrator_detail.h and fast_extinction.h) are all inlined into the run and colorList functions
// (always_inline), so no such vector crosses a call and GCC's psABI note (32-byte vectors are passed
// differently with and without AVX) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {

// ---- The block path (docs/integrators.md, "Block path") --------------------------------------------
// Four segments at a time. Per lane (scalar) only the gathers: the piece's coefficients (one broadcast
// when the four share a piece, kept for the next blocks in that piece) and g(a_k) of the extinction knot; lane-wise, in one GCC vector of four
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
// The thick box (1/2 < D <= 2, r <= 1/8, nu' <= 1/4: n = 6, 8-term node depths, octaved exponentials; its one
// rule is proven at its corner, 8.0e-9 A) is not part of that choice: its lanes take a second pass of their own,
// selected into them, so a block's other lanes get exactly the configuration and bits they had without it.
// Determinism: the blocks are the list's segments 0-3, 4-7, ...; the lanes' arithmetic is the same IEEE
// operations in AVX2 and in SSE2 halves (no FMA: the target adds "avx2" only), so the bits depend on the
// segment list alone (not on the segment alone: the block's rule depends on its neighbours).
namespace {
using namespace accurate_detail;
using Lanes = DoubleLanes;
using LaneBits = Int64Lanes;
constexpr int kLanes = 4;
constexpr unsigned kAllLanes = (1u << kLanes) - 1;
// TransferFunctionTable::pieceIndex counts up to this many boundaries; the block path counts lane-wise up to
// the same number, and calls pieceIndex per lane beyond.
constexpr size_t kCountedBoundaries = size_t(TransferFunctionTable::kCountedBoundaries);

[[gnu::always_inline]] inline Lanes broadcast(double x) { return Lanes{x, x, x, x}; }
[[gnu::always_inline]] inline Lanes absLanes(Lanes x) { // fabs: clear the sign bit
    return (Lanes)((LaneBits)x & LaneBits{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX});
}
// TransferFunctionTable::opacity's clamp, lane-wise (NaN stays NaN as there). AVX2: vmaxpd and vminpd, two
// instructions instead of GCC's two compares, a blend and an and-not for the selects (it does not turn them into
// min/max). Each returns its second source unless the first compares greater (less), unordered included:
// max(0, a) = 0 > a ? 0 : a keeps NaN and -0 as `a < 0 ? 0 : a` does, and min(top, m) = top < m ? top : m is
// `m > top ? top : m`; the two limits cannot both apply, so the order of the two clamps is immaterial. Inline asm
// for laneMask's reason (below); baseline and Clang take the selects.
template <bool kAvx2> [[gnu::always_inline]] inline Lanes clampOpacity(Lanes a) {
    const Lanes zero = broadcast(0), top = broadcast(kMaxOpacity);
#if !defined(__clang__)
    if constexpr (kAvx2) {
        Lanes low, clamped;
        asm("vmaxpd %2, %1, %0" : "=x"(low) : "x"(zero), "x"(a));
        asm("vminpd %2, %1, %0" : "=x"(clamped) : "x"(top), "x"(low));
        return clamped;
    }
#endif
    return a < zero ? zero : (a > top ? top : a);
}

// The lanes of a comparison (all bits set or clear) as bits 0-3 of an integer, lane j in bit j: the tests of a
// block (is any lane deep? are all four computed in lanes?) in one instruction instead of a lane-by-lane
// extraction. AVX2: vmovmskpd on the 256-bit register. It is written as inline asm because the intrinsic
// carries target("avx"), and an always-inline function of that target cannot be inlined through the kernel's
// templates, which are compiled for both targets (GCC: "target specific option mismatch"); this branch is only
// instantiated for runAvx2 and colorListAvx2. Baseline: movmskpd (SSE2) on each 128-bit half.
// Clang (the fuzzers' compiler) checks an asm operand against the enclosing function's own target, so it takes
// the SSE2 form in both: the same bits.
template <bool kAvx2> [[gnu::always_inline]] inline unsigned laneMask(LaneBits m) {
#if !defined(__clang__)
    if constexpr (kAvx2) {
        int bits;
        asm("vmovmskpd %1, %0" : "=r"(bits) : "x"(m));
        return unsigned(bits);
    }
#endif
    __m128d low, high;
    std::memcpy(&low, &m, sizeof low);
    std::memcpy(&high, reinterpret_cast<const char *>(&m) + sizeof low, sizeof high);
    return unsigned(_mm_movemask_pd(low)) | (unsigned(_mm_movemask_pd(high)) << 2);
}

// The transfer function's boundaries for the lane-wise piece count, taken once per addSegments call: each
// broadcast to four lanes, padded with -inf to whole groups of four (x < -inf is false for every x, NaN and
// -inf included, so the padding counts nothing and the count is that of the boundaries alone).
struct CountedEdges {
    Lanes edge[kCountedBoundaries];
    size_t groups = 0; // groups of four edges (1 or 2); 0: more than kCountedBoundaries, pieceIndex per lane
};
static_assert(kCountedBoundaries == 2 * kLanes, "the count takes one or two groups of four edges");

enum class LaneKind : unsigned char { kNothing, kLanes, kScalar };
} // namespace

struct AccurateIntegrator::BlockKernel {
    // The own (C, A) of up to kLanes segments, and how composition takes each lane: bit j of `inLanes` set,
    // computed here; else bit j of `nothing` set, it adds nothing (a zero opacity, an underflowing depth or a
    // padding lane of a short block); else it goes through segmentColor.
    struct Block {
        Lanes r, g, b, a; // lane j: segment j's own premultiplied colour and opacity
        unsigned inLanes = 0, nothing = 0;
        LaneKind kind(size_t j) const {
            return (inLanes >> j) & 1 ? LaneKind::kLanes : (nothing >> j) & 1 ? LaneKind::kNothing : LaneKind::kScalar;
        }
    };

    // A piece's coefficients in lanes: each lane's own (gather), or one piece's broadcast (PieceLanes).
    struct Coefficients {
        Lanes origin, alpha0, alphaSlope, rgb0[3], rgbSlope[3];
        // Each lane's own piece: the four 72-byte pieces transposed in registers, doubles 0-3 and 4-7 of each as a
        // 4x4 block (two 128-bit loads per piece and four unpacks each, as loadSegments), the ninth by scalar loads
        // (GCC's element-wise gather of the nine vectors was about 80 instructions).
        [[gnu::always_inline]] void gather(const TransferFunctionTable &table, const std::int64_t k[kLanes]) {
            static_assert(sizeof(TransferFunctionPiece) == 9 * sizeof(double), "a piece is nine packed doubles");
            static_assert(offsetof(TransferFunctionPiece, alpha0) == 1 * sizeof(double) &&
                              offsetof(TransferFunctionPiece, alphaSlope) == 2 * sizeof(double) &&
                              offsetof(TransferFunctionPiece, rgb0) == 3 * sizeof(double) &&
                              offsetof(TransferFunctionPiece, rgbSlope) == 6 * sizeof(double),
                          "the transpose below reads the fields by position");
            typedef double Pair __attribute__((vector_size(2 * sizeof(double))));
            const TransferFunctionPiece *first = &table.piece(0);
            auto at = [first](std::int64_t j) { return reinterpret_cast<const char *>(first + j); };
            const char *p0 = at(k[0]), *p1 = at(k[1]), *p2 = at(k[2]), *p3 = at(k[3]);
            // Doubles d, d + 1 of the pieces at `low` and `high`.
            auto pairs = [](const char *low, const char *high, int d) __attribute__((always_inline)) {
                Pair l, h;
                std::memcpy(&l, low + d * sizeof(double), sizeof l);
                std::memcpy(&h, high + d * sizeof(double), sizeof h);
                return Lanes(__builtin_shufflevector(l, h, 0, 1, 2, 3));
            };
            // Doubles d, d + 1 of the four pieces as two vectors (written out: GCC -O2 kept a loop over d with the
            // columns in memory).
            auto columns = [&](int d, Lanes &column, Lanes &next) __attribute__((always_inline)) {
                const Lanes even = pairs(p0, p2, d), odd = pairs(p1, p3, d); // lanes 0 and 2, lanes 1 and 3
                column = __builtin_shufflevector(even, odd, 0, 4, 2, 6);
                next = __builtin_shufflevector(even, odd, 1, 5, 3, 7);
            };
            columns(0, origin, alpha0);
            columns(2, alphaSlope, rgb0[0]);
            columns(4, rgb0[1], rgb0[2]);
            columns(6, rgbSlope[0], rgbSlope[1]);
            auto ninth = [](const char *q) __attribute__((always_inline)) {
                double x;
                std::memcpy(&x, q + 8 * sizeof(double), sizeof x);
                return x;
            };
            rgbSlope[2] = Lanes{ninth(p0), ninth(p1), ninth(p2), ninth(p3)};
        }
    };
    // One piece's broadcast coefficients (`piece` its index, -1 before the first), with its scalar interval
    // [lower, upper) (boundaries k - 1 and k) for colors' test that a whole block lies in it; upper = -inf where no s
    // passes that test (no piece yet, and the last piece, whose count also takes NaN and +inf: those blocks count).
    struct PieceLanes : Coefficients {
        Lanes lower = broadcast(-std::numeric_limits<double>::infinity()),
              upper = broadcast(-std::numeric_limits<double>::infinity());
        std::int64_t piece = -1;
        bool recent = false; // the last block shared a piece (this one or another)
        [[gnu::always_inline]] void set(const TransferFunctionTable &table, std::int64_t k) {
            const TransferFunctionPiece &p = table.piece(int(k));
            origin = broadcast(p.sOrigin), alpha0 = broadcast(p.alpha0), alphaSlope = broadcast(p.alphaSlope);
            for (int c = 0; c < 3; ++c) rgb0[c] = broadcast(p.rgb0[c]), rgbSlope[c] = broadcast(p.rgbSlope[c]);
            const std::vector<double> &ends = table.boundaries();
            const double minusInf = -std::numeric_limits<double>::infinity();
            lower = broadcast(k > 0 ? ends[size_t(k) - 1] : minusInf);
            upper = broadcast(size_t(k) < ends.size() ? ends[size_t(k)] : minusInf);
            piece = k;
        }
    };

    // What every block of one call reads from the integrator, taken once per call.
    struct Context {
        const AccurateIntegrator &self;
        const TransferFunctionTable &table;
        const double *ends;
        size_t endCount;
        CountedEdges counted;
        explicit Context(const AccurateIntegrator &integrator)
            : self(integrator), table(integrator.table_), ends(integrator.table_.boundaries().data()),
              endCount(integrator.table_.boundaries().size()) {
            if (endCount > kCountedBoundaries) return;
            counted.groups = (endCount + kLanes - 1) / kLanes;
            for (size_t i = 0; i < counted.groups * kLanes; ++i)
                counted.edge[i] = broadcast(i < endCount ? ends[i] : -std::numeric_limits<double>::infinity());
        }
    };

    template <int kPairs, bool kCenter, int kTerms, int kExpTerms>
    [[gnu::always_inline]] static inline Lanes deficit(const GaussRule &rule, Lanes beta, Lanes g0, Lanes rho) {
        return fastTransmittanceDeficit<kPairs, kCenter, kTerms, kExpTerms, Lanes>(rule, beta, g0, rho);
    }

    // The block's segments as three vectors (fronts, backs, lengths). A whole block is twelve consecutive
    // doubles F0 B0 L0 F1 | B1 L1 F2 B2 | L2 F3 B3 L3: loaded in 128-bit pairs as {F0 B0 F2 B2}, {F1 B1 F3 B3},
    // {L0 F1 L2 F3}, {B1 L1 B3 L3} and combined by one unpack-low, one unpack-high and one blend.
    [[gnu::always_inline]] static inline void loadSegments(const RaySegment *seg, Lanes &sF, Lanes &sB, Lanes &len) {
        static_assert(sizeof(RaySegment) == 3 * sizeof(double), "segments are three packed doubles");
        typedef double Pair __attribute__((vector_size(2 * sizeof(double))));
        const char *m = reinterpret_cast<const char *>(seg);
        // Doubles first, first + 1, second, second + 1 of the block.
        auto pairs = [m](int first, int second) __attribute__((always_inline)) {
            Pair low, high;
            std::memcpy(&low, m + first * sizeof(double), sizeof low);
            std::memcpy(&high, m + second * sizeof(double), sizeof high);
            return Lanes(__builtin_shufflevector(low, high, 0, 1, 2, 3));
        };
        const Lanes even = pairs(0, 6), odd = pairs(3, 9), lowLengths = pairs(2, 8), highLengths = pairs(4, 10);
        sF = __builtin_shufflevector(even, odd, 0, 4, 2, 6);
        sB = __builtin_shufflevector(even, odd, 1, 5, 3, 7);
        len = __builtin_shufflevector(lowLengths, highLengths, 0, 5, 2, 7);
    }

    template <bool kAvx2>
    [[gnu::always_inline]] static inline void colors(const Context &ctx, PieceLanes &pieces, const RaySegment *seg,
                                                     size_t n, Block &out) {
        const AccurateIntegrator &self = ctx.self;
        RaySegment padded[kLanes];
        if (n < kLanes) { // a short block: the missing lanes repeat the last segment with length 0 (no lane)
            for (size_t j = 0; j < kLanes; ++j)
                padded[j] = j < n ? seg[j] : RaySegment{seg[n - 1].sFront, seg[n - 1].sBack, 0.0};
            seg = padded;
        }
        Lanes sF, sB, len;
        loadSegments(seg, sF, sB, len);
        // colorOf's own tests: a positive length, a varying scalar, the back in the front's piece.
        const LaneBits candidate = (len > 0) & (sF != sB);
        const TransferFunctionTable &table = ctx.table;
        LaneBits inPiece;
        bool shared; // the four lanes lie in one piece (their fronts do; the backs are in inPiece)
        std::int64_t k[kLanes];
        // First whether all eight scalars lie in the last broadcast piece (along a ray the usual case: 95% of Blunt
        // Fin's blocks): then every count below is that piece's index (b_(k-1) <= s < b_k gives #{i : b_i <= s} = k
        // for sorted boundaries), so inPiece is `candidate` and the pieces are shared, without the counts.
        // Tried only after a block that shared a piece: where pieces change from segment to segment (the benchmark's
        // thin workload) the failing test cost about 15 instructions per block.
        auto inLast = [&]() __attribute__((always_inline)) {
            return laneMask<kAvx2>(~((sF < pieces.lower) | (sB < pieces.lower)) & (sF < pieces.upper) &
                                   (sB < pieces.upper)) == kAllLanes;
        };
        if (pieces.recent && inLast()) {
            inPiece = candidate;
            shared = true;
            k[0] = pieces.piece;
        } else if (ctx.counted.groups > 0) {
            // pieceIndex's count, lane-wise: k = #{i : !(s < b_i)} = size + sum of the masks (s < b_i) (-1 or 0).
            // For sorted boundaries the back lies in the front's piece exactly when its count is the same
            // (colorOf's two tests; a NaN back counts differently or fails the boxes below).
            const Lanes *edge = ctx.counted.edge;
            LaneBits below = ((sF < edge[0]) + (sF < edge[1])) + ((sF < edge[2]) + (sF < edge[3]));
            LaneBits belowBack = ((sB < edge[0]) + (sB < edge[1])) + ((sB < edge[2]) + (sB < edge[3]));
            if (ctx.counted.groups > 1) { // 5 to 8 boundaries
                below += ((sF < edge[4]) + (sF < edge[5])) + ((sF < edge[6]) + (sF < edge[7]));
                belowBack += ((sB < edge[4]) + (sB < edge[5])) + ((sB < edge[6]) + (sB < edge[7]));
            }
            inPiece = candidate & (below == belowBack);
            const LaneBits kF = std::int64_t(ctx.endCount) + below;
            shared = laneMask<kAvx2>(kF == __builtin_shufflevector(kF, kF, 0, 0, 0, 0)) == kAllLanes;
            k[0] = kF[0];
            if (!shared)
                for (int j = 1; j < kLanes; ++j) k[j] = kF[j];
        } else {
            const double *ends = ctx.ends;
            const size_t endCount = ctx.endCount;
            LaneBits same;
            for (int j = 0; j < kLanes; ++j) {
                const int kj = table.pieceIndex(seg[j].sFront);
                k[j] = kj;
                same[j] = ((kj == 0 || ends[size_t(kj) - 1] <= seg[j].sBack) &&
                           (size_t(kj) == endCount || seg[j].sBack < ends[size_t(kj)]))
                              ? -1
                              : 0;
            }
            inPiece = candidate & same;
            shared = k[0] == k[1] && k[0] == k[2] && k[0] == k[3];
        }
        // The pieces' coefficients: when the four lanes share their piece (along a ray the common case), that
        // piece's broadcasts, kept from the previous block if it had the same one; else a gather per lane. Lanes
        // outside their piece compute on regardless (discarded).
        Coefficients gathered;
        const Coefficients *coefficients = &pieces;
        pieces.recent = shared;
        if (shared) {
            if (pieces.piece != k[0]) pieces.set(table, k[0]);
        } else {
            gathered.gather(table, k);
            coefficients = &gathered;
        }
        const Lanes origin = coefficients->origin, alpha0 = coefficients->alpha0, alphaSlope = coefficients->alphaSlope;
        const Lanes *rgb0 = coefficients->rgb0, *rgbSlope = coefficients->rgbSlope;
        // The fast path's arithmetic (singlePieceFast), lane-wise, in the same order: the opacities, depth
        // and A of a lane are singlePieceFast's bits (the depth excess and e^-D - 1 picked per lane as there).
        const Lanes dsF = sF - origin, dsB = sB - origin;
        const Lanes aFront = clampOpacity<kAvx2>(alpha0 + alphaSlope * dsF),
                    aBack = clampOpacity<kAvx2>(alpha0 + alphaSlope * dsB);
        const Lanes am = 0.5 * (aFront + aBack), h = 0.5 * (aBack - aFront), wm = 1 - am;
        const Lanes rho = h / wm, r = absLanes(rho);
        const Lanes g0 = self.extinction_.lanes(am);
        const LaneBits dense = r > kFastMaxRatio;
        // The 7-term excess only where a lane needs it (r > 1/32): a lane's value is the same either way.
        const Lanes excess = laneMask<kAvx2>(dense) != 0
                                 ? (dense ? meanExtinctionExcess(r) : meanExtinctionExcessShort(r))
                                 : meanExtinctionExcessShort(r);
        const Lanes meanG = g0 + excess;
        const Lanes beta = 0.5 * len * self.invUnitDistance_;
        const Lanes depth = 2 * beta * meanG;
        const LaneBits deep = depth > kFastMaxDepth;
        // The union of the boxes (each box's highest slope limit, that of its n = 5 rule).
        const Lanes slope = 2 * r;
        const Lanes limit = deep ? broadcast(kDeepSlope5) : (dense ? broadcast(kDenseSlope5) : broadcast(kFastSlope5));
        const LaneBits fits =
            inPiece & (r <= kDenseMaxRatio) & (depth <= kDeepMaxDepth) & (slope <= limit * meanG);
        const LaneBits contributes = depth > 0;
        const LaneBits lanes = fits & contributes; // never a padding lane: its length 0 fails `candidate`
        const unsigned shallowMask = laneMask<kAvx2>(lanes);
        // The thick box (D up to 2; its depth is positive): a second pass with its own rule, below. A thick lane has
        // D > kDeepMaxDepth, so it is never in `fits`: when all four lanes are shallow (the common case) there is
        // none, and its test is skipped.
        LaneBits thick{};
        unsigned thickMask = 0;
        if (shallowMask != kAllLanes) {
            thick = inPiece & (r <= kDenseMaxRatio) & (depth > kDeepMaxDepth) & (depth <= kThickMaxDepth) &
                    (slope <= kThickSlope6 * meanG);
            thickMask = laneMask<kAvx2>(thick);
        }
        out.inLanes = shallowMask | thickMask;
        // `nothing` is read only for lanes outside inLanes (so it stays 0 when all four are in lanes).
        out.nothing = 0;
        if (out.inLanes != kAllLanes) {
            const unsigned valid = (1u << n) - 1;
            out.nothing = (laneMask<kAvx2>(fits & ~contributes) | ~valid) & kAllLanes;
        }
        const GaussRule *const *rules = self.fastRules_.rules; // n = 3, 4, 5, 6
        auto channel = [&](int c, Lanes absorbed, Lanes weight) __attribute__((always_inline)) {
            const Lanes cFront = rgb0[c] + rgbSlope[c] * dsF, cBack = rgb0[c] + rgbSlope[c] * dsB;
            return cFront * absorbed + (cBack - cFront) * weight;
        };
        if (shallowMask != 0) shallowColors<kAvx2>(rules, lanes, dense, deep, slope, meanG, depth, beta, g0, rho,
                                                    channel, out);
        if (thickMask != 0) {
            // The thick box's configuration for its lanes alone (n = 6, 8-term node depths, octaved
            // exponentials), so the lanes of the other boxes keep the rule of their own block as before.
            const Lanes absorbed = -expm1NegativeUpToTwo(depth);
            const Lanes weight = 0.5 * deficit<3, false, 8, kExpUpToTwo>(*rules[3], beta, g0, rho) + absorbed;
            const Lanes tr = channel(0, absorbed, weight), tg = channel(1, absorbed, weight),
                        tb = channel(2, absorbed, weight);
            if (shallowMask == 0) {
                out.r = tr, out.g = tg, out.b = tb, out.a = absorbed;
            } else {
                out.r = thick ? tr : out.r, out.g = thick ? tg : out.g, out.b = thick ? tb : out.b;
                out.a = thick ? absorbed : out.a;
            }
        }
    }

    // The lanes of the shallow boxes (thin, dense, deep) with the block's configuration (see above), chosen from
    // those lanes: any deep lane; else any dense lane (then n = 5 if one has nu' > 1/2); else the highest thin
    // rule a lane needs.
    template <bool kAvx2, typename Channel>
    [[gnu::always_inline]] static inline void shallowColors(const GaussRule *const *rules, LaneBits lanes,
                                                            LaneBits dense, LaneBits deep, Lanes slope, Lanes meanG,
                                                            Lanes depth, Lanes beta, Lanes g0, Lanes rho,
                                                            Channel &channel, Block &out) {
        Lanes absorbed, sum;
        // The usual block first (90% of Blunt Fin's): no lane deep, dense or above the thin n = 3 slope limit, one
        // mask instead of the four of the chain below, which then picks n = 3 as well (for a lane of `lanes`
        // meanG >= 0, as its slope test passed, so nu' above the n = 4 limit 1 is above 1/8 too).
        if (laneMask<kAvx2>(lanes & (deep | dense | (slope > kFastSlope3 * meanG))) == 0) {
            absorbed = -expm1NegativeTaylor<12>(depth);
            sum = deficit<1, true, 5, 7>(*rules[0], beta, g0, rho);
        } else if (laneMask<kAvx2>(lanes & deep) != 0) { // the deep box's configuration, n = 5
            absorbed = deep ? -expm1NegativeUpToHalf(depth) : -expm1NegativeTaylor<12>(depth);
            sum = deficit<2, true, 8, 12>(*rules[2], beta, g0, rho);
        } else {
            absorbed = -expm1NegativeTaylor<12>(depth);
            if (laneMask<kAvx2>(lanes & dense) != 0) {
                sum = laneMask<kAvx2>(lanes & (slope > kDenseSlope4 * meanG)) != 0
                          ? deficit<2, true, 8, 7>(*rules[2], beta, g0, rho)
                          : deficit<2, false, 8, 7>(*rules[1], beta, g0, rho);
            } else if (laneMask<kAvx2>(lanes & (slope > kFastSlope4 * meanG)) != 0) {
                sum = deficit<2, true, 5, 7>(*rules[2], beta, g0, rho);
            } else if (laneMask<kAvx2>(lanes & (slope > kFastSlope3 * meanG)) != 0) {
                sum = deficit<2, false, 5, 7>(*rules[1], beta, g0, rho);
            } else {
                sum = deficit<1, true, 5, 7>(*rules[0], beta, g0, rho);
            }
        }
        const Lanes weight = 0.5 * sum + absorbed; // J - e^-D
        out.r = channel(0, absorbed, weight);
        out.g = channel(1, absorbed, weight);
        out.b = channel(2, absorbed, weight);
        out.a = absorbed;
    }

    // The block's four lanes of (r, g, b, a) turned into one {r, g, b, a} vector per segment (a 4x4 transpose:
    // unpack low and high pairs, then exchange 128-bit halves), for the vector composition of run.
    [[gnu::always_inline]] static inline void transpose(const Block &block, Lanes segment[kLanes]) {
        const Lanes rgEven = __builtin_shufflevector(block.r, block.g, 0, 4, 2, 6); // r0 g0 r2 g2
        const Lanes rgOdd = __builtin_shufflevector(block.r, block.g, 1, 5, 3, 7);  // r1 g1 r3 g3
        const Lanes baEven = __builtin_shufflevector(block.b, block.a, 0, 4, 2, 6); // b0 a0 b2 a2
        const Lanes baOdd = __builtin_shufflevector(block.b, block.a, 1, 5, 3, 7);  // b1 a1 b3 a3
        segment[0] = __builtin_shufflevector(rgEven, baEven, 0, 1, 4, 5);
        segment[1] = __builtin_shufflevector(rgOdd, baOdd, 0, 1, 4, 5);
        segment[2] = __builtin_shufflevector(rgEven, baEven, 2, 3, 6, 7);
        segment[3] = __builtin_shufflevector(rgOdd, baOdd, 2, 3, 6, 7);
    }

    // addSegment's composition, t = 1 - a and then c += t * c_seg for c = r, g, b, a, on the pixel held as one
    // vector {r, g, b, a}: t is computed in all four lanes at once from a broadcast of the opacity lane (so it is
    // 1 - a, the same subtraction, in every lane) and multiplies the segment's {r, g, b, a} lane by lane (the
    // same multiplication and addition per channel as addSegment's scalar code); lane 0 of t is the scalar for
    // the termination test.
    struct Pixel {
        Lanes rgba;
        [[gnu::always_inline]] Lanes transmittance() const {
            return broadcast(1.0) - __builtin_shufflevector(rgba, rgba, 3, 3, 3, 3);
        }
        [[gnu::always_inline]] void composite(Lanes t, Lanes segment) { rgba += t * segment; }
    };

    template <bool kAvx2>
    [[gnu::always_inline]] static inline size_t run(const AccurateIntegrator &self, const RaySegment *segments,
                                                    size_t count, Rgba &acc, double terminateBelow) {
        const Context ctx(self);
        PieceLanes pieces; // the shared piece of the last block that had one
        Pixel pixel{{acc.r, acc.g, acc.b, acc.a}}; // in registers across the blocks
        auto finish = [&](size_t composited) __attribute__((always_inline)) {
            acc = {pixel.rgba[0], pixel.rgba[1], pixel.rgba[2], pixel.rgba[3]};
            return composited;
        };
        // The four-lane composition below tests termination once per block, before its last segment: with the pixel
        // opacity a in [0, 1] and every segment's A in [0, 1] (1 - e^-D, D >= 0, in lanes and in segmentColor), a
        // composite a + t A with t = 1 - a >= 0 never lowers a (rounding is monotonic) and leaves it at most 1 (a +
        // fl(1 - a) <= 1 + 2^-53 rounds to 1), so t never grows and a stop before segment 1 or 2 shows at segment 3
        // too; a NaN opacity fails every test either way. That needs a in [0, 1] on entry: otherwise (a caller's own
        // acc) no block takes that path (~0u is no lane mask), and the lane loop tests before every segment.
        const unsigned fourLanes = acc.a >= 0 && acc.a <= 1 ? kAllLanes : ~0u;
        size_t done = 0;
        while (done < count) {
            const Lanes t0 = pixel.transmittance();
            if (t0[0] < terminateBelow) break; // before each segment, as the default loop
            const size_t n = std::min<size_t>(kLanes, count - done);
            Block block;
            colors<kAvx2>(ctx, pieces, segments + done, n, block);
            if (block.inLanes == fourLanes) {
                // The common case (about 99% of Blunt Fin's blocks): four lanes, composited straight from the
                // block's vectors (j = 0 was checked above, 1 and 2 by the test before 3, see fourLanes).
                Lanes segment[kLanes];
                transpose(block, segment);
                const Pixel before = pixel;
                pixel.composite(t0, segment[0]);
#pragma GCC unroll 2
                for (size_t j = 1; j < kLanes - 1; ++j) pixel.composite(pixel.transmittance(), segment[j]);
                const Lanes t3 = pixel.transmittance();
                if (t3[0] < terminateBelow) { // the ray stops inside this block: again with a test before each
                    pixel = before;
                    pixel.composite(t0, segment[0]);
                    for (size_t j = 1; j < kLanes - 1; ++j) {
                        const Lanes t = pixel.transmittance();
                        if (t[0] < terminateBelow) return finish(done + j);
                        pixel.composite(t, segment[j]);
                    }
                    return finish(done + kLanes - 1); // its test is t3's
                }
                pixel.composite(t3, segment[kLanes - 1]);
                done += kLanes;
                continue;
            }
            for (size_t j = 0; j < n; ++j) {
                const Lanes t = pixel.transmittance();
                if (j > 0 && t[0] < terminateBelow) return finish(done + j); // (j = 0 was checked before the block)
                const LaneKind kind = block.kind(j);
                if (kind == LaneKind::kLanes) {
                    pixel.composite(t, Lanes{block.r[j], block.g[j], block.b[j], block.a[j]});
                } else if (kind == LaneKind::kScalar) {
                    const RaySegment &s = segments[done + j];
                    Rgba seg;
                    if (self.segmentColor(s.sFront, s.sBack, s.length, seg))
                        pixel.composite(t, Lanes{seg.r, seg.g, seg.b, seg.a});
                } // kNothing: nothing to add, the pixel keeps its bits, as with addSegment
            }
            done += n;
        }
        return finish(done);
    }

    // The own (C, A) of every segment as run composites them (blockSegmentColors).
    template <bool kAvx2>
    [[gnu::always_inline]] static inline size_t colorList(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba *out, bool *contributes) {
        const Context ctx(self);
        PieceLanes pieces;
        size_t inLanes = 0;
        for (size_t base = 0; base < count; base += kLanes) {
            const size_t n = std::min<size_t>(kLanes, count - base);
            Block block;
            colors<kAvx2>(ctx, pieces, segments + base, n, block);
            for (size_t j = 0; j < n; ++j) {
                const RaySegment &s = segments[base + j];
                Rgba &o = out[base + j];
                o = {};
                const LaneKind kind = block.kind(j);
                if (kind == LaneKind::kLanes) {
                    o = {block.r[j], block.g[j], block.b[j], block.a[j]};
                    ++inLanes;
                }
                contributes[base + j] = kind == LaneKind::kLanes || (kind == LaneKind::kScalar &&
                                                                     self.segmentColor(s.sFront, s.sBack, s.length, o));
            }
        }
        return inLanes;
    }
    static size_t colorListBaseline(const AccurateIntegrator &self, const RaySegment *segments, size_t count,
                                    Rgba *out, bool *contributes) {
        return colorList<false>(self, segments, count, out, contributes);
    }
    __attribute__((target("avx2"))) static size_t colorListAvx2(const AccurateIntegrator &self,
                                                                const RaySegment *segments, size_t count, Rgba *out,
                                                                bool *contributes) {
        return colorList<true>(self, segments, count, out, contributes);
    }

    static size_t runBaseline(const AccurateIntegrator &self, const RaySegment *segments, size_t count, Rgba &acc,
                              double terminateBelow) {
        return run<false>(self, segments, count, acc, terminateBelow);
    }
    // AVX2 only ("fma" is not added: contraction would change the bits between the two versions).
    __attribute__((target("avx2"))) static size_t runAvx2(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba &acc, double terminateBelow) {
        return run<true>(self, segments, count, acc, terminateBelow);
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

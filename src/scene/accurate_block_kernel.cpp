// The accurate integrator's block path (addSegments, the renderer's call): the single-piece fast path of
// src/scene/accurate_integrator.cpp four segments at a time in SIMD lanes, one proven rule per block
// (docs/integrators.md, "Block path"; the argument why it keeps the bound is below, above BlockKernel).
// The arithmetic the lanes share with the scalar fast path is in accurate_integrator_detail.h.
#include "core/check.h"
#include "core/cpu_features.h"
#include "scene/accurate_integrator.h"
#include "scene/accurate_integrator_detail.h"
#include "scene/fast_extinction.h"

#include <algorithm>
#include <cstddef> // offsetof
#include <cstdint>
#include <cstring>
#include <emmintrin.h> // _mm_movemask_pd (SSE2, part of x86-64)
#include <limits>
#include <type_traits>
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
// operations in AVX2, in SSE2 halves (no FMA: the target adds "avx2" only) and in the AVX-512 kernel's eight
// lanes (two consecutive blocks per pass, each with its own block's configuration; contraction off), so the
// bits depend on the segment list alone (not on the segment alone: the block's rule depends on its neighbours).
namespace {
using namespace accurate_detail;
using Lanes = DoubleLanes; // four doubles: a block's lanes, and the pixel {r, g, b, a} of the composition
// Eight doubles: two consecutive blocks side by side (the AVX-512 kernel, "AVX-512: two blocks per pass" in
// docs/integrators.md). Every lane runs the IEEE operations its own block would run four-wide.
typedef double DoubleLanes8 __attribute__((vector_size(8 * sizeof(double))));
typedef std::int64_t Int64Lanes8 __attribute__((vector_size(8 * sizeof(double))));
template <int kWidth> struct LaneTypes;
template <> struct LaneTypes<4> {
    using Real = DoubleLanes;
    using Bits = Int64Lanes;
};
template <> struct LaneTypes<8> {
    using Real = DoubleLanes8;
    using Bits = Int64Lanes8;
};
template <int kWidth> using RealLanes = typename LaneTypes<kWidth>::Real;
template <int kWidth> using BitLanes = typename LaneTypes<kWidth>::Bits;
// The number of lanes of a vector type.
template <typename V> constexpr int widthOf = int(sizeof(V) / sizeof(double));

// The block: four segments (0-3, 4-7, ... of the list) share one configuration (the argument above). The
// AVX-512 kernel computes two blocks per pass; their configurations are still chosen block by block.
constexpr int kLanes = 4;
constexpr unsigned kAllLanes = (1u << kLanes) - 1;
template <int kWidth> constexpr unsigned kAllLanesOf = (1u << kWidth) - 1;
// TransferFunctionTable::pieceIndex counts up to this many boundaries; the block path counts lane-wise up to
// the same number, and calls pieceIndex per lane beyond.
constexpr size_t kCountedBoundaries = size_t(TransferFunctionTable::kCountedBoundaries);

// The instruction set a kernel instance is compiled for (the run and colorList functions below).
enum class Isa { kBaseline, kAvx2, kAvx512 };

template <int kWidth> [[gnu::always_inline]] inline RealLanes<kWidth> broadcast(double x) {
    if constexpr (kWidth == 4) return RealLanes<4>{x, x, x, x};
    else return RealLanes<8>{x, x, x, x, x, x, x, x};
}
template <typename V> [[gnu::always_inline]] inline V absLanes(V x) { // fabs: clear the sign bit
    using Bits = BitLanes<widthOf<V>>;
    return (V)((Bits)x & (Bits{} + INT64_MAX));
}
// Lane 0 in every lane.
template <typename V> [[gnu::always_inline]] inline V splatFirst(V x) {
    if constexpr (widthOf<V> == 4) return __builtin_shufflevector(x, x, 0, 0, 0, 0);
    else return __builtin_shufflevector(x, x, 0, 0, 0, 0, 0, 0, 0, 0);
}
// Lanes 4q to 4q + 3 (block q of a pass).
template <int kWidth> [[gnu::always_inline]] inline Lanes blockOf(RealLanes<kWidth> x, int q) {
    if constexpr (kWidth == 4) return x;
    else return q == 0 ? __builtin_shufflevector(x, x, 0, 1, 2, 3) : __builtin_shufflevector(x, x, 4, 5, 6, 7);
}
// Two blocks side by side.
[[gnu::always_inline]] inline DoubleLanes8 join(Lanes low, Lanes high) {
    return __builtin_shufflevector(low, high, 0, 1, 2, 3, 4, 5, 6, 7);
}

// Lane-wise comparisons (every bit of a lane set where true), with the C operators' meaning (false on NaN but for
// `!=`). Eight lanes in GCC: vcmppd (vpcmpeqq) into a mask register and vpmovm2q back to a vector, as inline asm:
// GCC types a comparison written in the kernel's templates (which have no target of their own) with the
// baseline's vector truth type, and in the AVX-512 functions, whose comparisons give mask registers, it then
// expands a comparison of eight doubles element by element (vcomisd, seta, neg, vpinsrq: about 40 instructions for
// one). Four lanes, and Clang (which types comparisons where it inlines): the operators.
enum class Compare { kLess = 1, kLessEqual = 2, kNotEqual = 4, kGreater = 14 }; // vcmppd's predicates _OS, _UQ
template <Compare kOp, typename V> [[gnu::always_inline]] inline BitLanes<widthOf<V>> compare(V a, V b) {
#if !defined(__clang__)
    if constexpr (widthOf<V> == 8) {
        unsigned char mask;
        BitLanes<8> bits;
        asm("vcmppd %3, %2, %1, %0" : "=k"(mask) : "v"(a), "v"(b), "i"(int(kOp)));
        asm("vpmovm2q %1, %0" : "=v"(bits) : "k"(mask));
        return bits;
    }
#endif
    if constexpr (kOp == Compare::kLess) return a < b;
    else if constexpr (kOp == Compare::kLessEqual) return a <= b;
    else if constexpr (kOp == Compare::kNotEqual) return a != b;
    else return a > b;
}
template <typename V> [[gnu::always_inline]] inline BitLanes<widthOf<V>> less(V a, V b) {
    return compare<Compare::kLess>(a, b);
}
template <typename V> [[gnu::always_inline]] inline BitLanes<widthOf<V>> lessEqual(V a, V b) {
    return compare<Compare::kLessEqual>(a, b);
}
template <typename V> [[gnu::always_inline]] inline BitLanes<widthOf<V>> greater(V a, V b) {
    return compare<Compare::kGreater>(a, b);
}
template <typename V> [[gnu::always_inline]] inline BitLanes<widthOf<V>> notEqual(V a, V b) {
    return compare<Compare::kNotEqual>(a, b);
}
// The same for 64-bit integer lanes (equality only).
template <typename Bits> [[gnu::always_inline]] inline Bits equal(Bits a, Bits b) {
#if !defined(__clang__)
    if constexpr (widthOf<Bits> == 8) {
        unsigned char mask;
        Bits bits;
        asm("vpcmpeqq %2, %1, %0" : "=k"(mask) : "v"(a), "v"(b));
        asm("vpmovm2q %1, %0" : "=v"(bits) : "k"(mask));
        return bits;
    }
#endif
    return a == b;
}

// TransferFunctionTable::opacity's clamp, lane-wise (NaN stays NaN as there). AVX2 and AVX-512: vmaxpd and
// vminpd, two instructions instead of GCC's two compares, a blend and an and-not for the selects (it does not
// turn them into min/max). Each returns its second source unless the first compares greater (less), unordered
// included: max(0, a) = 0 > a ? 0 : a keeps NaN and -0 as `a < 0 ? 0 : a` does, and min(top, m) = top < m ? top :
// m is `m > top ? top : m`; the two limits cannot both apply, so the order of the two clamps is immaterial. Inline
// asm for laneMask's reason (below); baseline and Clang take the selects.
template <Isa kIsa, typename V> [[gnu::always_inline]] inline V clampOpacity(V a) {
    constexpr int kWidth = widthOf<V>;
    const V zero = broadcast<kWidth>(0), top = broadcast<kWidth>(kMaxOpacity);
#if !defined(__clang__)
    if constexpr (kIsa == Isa::kAvx2 && kWidth == 4) {
        V low, clamped;
        asm("vmaxpd %2, %1, %0" : "=x"(low) : "x"(zero), "x"(a));
        asm("vminpd %2, %1, %0" : "=x"(clamped) : "x"(top), "x"(low));
        return clamped;
    } else if constexpr (kIsa == Isa::kAvx512) { // "v": any of the 32 EVEX registers (zmm for eight lanes)
        V low, clamped;
        asm("vmaxpd %2, %1, %0" : "=v"(low) : "v"(zero), "v"(a));
        asm("vminpd %2, %1, %0" : "=v"(clamped) : "v"(top), "v"(low));
        return clamped;
    }
#endif
    return a < zero ? zero : (a > top ? top : a);
}

// The lanes of a comparison (all bits set or clear) as bits 0 to width - 1 of an integer, lane j in bit j: the
// tests of a block (is any lane deep? are all four computed in lanes?) in one instruction instead of a
// lane-by-lane extraction. AVX2: vmovmskpd on the 256-bit register; AVX-512: vpmovq2m into a mask register
// (avx512dq; GCC then moves it out with kmovb). They are written as inline asm because the intrinsics carry their
// target ("avx", "avx512dq"), and an always-inline function of such a target cannot be inlined through the
// kernel's templates, which are compiled for every target (GCC: "target specific option mismatch"); each branch
// is only instantiated for its own run and colorList functions. Baseline: movmskpd (SSE2) on each 128-bit
// piece. Clang (the fuzzers' compiler) checks an asm operand against the enclosing function's own target, so it
// takes the SSE2 form everywhere: the same bits.
template <Isa kIsa, typename Bits> [[gnu::always_inline]] inline unsigned laneMask(Bits m) {
    constexpr int kWidth = widthOf<Bits>;
#if !defined(__clang__)
    if constexpr (kIsa == Isa::kAvx2 && kWidth == 4) {
        int bits;
        asm("vmovmskpd %1, %0" : "=r"(bits) : "x"(m));
        return unsigned(bits);
    } else if constexpr (kIsa == Isa::kAvx512 && kWidth == 8) {
        unsigned char bits;
        asm("vpmovq2m %1, %0" : "=k"(bits) : "v"(m));
        return bits;
    }
#endif
    unsigned bits = 0;
    for (int pair = 0; pair < kWidth / 2; ++pair) {
        __m128d half;
        std::memcpy(&half, reinterpret_cast<const char *>(&m) + pair * sizeof half, sizeof half);
        bits |= unsigned(_mm_movemask_pd(half)) << (2 * pair);
    }
    return bits;
}

// The transfer function's boundaries for the lane-wise piece count, taken once per addSegments call: each
// broadcast to every lane, padded with -inf to whole groups of four (x < -inf is false for every x, NaN and
// -inf included, so the padding counts nothing and the count is that of the boundaries alone).
constexpr size_t kEdgesPerGroup = 4;
template <int kWidth> struct CountedEdges {
    RealLanes<kWidth> edge[kCountedBoundaries];
    size_t groups = 0; // groups of four edges (1 or 2); 0: more than kCountedBoundaries, pieceIndex per lane
};
static_assert(kCountedBoundaries == 2 * kEdgesPerGroup, "the count takes one or two groups of four edges");

enum class LaneKind : unsigned char { kNothing, kLanes, kScalar };

// The configurations a block may take (the table above BlockKernel: rule, terms of the node depths, terms of
// the node exponentials), and kNone for a block with no lane of the shallow boxes.
enum class Config : unsigned char { kThin3, kThin4, kThin5, kDense4, kDense5, kDeep5, kNone };
// The properties of a block's lanes that the choice asks about, in the order it asks.
enum Property { kDeepLane, kDenseLane, kAboveDense4, kAboveThin4, kAboveThin3, kProperties };
// The choice (the table above BlockKernel), from `any(p)`: does some lane of the block computed in the shallow
// boxes have property p. Any deep lane; else any dense lane (then n = 5 if one has nu' > 1/2); else the highest
// thin rule a lane needs.
template <typename Any> [[gnu::always_inline]] inline Config chooseConfig(Any any) {
    if (any(kDeepLane)) return Config::kDeep5;
    if (any(kDenseLane)) return any(kAboveDense4) ? Config::kDense5 : Config::kDense4;
    if (any(kAboveThin4)) return Config::kThin5;
    if (any(kAboveThin3)) return Config::kThin4;
    return Config::kThin3;
}
} // namespace

struct AccurateIntegrator::BlockKernel {
    // The own (C, A) of up to kWidth segments (one or two blocks), and how composition takes each lane: bit j of
    // `inLanes` set, computed here; else bit j of `nothing` set, it adds nothing (a zero opacity, an underflowing
    // depth or a padding lane of a short block); else it goes through segmentColor.
    template <int kWidth> struct Block {
        RealLanes<kWidth> r, g, b, a; // lane j: segment j's own premultiplied colour and opacity
        unsigned inLanes = 0, nothing = 0;
        LaneKind kind(size_t j) const {
            return (inLanes >> j) & 1 ? LaneKind::kLanes : (nothing >> j) & 1 ? LaneKind::kNothing : LaneKind::kScalar;
        }
        // Block q (lanes 4q to 4q + 3) as four lanes.
        [[gnu::always_inline]] Block<kLanes> block(int q) const {
            Block<kLanes> out;
            out.r = blockOf<kWidth>(r, q), out.g = blockOf<kWidth>(g, q), out.b = blockOf<kWidth>(b, q);
            out.a = blockOf<kWidth>(a, q);
            out.inLanes = (inLanes >> (kLanes * q)) & kAllLanes;
            out.nothing = (nothing >> (kLanes * q)) & kAllLanes;
            return out;
        }
    };

    // A piece's coefficients in lanes: each lane's own (gather), or one piece's broadcast (PieceLanes).
    template <int kWidth> struct Coefficients {
        using V = RealLanes<kWidth>;
        V origin, alpha0, alphaSlope, rgb0[3], rgbSlope[3];
        // Each lane's own piece. Four lanes: the four 72-byte pieces transposed in registers, doubles 0-3 and 4-7
        // of each as a 4x4 block (two 128-bit loads per piece and four unpacks each, as loadSegments), the ninth
        // by scalar loads (GCC's element-wise gather of the nine vectors was about 80 instructions). Eight: two
        // such halves joined.
        [[gnu::always_inline]] void gather(const TransferFunctionTable &table, const std::int64_t k[kWidth]) {
            if constexpr (kWidth == 8) {
                Coefficients<kLanes> low, high;
                low.gather(table, k);
                high.gather(table, k + kLanes);
                origin = join(low.origin, high.origin), alpha0 = join(low.alpha0, high.alpha0);
                alphaSlope = join(low.alphaSlope, high.alphaSlope);
                for (int c = 0; c < 3; ++c)
                    rgb0[c] = join(low.rgb0[c], high.rgb0[c]), rgbSlope[c] = join(low.rgbSlope[c], high.rgbSlope[c]);
            } else {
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
                // Doubles d, d + 1 of the four pieces as two vectors (written out: GCC -O2 kept a loop over d with
                // the columns in memory).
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
        }
    };
    // One piece's broadcast coefficients (`piece` its index, -1 before the first), with its scalar interval
    // [lower, upper) (boundaries k - 1 and k) for colors' test that a whole block lies in it; upper = -inf where no s
    // passes that test (no piece yet, and the last piece, whose count also takes NaN and +inf: those blocks count).
    // Eight lanes (GCC): the coefficients of up to 16 pieces (the counted maps have at most 9) as two vectors per
    // field, piece i in lane i of `low` (i < 8) or i - 8 of `high`, built on the first pass of a call whose lanes lie
    // in different pieces. A lane's coefficient is then one two-source permute by its piece index (vpermt2pd),
    // instead of the two four-lane transposes and their joins (about 90 instructions per pass). GCC's
    // __builtin_shuffle takes a variable index; Clang's __builtin_shufflevector does not (it gathers).
    struct PermuteTable {
        static constexpr int kFields = int(sizeof(TransferFunctionPiece) / sizeof(double));
        static constexpr size_t kSlots = 16;
        DoubleLanes8 low[kFields], high[kFields];
        bool built = false;
        [[gnu::always_inline]] void build(const TransferFunctionTable &table) {
            double field[kFields][kSlots] = {};
            for (int i = 0; i < table.pieceCount() && size_t(i) < kSlots; ++i) {
                double piece[kFields];
                std::memcpy(piece, &table.piece(i), sizeof piece);
                for (int f = 0; f < kFields; ++f) field[f][i] = piece[f];
            }
            for (int f = 0; f < kFields; ++f) {
                std::memcpy(&low[f], field[f], sizeof low[f]);
                std::memcpy(&high[f], field[f] + kSlots / 2, sizeof high[f]);
            }
            built = true;
        }
        [[gnu::always_inline]] void permute(const Int64Lanes8 &k, Coefficients<8> &out) const {
#if !defined(__clang__)
            DoubleLanes8 fields[kFields];
            for (int f = 0; f < kFields; ++f) fields[f] = __builtin_shuffle(low[f], high[f], k);
            static_assert(kFields == 9, "the nine fields, in order");
            out.origin = fields[0], out.alpha0 = fields[1], out.alphaSlope = fields[2];
            for (int c = 0; c < 3; ++c) out.rgb0[c] = fields[3 + c], out.rgbSlope[c] = fields[6 + c];
#else
            (void)k, (void)out;
#endif
        }
    };
    struct NoPermuteTable {};
#if !defined(__clang__)
    static constexpr bool kPermuteGather = true;
#else
    static constexpr bool kPermuteGather = false;
#endif
    template <int kWidth> using GatherTable = std::conditional_t<kWidth == 8 && kPermuteGather, PermuteTable, NoPermuteTable>;

    template <int kWidth> struct PieceLanes : Coefficients<kWidth> {
        GatherTable<kWidth> permuteTable; // eight lanes: the pieces' coefficients for permutes (above)
        RealLanes<kWidth> lower = broadcast<kWidth>(-std::numeric_limits<double>::infinity()),
                          upper = broadcast<kWidth>(-std::numeric_limits<double>::infinity());
        std::int64_t piece = -1;
        bool recent = false; // the last block shared a piece (this one or another)
        [[gnu::always_inline]] void set(const TransferFunctionTable &table, std::int64_t k) {
            const TransferFunctionPiece &p = table.piece(int(k));
            this->origin = broadcast<kWidth>(p.sOrigin), this->alpha0 = broadcast<kWidth>(p.alpha0);
            this->alphaSlope = broadcast<kWidth>(p.alphaSlope);
            for (int c = 0; c < 3; ++c)
                this->rgb0[c] = broadcast<kWidth>(p.rgb0[c]), this->rgbSlope[c] = broadcast<kWidth>(p.rgbSlope[c]);
            const std::vector<double> &ends = table.boundaries();
            const double minusInf = -std::numeric_limits<double>::infinity();
            lower = broadcast<kWidth>(k > 0 ? ends[size_t(k) - 1] : minusInf);
            upper = broadcast<kWidth>(size_t(k) < ends.size() ? ends[size_t(k)] : minusInf);
            piece = k;
        }
    };

    // What every pass of one call reads from the integrator, taken once per call.
    template <int kWidth> struct Context {
        const AccurateIntegrator &self;
        const TransferFunctionTable &table;
        const double *ends;
        size_t endCount;
        CountedEdges<kWidth> counted;
        explicit Context(const AccurateIntegrator &integrator)
            : self(integrator), table(integrator.table_), ends(integrator.table_.boundaries().data()),
              endCount(integrator.table_.boundaries().size()) {
            if (endCount > kCountedBoundaries) return;
            counted.groups = (endCount + kEdgesPerGroup - 1) / kEdgesPerGroup;
            for (size_t i = 0; i < counted.groups * kEdgesPerGroup; ++i)
                counted.edge[i] =
                    broadcast<kWidth>(i < endCount ? ends[i] : -std::numeric_limits<double>::infinity());
        }
    };

    template <int kPairs, bool kCenter, int kTerms, int kExpTerms, typename V>
    [[gnu::always_inline]] static inline V deficit(const GaussRule &rule, V beta, V g0, V rho) {
        return fastTransmittanceDeficit<kPairs, kCenter, kTerms, kExpTerms, V>(rule, beta, g0, rho);
    }

    // The segments of a pass as three vectors (fronts, backs, lengths). Four lanes: a whole block is twelve
    // consecutive doubles F0 B0 L0 F1 | B1 L1 F2 B2 | L2 F3 B3 L3, loaded in 128-bit pairs as {F0 B0 F2 B2},
    // {F1 B1 F3 B3}, {L0 F1 L2 F3}, {B1 L1 B3 L3} and combined by one unpack-low, one unpack-high and one blend.
    // Eight lanes: the 24 doubles in three 512-bit loads, each vector picked from them by two two-source
    // permutes (vpermt2pd).
    template <int kWidth>
    [[gnu::always_inline]] static inline void loadSegments(const RaySegment *seg, RealLanes<kWidth> &sF,
                                                           RealLanes<kWidth> &sB, RealLanes<kWidth> &len) {
        static_assert(sizeof(RaySegment) == 3 * sizeof(double), "segments are three packed doubles");
        const char *m = reinterpret_cast<const char *>(seg);
        if constexpr (kWidth == 8) {
            DoubleLanes8 d0, d1, d2; // doubles 0-7, 8-15, 16-23
            std::memcpy(&d0, m, sizeof d0);
            std::memcpy(&d1, m + sizeof d0, sizeof d1);
            std::memcpy(&d2, m + 2 * sizeof d0, sizeof d2);
            // Double 3j + field of lane j: lanes 0-5 from d0 and d1, then lanes 6 and 7 from d2.
            const DoubleLanes8 f01 = __builtin_shufflevector(d0, d1, 0, 3, 6, 9, 12, 15, 0, 0),
                               b01 = __builtin_shufflevector(d0, d1, 1, 4, 7, 10, 13, 0, 0, 0),
                               l01 = __builtin_shufflevector(d0, d1, 2, 5, 8, 11, 14, 0, 0, 0);
            sF = __builtin_shufflevector(f01, d2, 0, 1, 2, 3, 4, 5, 10, 13);
            sB = __builtin_shufflevector(b01, d2, 0, 1, 2, 3, 4, 8, 11, 14);
            len = __builtin_shufflevector(l01, d2, 0, 1, 2, 3, 4, 9, 12, 15);
        } else {
            typedef double Pair __attribute__((vector_size(2 * sizeof(double))));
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
    }

    // ExtinctionTable::lanes, four lanes at a time (its gather of g(a_k) is per lane either way).
    template <typename V> [[gnu::always_inline]] static inline V extinction(const ExtinctionTable &table, V am) {
        if constexpr (widthOf<V> == 4) return table.lanes(am);
        else return join(table.lanes(blockOf<8>(am, 0)), table.lanes(blockOf<8>(am, 1)));
    }

    // The (C, A) of the n <= kWidth segments at `seg`: one block (four lanes) or two consecutive blocks (eight),
    // each lane with the operations of its own block, whose configuration is chosen from that block's lanes.
    template <Isa kIsa, int kWidth>
    [[gnu::always_inline]] static inline void colors(const Context<kWidth> &ctx, PieceLanes<kWidth> &pieces,
                                                     const RaySegment *seg, size_t n, Block<kWidth> &out) {
        using V = RealLanes<kWidth>;
        using Bits = BitLanes<kWidth>;
        constexpr unsigned kAll = kAllLanesOf<kWidth>;
        const AccurateIntegrator &self = ctx.self;
        RaySegment padded[kWidth];
        if (n < size_t(kWidth)) { // a short pass: the missing lanes repeat the last segment with length 0 (no lane)
            for (size_t j = 0; j < size_t(kWidth); ++j)
                padded[j] = j < n ? seg[j] : RaySegment{seg[n - 1].sFront, seg[n - 1].sBack, 0.0};
            seg = padded;
        }
        V sF, sB, len;
        loadSegments<kWidth>(seg, sF, sB, len);
        // colorOf's own tests: a positive length, a varying scalar, the back in the front's piece.
        const Bits candidate = greater(len, V{}) & notEqual(sF, sB);
        const TransferFunctionTable &table = ctx.table;
        Bits inPiece;
        bool shared; // all lanes lie in one piece (their fronts do; the backs are in inPiece)
        std::int64_t k[kWidth];
        Coefficients<kWidth> gathered; // each lane's own piece's coefficients, where the lanes do not share one
        bool permuted = false;         // `gathered` is set (eight lanes: PermuteTable)
        // First whether all the scalars lie in the last broadcast piece (along a ray the usual case: 95% of Blunt
        // Fin's blocks): then every count below is that piece's index (b_(k-1) <= s < b_k gives #{i : b_i <= s} = k
        // for sorted boundaries), so inPiece is `candidate` and the pieces are shared, without the counts.
        // Tried only after a pass that shared a piece: where pieces change from segment to segment (the benchmark's
        // thin workload) the failing test cost about 15 instructions per block.
        auto inLast = [&]() __attribute__((always_inline)) {
            return laneMask<kIsa>(~(less(sF, pieces.lower) | less(sB, pieces.lower)) & less(sF, pieces.upper) &
                                  less(sB, pieces.upper)) == kAll;
        };
        if (pieces.recent && inLast()) {
            inPiece = candidate;
            shared = true;
            k[0] = pieces.piece;
        } else if (ctx.counted.groups > 0) {
            // pieceIndex's count, lane-wise: k = #{i : !(s < b_i)} = size + sum of the masks (s < b_i) (-1 or 0).
            // For sorted boundaries the back lies in the front's piece exactly when its count is the same
            // (colorOf's two tests; a NaN back counts differently or fails the boxes below).
            const V *edge = ctx.counted.edge;
            Bits below = (less(sF, edge[0]) + less(sF, edge[1])) + (less(sF, edge[2]) + less(sF, edge[3]));
            Bits belowBack = (less(sB, edge[0]) + less(sB, edge[1])) + (less(sB, edge[2]) + less(sB, edge[3]));
            if (ctx.counted.groups > 1) { // 5 to 8 boundaries
                below += (less(sF, edge[4]) + less(sF, edge[5])) + (less(sF, edge[6]) + less(sF, edge[7]));
                belowBack += (less(sB, edge[4]) + less(sB, edge[5])) + (less(sB, edge[6]) + less(sB, edge[7]));
            }
            inPiece = candidate & equal(below, belowBack);
            const Bits kF = std::int64_t(ctx.endCount) + below;
            shared = laneMask<kIsa>(equal(kF, splatFirst(kF))) == kAll;
            k[0] = kF[0];
            if (!shared) {
                if constexpr (kWidth == 8 && kPermuteGather) {
                    if (!pieces.permuteTable.built) pieces.permuteTable.build(table);
                    pieces.permuteTable.permute(kF, gathered);
                    permuted = true;
                } else {
                    for (int j = 1; j < kWidth; ++j) k[j] = kF[j];
                }
            }
        } else {
            const double *ends = ctx.ends;
            const size_t endCount = ctx.endCount;
            Bits same;
            for (int j = 0; j < kWidth; ++j) {
                const int kj = table.pieceIndex(seg[j].sFront);
                k[j] = kj;
                same[j] = ((kj == 0 || ends[size_t(kj) - 1] <= seg[j].sBack) &&
                           (size_t(kj) == endCount || seg[j].sBack < ends[size_t(kj)]))
                              ? -1
                              : 0;
            }
            inPiece = candidate & same;
            shared = true;
            for (int j = 1; j < kWidth; ++j) shared = shared && k[j] == k[0];
        }
        // The pieces' coefficients: when all lanes share their piece (along a ray the common case), that piece's
        // broadcasts, kept from the previous pass if it had the same one; else a gather per lane. Lanes outside
        // their piece compute on regardless (discarded). Either way a lane reads its own piece's coefficients.
        const Coefficients<kWidth> *coefficients = &pieces;
        pieces.recent = shared;
        if (shared) {
            if (pieces.piece != k[0]) pieces.set(table, k[0]);
        } else {
            if (!permuted) gathered.gather(table, k);
            coefficients = &gathered;
        }
        const V origin = coefficients->origin, alpha0 = coefficients->alpha0, alphaSlope = coefficients->alphaSlope;
        const V *rgb0 = coefficients->rgb0, *rgbSlope = coefficients->rgbSlope;
        // The fast path's arithmetic (singlePieceFast), lane-wise, in the same order: the opacities, depth
        // and A of a lane are singlePieceFast's bits (the depth excess and e^-D - 1 picked per lane as there).
        const V dsF = sF - origin, dsB = sB - origin;
        const V aFront = clampOpacity<kIsa>(alpha0 + alphaSlope * dsF), aBack = clampOpacity<kIsa>(alpha0 + alphaSlope * dsB);
        const V am = 0.5 * (aFront + aBack), h = 0.5 * (aBack - aFront), wm = 1 - am;
        const V rho = h / wm, r = absLanes(rho);
        const V g0 = extinction(self.extinction_, am);
        const Bits dense = greater(r, broadcast<kWidth>(kFastMaxRatio));
        // The 7-term excess only where a lane needs it (r > 1/32): a lane's value is the same either way.
        const V excess = laneMask<kIsa>(dense) != 0 ? (dense ? meanExtinctionExcess(r) : meanExtinctionExcessShort(r))
                                                    : meanExtinctionExcessShort(r);
        const V meanG = g0 + excess;
        const V beta = 0.5 * len * self.invUnitDistance_;
        const V depth = 2 * beta * meanG;
        const Bits deep = greater(depth, broadcast<kWidth>(kFastMaxDepth));
        // The union of the boxes (each box's highest slope limit, that of its n = 5 rule).
        const V slope = 2 * r;
        const V limit = deep ? broadcast<kWidth>(kDeepSlope5)
                             : (dense ? broadcast<kWidth>(kDenseSlope5) : broadcast<kWidth>(kFastSlope5));
        const Bits fits = inPiece & lessEqual(r, broadcast<kWidth>(kDenseMaxRatio)) &
                          lessEqual(depth, broadcast<kWidth>(kDeepMaxDepth)) & lessEqual(slope, limit * meanG);
        const Bits contributes = greater(depth, V{});
        const Bits lanes = fits & contributes; // never a padding lane: its length 0 fails `candidate`
        const unsigned shallowMask = laneMask<kIsa>(lanes);
        // The thick box (D up to 2; its depth is positive): a second pass with its own rule, below. A thick lane has
        // D > kDeepMaxDepth, so it is never in `fits`: when all lanes are shallow (the common case) there is none,
        // and its test is skipped.
        Bits thick{};
        unsigned thickMask = 0;
        if (shallowMask != kAll) {
            thick = inPiece & lessEqual(r, broadcast<kWidth>(kDenseMaxRatio)) &
                    greater(depth, broadcast<kWidth>(kDeepMaxDepth)) & lessEqual(depth, broadcast<kWidth>(kThickMaxDepth)) &
                    lessEqual(slope, kThickSlope6 * meanG);
            thickMask = laneMask<kIsa>(thick);
        }
        out.inLanes = shallowMask | thickMask;
        // `nothing` is read only for lanes outside inLanes (so it stays 0 when all lanes are in lanes).
        out.nothing = 0;
        if (out.inLanes != kAll) {
            const unsigned valid = (1u << n) - 1;
            out.nothing = (laneMask<kIsa>(fits & ~contributes) | ~valid) & kAll;
        }
        if (out.inLanes == 0) { // no lane is read; defined values for the copies of Block::block
            out.r = out.g = out.b = out.a = V{};
            return;
        }
        const GaussRule *const *rules = self.fastRules_.rules; // n = 3, 4, 5, 6
        auto channel = [&](int c, V absorbed, V weight) __attribute__((always_inline)) {
            const V cFront = rgb0[c] + rgbSlope[c] * dsF, cBack = rgb0[c] + rgbSlope[c] * dsB;
            return cFront * absorbed + (cBack - cFront) * weight;
        };
        // The thick box's configuration for its lanes alone (n = 6, 8-term node depths, octaved exponentials), so
        // the lanes of the other boxes keep the rule of their own block as before.
        auto thickColors = [&](V &tr, V &tg, V &tb, V &ta) __attribute__((always_inline)) {
            ta = -expm1NegativeUpToTwo(depth);
            const V weight = 0.5 * deficit<3, false, 8, kExpUpToTwo>(*rules[3], beta, g0, rho) + ta;
            tr = channel(0, ta, weight), tg = channel(1, ta, weight), tb = channel(2, ta, weight);
        };
        if (shallowMask == 0) { // then thickMask != 0 (inLanes is not empty)
            thickColors(out.r, out.g, out.b, out.a);
            return;
        }
        shallowColors<kIsa>(rules, lanes, shallowMask, dense, deep, slope, meanG, depth, beta, g0, rho, channel, out);
        if (thickMask != 0) {
            V tr, tg, tb, ta;
            thickColors(tr, tg, tb, ta);
            out.r = thick ? tr : out.r, out.g = thick ? tg : out.g, out.b = thick ? tb : out.b;
            out.a = thick ? ta : out.a;
        }
    }

    // The lanes of the shallow boxes (thin, dense, deep), each with its block's configuration (chooseConfig,
    // from the block's lanes in those boxes). Eight lanes: when the two blocks take the same configuration (or
    // one has no such lane) the eight lanes run it together; otherwise each configuration runs on all eight and
    // each block keeps its own (a lane's value depends only on its own inputs and the configuration).
    template <Isa kIsa, typename V, typename Bits, typename Channel>
    [[gnu::always_inline]] static inline void shallowColors(const GaussRule *const *rules, Bits lanes,
                                                            unsigned shallowMask, Bits dense, Bits deep, V slope,
                                                            V meanG, V depth, V beta, V g0, V rho, Channel &channel,
                                                            Block<widthOf<V>> &out) {
        constexpr int kWidth = widthOf<V>;
        auto property = [&](int p) __attribute__((always_inline)) {
            switch (p) {
            case kDeepLane: return lanes & deep;
            case kDenseLane: return lanes & dense;
            case kAboveDense4: return lanes & greater(slope, kDenseSlope4 * meanG);
            case kAboveThin4: return lanes & greater(slope, kFastSlope4 * meanG);
            default: return lanes & greater(slope, kFastSlope3 * meanG);
            }
        };
        auto sumFor = [&](Config c) __attribute__((always_inline)) {
            switch (c) {
            case Config::kDeep5: return deficit<2, true, 8, 12>(*rules[2], beta, g0, rho);
            case Config::kDense5: return deficit<2, true, 8, 7>(*rules[2], beta, g0, rho);
            case Config::kDense4: return deficit<2, false, 8, 7>(*rules[1], beta, g0, rho);
            case Config::kThin5: return deficit<2, true, 5, 7>(*rules[2], beta, g0, rho);
            case Config::kThin4: return deficit<2, false, 5, 7>(*rules[1], beta, g0, rho);
            default: return deficit<1, true, 5, 7>(*rules[0], beta, g0, rho);
            }
        };
        // The deep box's configuration takes its deep lanes' own e^-D - 1 from the halved series; every other
        // lane (and every lane of the other configurations) from the 12-term series.
        auto absorbedFor = [&](bool deepConfig) __attribute__((always_inline)) {
            return deepConfig ? (deep ? -expm1NegativeUpToHalf(depth) : -expm1NegativeTaylor<12>(depth))
                              : -expm1NegativeTaylor<12>(depth);
        };
        V absorbed, sum;
        // The usual case first (90% of Blunt Fin's blocks): no lane deep, dense or above the thin n = 3 slope limit,
        // one mask instead of the chain of chooseConfig, which then picks n = 3 as well (for a lane of `lanes` meanG
        // >= 0, as its slope test passed, so nu' above the n = 4 limit 1 is above 1/8 too).
        if (laneMask<kIsa>(lanes & (deep | dense | greater(slope, kFastSlope3 * meanG))) == 0) {
            absorbed = absorbedFor(false);
            sum = sumFor(Config::kThin3);
        } else if constexpr (kWidth == 4) {
            const Config config = chooseConfig([&](int p) { return laneMask<kIsa>(property(p)) != 0; });
            absorbed = absorbedFor(config == Config::kDeep5);
            sum = sumFor(config);
        } else {
            unsigned masks[kProperties];
            for (int p = 0; p < kProperties; ++p) masks[p] = laneMask<kIsa>(property(p));
            Config config[2];
            for (int q = 0; q < 2; ++q)
                config[q] = (shallowMask >> (kLanes * q)) & kAllLanes
                                ? chooseConfig([&](int p) { return ((masks[p] >> (kLanes * q)) & kAllLanes) != 0; })
                                : Config::kNone;
            if (config[0] == Config::kNone) config[0] = config[1];
            if (config[1] == Config::kNone) config[1] = config[0];
            absorbed = absorbedFor(config[0] == Config::kDeep5 || config[1] == Config::kDeep5);
            sum = sumFor(config[0]);
            if (config[1] != config[0]) {
                const Bits secondBlock = {0, 0, 0, 0, -1, -1, -1, -1};
                sum = secondBlock ? sumFor(config[1]) : sum;
            }
        }
        const V weight = 0.5 * sum + absorbed; // J - e^-D
        out.r = channel(0, absorbed, weight);
        out.g = channel(1, absorbed, weight);
        out.b = channel(2, absorbed, weight);
        out.a = absorbed;
    }

    // The block's four lanes of (r, g, b, a) turned into one {r, g, b, a} vector per segment (a 4x4 transpose:
    // unpack low and high pairs, then exchange 128-bit halves), for the vector composition of run.
    [[gnu::always_inline]] static inline void transpose(const Block<kLanes> &block, Lanes segment[kLanes]) {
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
            return broadcast<kLanes>(1.0) - __builtin_shufflevector(rgba, rgba, 3, 3, 3, 3);
        }
        [[gnu::always_inline]] void composite(Lanes t, Lanes segment) { rgba += t * segment; }
    };

    // addSegments: passes of kWidth segments (one block, or two consecutive blocks), composited block by block.
    template <Isa kIsa, int kWidth>
    [[gnu::always_inline]] static inline size_t run(const AccurateIntegrator &self, const RaySegment *segments,
                                                    size_t count, Rgba &acc, double terminateBelow) {
        const Context<kWidth> ctx(self);
        PieceLanes<kWidth> pieces; // the shared piece of the last pass that had one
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
            Lanes t0 = pixel.transmittance();
            if (t0[0] < terminateBelow) break; // before each segment, as the default loop
            Block<kWidth> pass;
            colors<kIsa, kWidth>(ctx, pieces, segments + done, std::min<size_t>(kWidth, count - done), pass);
#pragma GCC unroll 2
            for (int q = 0; q < kWidth / kLanes; ++q) {
                if (q > 0) { // the second block of a pass: the test before its first segment, as before every block
                    if (done == count) break;
                    t0 = pixel.transmittance();
                    if (t0[0] < terminateBelow) return finish(done);
                }
                const size_t n = std::min<size_t>(kLanes, count - done);
                const Block<kLanes> block = pass.block(q);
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
        }
        return finish(done);
    }

    // The own (C, A) of every segment as run composites them (blockSegmentColors).
    template <Isa kIsa, int kWidth>
    [[gnu::always_inline]] static inline size_t colorList(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba *out, bool *contributes) {
        const Context<kWidth> ctx(self);
        PieceLanes<kWidth> pieces;
        size_t inLanes = 0;
        for (size_t base = 0; base < count; base += kWidth) {
            const size_t n = std::min<size_t>(kWidth, count - base);
            Block<kWidth> pass;
            colors<kIsa, kWidth>(ctx, pieces, segments + base, n, pass);
            for (size_t j = 0; j < n; ++j) {
                const RaySegment &s = segments[base + j];
                Rgba &o = out[base + j];
                o = {};
                const LaneKind kind = pass.kind(j);
                if (kind == LaneKind::kLanes) {
                    o = {pass.r[j], pass.g[j], pass.b[j], pass.a[j]};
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
        return colorList<Isa::kBaseline, kLanes>(self, segments, count, out, contributes);
    }
    __attribute__((target("avx2"))) static size_t colorListAvx2(const AccurateIntegrator &self,
                                                                const RaySegment *segments, size_t count, Rgba *out,
                                                                bool *contributes) {
        return colorList<Isa::kAvx2, kLanes>(self, segments, count, out, contributes);
    }
    // AVX-512 (F for the 512-bit operations, DQ for vpmovq2m, VL for the four-lane composition in EVEX registers).
    // The target enables the EVEX FMA instructions, which a * b + c must not be fused into (other bits than the
    // other two targets' separate operations): the scene library is compiled with -ffp-contract=off
    // (src/scene/CMakeLists.txt).
    __attribute__((target("avx512f,avx512dq,avx512vl"))) static size_t
    colorListAvx512(const AccurateIntegrator &self, const RaySegment *segments, size_t count, Rgba *out,
                    bool *contributes) {
        return colorList<Isa::kAvx512, 2 * kLanes>(self, segments, count, out, contributes);
    }

    static size_t runBaseline(const AccurateIntegrator &self, const RaySegment *segments, size_t count, Rgba &acc,
                              double terminateBelow) {
        return run<Isa::kBaseline, kLanes>(self, segments, count, acc, terminateBelow);
    }
    // AVX2 only ("fma" is not added: contraction would change the bits between the two versions).
    __attribute__((target("avx2"))) static size_t runAvx2(const AccurateIntegrator &self, const RaySegment *segments,
                                                          size_t count, Rgba &acc, double terminateBelow) {
        return run<Isa::kAvx2, kLanes>(self, segments, count, acc, terminateBelow);
    }
    __attribute__((target("avx512f,avx512dq,avx512vl"))) static size_t
    runAvx512(const AccurateIntegrator &self, const RaySegment *segments, size_t count, Rgba &acc,
              double terminateBelow) {
        return run<Isa::kAvx512, 2 * kLanes>(self, segments, count, acc, terminateBelow);
    }
    // The run function of `isa` (which the CPU must have).
    static size_t runOn(BlockIsa isa, const AccurateIntegrator &self, const RaySegment *segments, size_t count,
                        Rgba &acc, double terminateBelow) {
        switch (isa) {
        case BlockIsa::kAvx512: return runAvx512(self, segments, count, acc, terminateBelow);
        case BlockIsa::kAvx2: return runAvx2(self, segments, count, acc, terminateBelow);
        default: return runBaseline(self, segments, count, acc, terminateBelow);
        }
    }
};

bool AccurateIntegrator::avx2Available() { return cpuHasAvx2(); }

AccurateIntegrator::BlockIsa AccurateIntegrator::bestBlockIsa() {
    return avx512Available() ? BlockIsa::kAvx512 : avx2Available() ? BlockIsa::kAvx2 : BlockIsa::kBaseline;
}

bool AccurateIntegrator::avx512Available() { return cpuHasAvx512(); }

namespace {
bool isaAvailable(AccurateIntegrator::BlockIsa isa) {
    switch (isa) {
    case AccurateIntegrator::BlockIsa::kBaseline: return true;
    case AccurateIntegrator::BlockIsa::kAvx2: return AccurateIntegrator::avx2Available();
    case AccurateIntegrator::BlockIsa::kAvx512: return AccurateIntegrator::avx512Available();
    }
    return false;
}
} // namespace

size_t AccurateIntegrator::addSegmentsWith(BlockIsa isa, const RaySegment *segments, size_t count, Rgba &acc,
                                           double terminateBelow) const {
    TETSCAN_CHECK(isaAvailable(isa));
    return BlockKernel::runOn(isa, *this, segments, count, acc, terminateBelow);
}

size_t AccurateIntegrator::blockSegmentColors(BlockIsa isa, const RaySegment *segments, size_t count, Rgba *out,
                                              bool *contributes) const {
    TETSCAN_CHECK(isaAvailable(isa));
    switch (isa) {
    case BlockIsa::kAvx512: return BlockKernel::colorListAvx512(*this, segments, count, out, contributes);
    case BlockIsa::kAvx2: return BlockKernel::colorListAvx2(*this, segments, count, out, contributes);
    default: return BlockKernel::colorListBaseline(*this, segments, count, out, contributes);
    }
}

size_t AccurateIntegrator::addSegments(const RaySegment *segments, size_t count, Rgba &acc,
                                       double terminateBelow) const {
    return BlockKernel::runOn(blockIsa_, *this, segments, count, acc, terminateBelow);
}

} // namespace tetscan

// The accurate integrator's block path (addSegments, the renderer's call): the single-piece fast path of
// src/scene/accurate_integrator.cpp four segments at a time in SIMD lanes, one proven rule per block
// (docs/integrators.md, "Block path"; the argument why it keeps the bound is below, above BlockKernel).
// The arithmetic the lanes share with the scalar fast path is in accurate_integrator_detail.h.
#include "core/check.h"
#include "scene/accurate_integrator.h"
#include "scene/accurate_integrator_detail.h"
#include "scene/fast_extinction.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

// The block path's helpers that take or return 4-double vectors (Lanes, below; also the lane templates of
// accurate_integrator_detail.h and fast_extinction.h) are all inlined into the run and colorList functions
// (always_inline), so no such vector crosses a call and GCC's psABI note (32-byte vectors are passed
// differently with and without AVX) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace tetscan {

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
using namespace accurate_detail;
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
        return fastTransmittanceDeficit<kPairs, kCenter, kTerms, kExpTerms, Lanes>(rule, beta, g0, rho);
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

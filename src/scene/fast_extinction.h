// Libm-free evaluation of the two functions the accurate integrator spends its time in, at (almost) full
// double precision: the extinction g(a) = -ln(1 - a) of an opacity, and e^-y - 1 for a small depth y.
// Each comes with a stated truncation bound (derivation in docs/integrators.md, "Fast path"); both are
// pure functions of their argument (a table built once, no state between calls), so the integrator
// stays deterministic bit for bit.
#pragma once

#include "scene/transfer_function.h" // kMaxOpacity

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace tetscan {

// Four doubles (and four 64-bit integers, the type of their comparisons) in one GCC vector, for the
// accurate integrator's block path: 256-bit AVX registers where the caller is compiled for AVX2, two SSE2
// halves otherwise, with the same IEEE operations (so the same bits) either way.
typedef double DoubleLanes __attribute__((vector_size(4 * sizeof(double))));
typedef std::int64_t Int64Lanes __attribute__((vector_size(4 * sizeof(double))));
typedef std::uint64_t Uint64Lanes __attribute__((vector_size(4 * sizeof(double))));

// g(a) = -ln(1 - a) for a in [0, kMaxOpacity], relative error below kExtinctionRelativeError (plus a few
// ulps of rounding). Near a = 1 the function is steep, so the knots are geometric in w = 1 - a: the
// exponent of w and the top kMantissaBits of its mantissa pick a knot w_k (the middle of that binade
// slice), and g(a) = g(a_k) + L(v) with v = (a - a_k) / w_k = 1 - w / w_k, |v| <= 2^-(kMantissaBits+1),
// L(v) = -ln(1 - v) = sum_{j>=1} v^j / j truncated after kTerms terms. For a <= 2^-(kMantissaBits+1)
// the knot is a_k = 0 (no cancellation for faint opacities: g = L(a) directly).
class ExtinctionTable {
  public:
    static constexpr int kMantissaBits = 7;
    // w = 1 - a >= 1 - kMaxOpacity = 1e-6 > 2^-20: twenty binades below 1.
    static constexpr int kBinades = 20;
    // The number of knots: a slice of every binade (the table's size, fast_extinction.cpp). A
    // constant, so that the lane version's clamp of the index needs no load of the vector's size.
    static constexpr size_t kKnots = size_t(kBinades) << kMantissaBits;
    static constexpr int kTerms = 6;
    // Truncation of L after 6 terms, |v| <= vMax = 1/255 (1/256 plus the rounding of w = 1 - a):
    // relative to g >= |v|, the tail is at most vMax^6 / (7 (1 - vMax)) = 5.2e-16; rounded up.
    static constexpr double kRelativeError = 6e-16;

    static const ExtinctionTable &instance();

    double operator()(double a) const {
        constexpr double kDirectLimit = 1.0 / (2 << kMantissaBits); // 1/256: |v| = a <= 1/256 below it
        if (a <= kDirectLimit) return seriesL(a);
        const double w = 1 - a;
        std::uint64_t bits;
        std::memcpy(&bits, &w, sizeof bits);
        // (biased exponent, top mantissa bits) of w, counted from 2^-kBinades; w in [2^-20, 1 - 1/256).
        const std::uint64_t index = (bits >> (52 - kMantissaBits)) - (std::uint64_t(1023 - kBinades) << kMantissaBits);
        const Knot &k = knots_[index < knots_.size() ? index : knots_.size() - 1];
        return k.g + seriesL((a - k.a) * k.invW);
    }

    // operator() for four opacities at once in SIMD lanes (AccurateIntegrator::addSegments), each lane with
    // operator()'s value (FastExtinction.LaneVersionsHaveTheScalarBits). Only g(a_k) is looked up (a scalar
    // gather); the knot w_k itself comes from the bits of w: its exponent and top kMantissaBits mantissa
    // bits, plus the next bit (the slice's middle), exactly the w_k the table was built from, so a_k = 1 - w_k
    // and 1 / w_k are the table's values. Direct lanes take a_k = 0, g = 0, 1 / w_k = 1: (a - 0) * 1 = a
    // exactly and 0 + L = L. Always inlined: no 32-byte vector crosses a call, so GCC's psABI note (such
    // vectors are passed differently with and without AVX) does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
    [[gnu::always_inline]] DoubleLanes lanes(DoubleLanes a) const {
        constexpr double kDirectLimit = 1.0 / (2 << kMantissaBits);
        constexpr int kShift = 52 - kMantissaBits;
        const DoubleLanes w = 1 - a;
        const Int64Lanes bits = (Int64Lanes)w;
        // A logical shift, as operator()'s on the unsigned bits (AVX2 has no 64-bit arithmetic shift: a signed
        // one costs three instructions more).
        const Int64Lanes index =
            (Int64Lanes)((Uint64Lanes)bits >> kShift) - (std::int64_t(1023 - kBinades) << kMantissaBits);
        const DoubleLanes wKnot =
            (DoubleLanes)((bits & ~((std::int64_t(1) << kShift) - 1)) | (std::int64_t(1) << (kShift - 1)));
        constexpr std::uint64_t last = kKnots - 1;
        DoubleLanes gKnot;
        for (int j = 0; j < 4; ++j) { // NaN or direct lanes may index anywhere: clamped (their g is replaced below)
            const std::uint64_t i = std::uint64_t(index[j]);
            gKnot[j] = knots_[i < last ? i : last].g;
        }
        const Int64Lanes direct = a <= kDirectLimit;
        const DoubleLanes zero = {0, 0, 0, 0}, one = {1, 1, 1, 1};
        const DoubleLanes aKnot = direct ? zero : 1 - wKnot, invW = direct ? one : 1 / wKnot;
        return (direct ? zero : gKnot) + seriesL((a - aKnot) * invW);
    }
    // L(v) = v + v^2/2 + ... + v^6/6 by Estrin's scheme (a shorter dependency chain than Horner; see
    // expm1NegativeTaylor below): the look-up and this series start every segment's critical path. For a
    // double or a GCC vector of doubles: the same expression, so each lane has the scalar bits.
    template <typename T> [[gnu::always_inline]] static T seriesL(T v) {
        const T v2 = v * v;
        return v * ((1 + v * (1.0 / 2)) + v2 * ((1.0 / 3 + v * (1.0 / 4)) + v2 * (1.0 / 5 + v * (1.0 / 6))));
    }
#pragma GCC diagnostic pop

  private:
    ExtinctionTable();
    struct Knot {
        double a = 0, g = 0, invW = 1; // a_k = 1 - w_k (exact: w_k has at most 28 significant bits), g(a_k), 1 / w_k
    };
    std::vector<Knot> knots_;
};

// e^-y - 1 for y >= 0. Below kExpm1SeriesLimit the Taylor series with 12 terms: the tail is at most
// y^13 / 13! and |e^-y - 1| >= y e^-y, so the relative truncation error is below
// y^12 e^y / 13! <= 4^-12 e^(1/4) / 13! = 1.2e-17 (kExpm1RelativeError, rounded up); above it, libm.
constexpr double kExpm1SeriesLimit = 0.25;
constexpr double kExpm1RelativeError = 2e-17;
// sum_{k=1}^{K} x^k / k! with x = -y, K = 7 or 12, by Estrin's scheme (Knuth, TAOCP vol. 2, 4.6.4):
// pairs c_j + c_(j+1) x combined with x^2, x^4, x^8. Written out: GCC at -O2 kept the Horner loop, whose
// counter and branch were about a third of the series' instructions (callgrind), and the dependency chain
// is about 5 multiply-adds instead of K. Rounding: every partial sum is dominated by its leading
// coefficient (|x| <= 1/2), so the result keeps a few ulps like Horner's (tested against long double in
// integrator_test).
// For a double or a GCC vector of doubles (lane-wise, for the block path of AccurateIntegrator::addSegments):
// the same expression, so each lane has the scalar bits (FastExtinction.LaneVersionsHaveTheScalarBits).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <int kTerms, typename T> [[gnu::always_inline]] inline T expm1NegativeTaylor(T y) {
    static_assert(kTerms == 7 || kTerms == 12, "the two orders the integrator uses");
    constexpr double c0 = 1.0, c1 = 1.0 / 2, c2 = 1.0 / 6, c3 = 1.0 / 24, c4 = 1.0 / 120, c5 = 1.0 / 720,
                     c6 = 1.0 / 5040, c7 = 1.0 / 40320, c8 = 1.0 / 362880, c9 = 1.0 / 3628800,
                     c10 = 1.0 / 39916800, c11 = 1.0 / 479001600; // c_j = 1 / (j + 1)!
    const T x = -y, x2 = x * x, x4 = x2 * x2;
    const T q03 = (c0 + c1 * x) + x2 * (c2 + c3 * x);
    if constexpr (kTerms == 7) {
        return x * (q03 + x4 * ((c4 + c5 * x) + x2 * c6));
    } else {
        const T x8 = x4 * x4;
        const T q47 = (c4 + c5 * x) + x2 * (c6 + c7 * x), q811 = (c8 + c9 * x) + x2 * (c10 + c11 * x);
        return x * ((q03 + x4 * q47) + x8 * q811);
    }
}
#pragma GCC diagnostic pop

inline double expm1Negative(double y) {
    if (!(y <= kExpm1SeriesLimit)) return std::expm1(-y);
    return expm1NegativeTaylor<12>(y);
}

// e^-y - 1 for 0 <= y <= 2 kExpm1SeriesLimit = 1/2 without libm: u = e^(-y/2) - 1 by the series (same
// relative bound kExpm1RelativeError, y/2 <= 1/4), then e^-y - 1 = (1 + u)^2 - 1 = u (2 + u); u < 0 < 2 + u,
// so the product adds only rounding (a few ulps), no cancellation.
constexpr double kExpm1HalvedLimit = 2 * kExpm1SeriesLimit;
// For a double or lanes (the same bits per lane).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <typename T> [[gnu::always_inline]] inline T expm1NegativeUpToHalf(T y) {
    const T u = expm1NegativeTaylor<12>(0.5 * y);
    return u * (2 + u);
}

// e^-y - 1 for 0 <= y <= 8 kExpm1SeriesLimit = 2 without libm (the thick box of the accurate integrator):
// u = e^(-y/8) - 1 by the series (relative kExpm1RelativeError, y/8 <= 1/4; y/8 is exact), then three
// squarings u <- u (2 + u). A squaring does not grow a relative error: d ln(u (2 + u)) / d ln u =
// (2 + 2u) / (2 + u) lies in (0, 1] for -1 < u <= 0; each adds its own rounding (a few ulps in all).
constexpr double kExpm1OctavedLimit = 8 * kExpm1SeriesLimit;
template <typename T> [[gnu::always_inline]] inline T expm1NegativeUpToTwo(T y) {
    T u = expm1NegativeTaylor<12>(0.125 * y);
    u = u * (2 + u);
    u = u * (2 + u);
    return u * (2 + u);
}
#pragma GCC diagnostic pop

} // namespace tetscan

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

  private:
    struct Knot {
        double a = 0, g = 0, invW = 1; // a_k = 1 - w_k (exact: w_k has at most 28 significant bits), g(a_k), 1 / w_k
    };
    ExtinctionTable();
    // L(v) = v + v^2/2 + ... + v^6/6 by Estrin's scheme (a shorter dependency chain than Horner; see
    // expm1NegativeTaylor below): the look-up and this series start every segment's critical path.
    static double seriesL(double v) {
        const double v2 = v * v;
        return v * ((1 + v * (1.0 / 2)) + v2 * ((1.0 / 3 + v * (1.0 / 4)) + v2 * (1.0 / 5 + v * (1.0 / 6))));
    }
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
template <int kTerms> inline double expm1NegativeTaylor(double y) {
    static_assert(kTerms == 7 || kTerms == 12, "the two orders the integrator uses");
    constexpr double c0 = 1.0, c1 = 1.0 / 2, c2 = 1.0 / 6, c3 = 1.0 / 24, c4 = 1.0 / 120, c5 = 1.0 / 720,
                     c6 = 1.0 / 5040, c7 = 1.0 / 40320, c8 = 1.0 / 362880, c9 = 1.0 / 3628800,
                     c10 = 1.0 / 39916800, c11 = 1.0 / 479001600; // c_j = 1 / (j + 1)!
    const double x = -y, x2 = x * x, x4 = x2 * x2;
    const double q03 = (c0 + c1 * x) + x2 * (c2 + c3 * x);
    if constexpr (kTerms == 7) {
        return x * (q03 + x4 * ((c4 + c5 * x) + x2 * c6));
    } else {
        const double x8 = x4 * x4;
        const double q47 = (c4 + c5 * x) + x2 * (c6 + c7 * x), q811 = (c8 + c9 * x) + x2 * (c10 + c11 * x);
        return x * ((q03 + x4 * q47) + x8 * q811);
    }
}

inline double expm1Negative(double y) {
    if (!(y <= kExpm1SeriesLimit)) return std::expm1(-y);
    return expm1NegativeTaylor<12>(y);
}

// e^-y - 1 for 0 <= y <= 2 kExpm1SeriesLimit = 1/2 without libm: u = e^(-y/2) - 1 by the series (same
// relative bound kExpm1RelativeError, y/2 <= 1/4), then e^-y - 1 = (1 + u)^2 - 1 = u (2 + u); u < 0 < 2 + u,
// so the product adds only rounding (a few ulps), no cancellation.
constexpr double kExpm1HalvedLimit = 2 * kExpm1SeriesLimit;
inline double expm1NegativeUpToHalf(double y) {
    const double u = expm1NegativeTaylor<12>(0.5 * y);
    return u * (2 + u);
}

} // namespace tetscan

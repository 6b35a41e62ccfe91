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
    // L(v) = v + v^2/2 + ... + v^6/6 by Horner.
    static double seriesL(double v) {
        return v * (1 + v * (1.0 / 2 + v * (1.0 / 3 + v * (1.0 / 4 + v * (1.0 / 5 + v * (1.0 / 6))))));
    }
    std::vector<Knot> knots_;
};

// e^-y - 1 for y >= 0. Below kExpm1SeriesLimit the Taylor series with 12 terms: the tail is at most
// y^13 / 13! and |e^-y - 1| >= y e^-y, so the relative truncation error is below
// y^12 e^y / 13! <= 4^-12 e^(1/4) / 13! = 1.2e-17 (kExpm1RelativeError, rounded up); above it, libm.
constexpr double kExpm1SeriesLimit = 0.25;
constexpr double kExpm1RelativeError = 2e-17;
// sum_{k=1}^{kTerms} x^k / k! with x = -y, by Horner on the coefficients 1/k! (kTerms <= 12).
template <int kTerms> inline double expm1NegativeTaylor(double y) {
    static_assert(kTerms >= 1 && kTerms <= 12, "coefficients");
    static constexpr double kInverseFactorial[12] = {1.0,           1.0 / 2,        1.0 / 6,        1.0 / 24,
                                                     1.0 / 120,     1.0 / 720,      1.0 / 5040,     1.0 / 40320,
                                                     1.0 / 362880,  1.0 / 3628800,  1.0 / 39916800, 1.0 / 479001600};
    const double x = -y;
    double p = kInverseFactorial[kTerms - 1];
    for (int k = kTerms - 2; k >= 0; --k) p = p * x + kInverseFactorial[k];
    return p * x;
}

inline double expm1Negative(double y) {
    if (!(y <= kExpm1SeriesLimit)) return std::expm1(-y);
    return expm1NegativeTaylor<12>(y);
}

} // namespace tetscan

// The oracle's integrator: the emission-absorption integral of SPEC section 4 along one ray, evaluated
// segment by segment (one segment per tetrahedron crossed) to about 1e-12 per channel, far below the
// float storage of the image (2^-25 for values in [0, 1]). The bound is derived in docs/oracle.md.
//
// Within a segment the scalar is linear in the distance (barycentric interpolation; constant for cell
// data). The segment is cut where the scalar crosses a transfer-function control point and where the
// opacity crosses the clamp kMaxOpacity, so that on every piece colour c and opacity alpha are linear in
// the distance and the extinction tau = -ln(1 - alpha) / unitDistance is smooth. On a piece of length h:
//   - optical depth: integral of -ln(u) for u = 1 - alpha linear, in closed form (meanNegativeLog);
//   - emission: integral of c tau exp(-lambda) dt = c(h) E(h) - (c(h) - c(0)) * mean of E over the piece,
//     E(t) = 1 - exp(-lambda(t)), by parts; the mean of the smooth, bounded E is the only quadrature
//     (adaptive Gauss-Kronrod 7/15 in long double, QUADPACK's QK15 rule, Piessens et al. 1983).
// Everything is independent of the production integrators (src/scene/integrator.h).
#pragma once

#include "scene/transfer_function.h"

#include <cstdint>
#include <functional>

namespace tetscan {

// The running state of one ray, front to back. Long double: the per-piece terms are summed over up to
// millions of pieces on a grazing ray, and their rounding must stay far below 1e-7.
struct OracleAccumulator {
    long double rgb[3] = {0, 0, 0}; // premultiplied colour so far
    long double opticalDepth = 0;   // integral of tau so far (transmittance = exp(-opticalDepth))
    uint64_t pieces = 0;            // pieces integrated (statistics)
    uint64_t quadratureNodes = 0;   // integrand evaluations of the emission quadrature (statistics)

    long double transmittance() const;
    long double alpha() const; // 1 - transmittance, accurate for small optical depth
};

// Transmittance below which the rest of the ray is skipped: everything behind adds at most this much
// to any channel (colours and alpha are at most 1), a thousandth of the oracle's 1e-7 target.
constexpr long double kTerminationTransmittance = 1e-10L;

// Absolute tolerance on the mean of E per piece. A piece's emission error is |c(h) - c(0)| times this,
// at most 1e-13; summed over the at most ~1e4 pieces of one ray that carry weight, below 1e-9.
constexpr long double kQuadratureTolerance = 1e-13L;

class OracleIntegrator {
  public:
    explicit OracleIntegrator(const TransferFunction &tf) : tf_(tf) {}

    // Adds one segment of world length `length` (>= 0) along which the scalar goes linearly from
    // `sEnter` to `sExit`. No-op once the accumulator's transmittance is below kTerminationTransmittance.
    void addSegment(double length, double sEnter, double sExit, OracleAccumulator &acc) const;

    const TransferFunction &transferFunction() const { return tf_; }

  private:
    // One piece on which colour and opacity are linear: values at its start (a) and end (b).
    void addPiece(long double length, const long double rgbA[3], const long double rgbB[3], long double alphaA,
                  long double alphaB, OracleAccumulator &acc) const;
    const TransferFunction &tf_;
};

// The mean of -ln(u) over u in [u0, u1] (either order), for u0, u1 in (0, 1]: the closed form
// 1 - (u1 ln u1 - u0 ln u0) / (u1 - u0), written in a cancellation-free way (series near u0 == u1).
long double meanNegativeLog(long double u0, long double u1);

// Adaptive Gauss-Kronrod 7/15 quadrature of f over [a, b]: bisects until |K15 - G7| (a pessimistic
// estimate of the K15 error) is below the interval's share of `absTolerance`. `evaluations` counts calls.
long double integrateGaussKronrod(const std::function<long double(long double)> &f, long double a, long double b,
                                  long double absTolerance, uint64_t *evaluations = nullptr);

} // namespace tetscan

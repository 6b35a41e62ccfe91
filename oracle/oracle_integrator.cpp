#include "oracle/oracle_integrator.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tetscan {

long double OracleAccumulator::transmittance() const { return std::exp(-opticalDepth); }

long double OracleAccumulator::alpha() const { return -std::expm1(-opticalDepth); }

long double meanNegativeLog(long double u0, long double u1) {
    if (u0 == u1) return -std::log(u0);
    // u1 = u0 (1 + x); the mean of ln(1 + x s) over s in [0, 1] is g(x) = ((1 + x) ln(1 + x) - x) / x.
    const long double x = (u1 - u0) / u0;
    long double g;
    // Below |x| = 1e-2 the closed form cancels (both terms ~x); the alternating series
    // g(x) = sum_{n>=1} (-1)^(n+1) x^n / (n (n+1)) truncated after n = 8 errs by < x^9 / 90 < 1.2e-20.
    if (std::fabs(x) < 1e-2L) {
        long double term = x, sum = 0;
        for (int n = 1; n <= 8; ++n) {
            sum += ((n % 2) ? term : -term) / (long double)(n * (n + 1));
            term *= x;
        }
        g = sum;
    } else {
        g = ((1 + x) * std::log1p(x) - x) / x;
    }
    return -std::log(u0) - g;
}

namespace {

// QUADPACK QK15 (Piessens, de Doncker-Kapenga, Ueberhuber, Kahaner 1983): Kronrod abscissae on [-1, 1]
// (the odd-indexed ones are the 7-point Gauss nodes), Kronrod weights and Gauss weights.
constexpr long double kXgk[8] = {0.991455371120812639206854697526329L, 0.949107912342758524526189684047851L,
                                 0.864864423359769072789712788640926L, 0.741531185599394439863864773280788L,
                                 0.586087235467691130294144845693013L, 0.405845151377397166906606412076961L,
                                 0.207784955007898467600689403773245L, 0.000000000000000000000000000000000L};
constexpr long double kWgk[8] = {0.022935322010529224963732008058970L, 0.063092092629978553290700663189204L,
                                 0.104790010322250183839876322541518L, 0.140653259715525918745189590510238L,
                                 0.169004726639267902826583426598550L, 0.190350578064785409913256402421014L,
                                 0.204432940075298892414161999234649L, 0.209482141084727828012999174891714L};
constexpr long double kWg[4] = {0.129484966168869693270611432679082L, 0.279705391489276667901467771423780L,
                                0.381830050505118944950369775488975L, 0.417959183673469387755102040816327L};

// Bisection depth limit: 2^-60 of a piece is far below double resolution of any distance, so deeper
// splitting could not change the result; it only guards against a pathological integrand.
constexpr int kMaxBisections = 60;

template <typename F>
long double adaptiveGk(const F &f, long double a, long double b, long double tol, int depth, uint64_t &evals) {
    const long double centre = 0.5L * (a + b), half = 0.5L * (b - a);
    const long double fc = f(centre);
    long double kronrod = fc * kWgk[7], gauss = fc * kWg[3];
    for (int k = 0; k < 7; ++k) {
        const long double dx = half * kXgk[k];
        const long double sum = f(centre - dx) + f(centre + dx);
        kronrod += kWgk[k] * sum;
        if (k % 2 == 1) gauss += kWg[k / 2] * sum;
    }
    evals += 15;
    kronrod *= half;
    gauss *= half;
    if (std::fabs(kronrod - gauss) <= tol || depth >= kMaxBisections) return kronrod;
    return adaptiveGk(f, a, centre, 0.5L * tol, depth + 1, evals) +
           adaptiveGk(f, centre, b, 0.5L * tol, depth + 1, evals);
}

long double clampUnit(long double v) { return std::min(1.0L, std::max(0.0L, v)); }

} // namespace

long double integrateGaussKronrod(const std::function<long double(long double)> &f, long double a, long double b,
                                  long double absTolerance, uint64_t *evaluations) {
    uint64_t evals = 0;
    const long double r = adaptiveGk(f, a, b, absTolerance, 0, evals);
    if (evaluations) *evaluations += evals;
    return r;
}

void OracleIntegrator::addPiece(long double length, const long double rgbA[3], const long double rgbB[3],
                                long double alphaA, long double alphaB, OracleAccumulator &acc) const {
    const long double kMax = kMaxOpacity;
    // Cut where the opacity crosses the clamp, so that each part is either linear or clamped throughout
    // (the clamp value itself counts as the linear side, so the parts do not cut again).
    if ((alphaA > kMax) != (alphaB > kMax)) {
        const long double w = (kMax - alphaA) / (alphaB - alphaA);
        long double rgbW[3];
        for (int c = 0; c < 3; ++c)
            rgbW[c] = rgbA[c] + w * (rgbB[c] - rgbA[c]);
        addPiece(length * w, rgbA, rgbW, std::min(alphaA, kMax), kMax, acc);
        addPiece(length * (1 - w), rgbW, rgbB, kMax, std::min(alphaB, kMax), acc);
        return;
    }
    if (acc.transmittance() < kTerminationTransmittance || !(length > 0)) return;
    ++acc.pieces;
    const long double invUnit = 1.0L / (long double)tf_.unitDistance();
    const long double uA = 1 - std::min(alphaA, kMax), uB = 1 - std::min(alphaB, kMax);
    const long double depth = length * meanNegativeLog(uA, uB) * invUnit;
    const long double emitted = -std::expm1(-depth); // E(h) = 1 - exp(-depth)
    const bool colourVaries = rgbA[0] != rgbB[0] || rgbA[1] != rgbB[1] || rgbA[2] != rgbB[2];
    long double meanE = 0; // J: the mean over the piece of E(t) = 1 - exp(-lambda(t))
    if (colourVaries && depth > 0) {
        if (uA == uB) {
            // Constant extinction: lambda(x) = depth x, so J = 1 - E(h) / depth exactly.
            meanE = 1 + std::expm1(-depth) / depth;
        } else {
            const long double du = uB - uA;
            auto e = [&](long double x) {
                const long double lambda = x * length * meanNegativeLog(uA, uA + x * du) * invUnit;
                return -std::expm1(-lambda);
            };
            meanE = integrateGaussKronrod(e, 0.0L, 1.0L, kQuadratureTolerance, &acc.quadratureNodes);
        }
    }
    const long double weight = acc.transmittance();
    for (int c = 0; c < 3; ++c)
        acc.rgb[c] += weight * (rgbB[c] * emitted - (rgbB[c] - rgbA[c]) * meanE);
    acc.opticalDepth += depth;
}

void OracleIntegrator::addSegment(double length, double sEnter, double sExit, OracleAccumulator &acc) const {
    if (!(length > 0) || acc.transmittance() < kTerminationTransmittance) return;
    // Fractions of the segment at which the scalar crosses a control point.
    // Reused per thread: a segment is integrated millions of times per image.
    thread_local std::vector<double> cuts;
    cuts.assign(1, 0.0);
    if (sEnter != sExit) {
        const std::vector<double> &bp = tf_.breakpoints();
        const double lo = std::min(sEnter, sExit), hi = std::max(sEnter, sExit);
        auto first = std::upper_bound(bp.begin(), bp.end(), lo);
        auto last = std::lower_bound(bp.begin(), bp.end(), hi);
        for (auto it = first; it < last; ++it)
            cuts.push_back((*it - sEnter) / (sExit - sEnter));
        std::sort(cuts.begin(), cuts.end());
    }
    cuts.push_back(1.0);
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double wa = cuts[k], wb = cuts[k + 1];
        if (!(wb > wa)) continue;
        const double sa = wa == 0 ? sEnter : sEnter + wa * (sExit - sEnter);
        const double sb = wb == 1 ? sExit : sEnter + wb * (sExit - sEnter);
        // Sample the maps at the quarter points, strictly inside the piece where both are linear, and
        // extrapolate to its ends: exact for linear maps, and it takes a step at a control point (two
        // points with equal s) from the correct side whichever way the ray crosses it.
        const double q1 = sa + 0.25 * (sb - sa), q3 = sa + 0.75 * (sb - sa);
        double c1[3], c3[3];
        tf_.color(q1, c1);
        tf_.color(q3, c3);
        const long double a1 = tf_.opacity(q1), a3 = tf_.opacity(q3);
        long double rgbA[3], rgbB[3];
        for (int c = 0; c < 3; ++c) {
            rgbA[c] = clampUnit(1.5L * c1[c] - 0.5L * c3[c]);
            rgbB[c] = clampUnit(1.5L * c3[c] - 0.5L * c1[c]);
        }
        addPiece((long double)length * (wb - wa), rgbA, rgbB, clampUnit(1.5L * a1 - 0.5L * a3),
                 clampUnit(1.5L * a3 - 0.5L * a1), acc);
        if (acc.transmittance() < kTerminationTransmittance) return;
    }
}

} // namespace tetscan

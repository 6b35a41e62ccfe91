#include "scene/midpoint_integrator.h"

#include <cmath>

namespace tetscan {

void MidpointIntegrator::addSegment(double sFront, double sBack, double length, Rgba &acc) const {
    if (!integrableSegment(sFront, sBack, length)) return;
    const double s = 0.5 * (sFront + sBack);
    const int k = table_.pieceIndex(s);
    const double alpha = table_.opacity(k, s); // clamped to kMaxOpacity, so tau is finite
    if (alpha == 0) return;                    // opacity 0 leaves the pixel bit for bit unchanged
    const double depth = -std::log1p(-alpha) / table_.unitDistance() * length;
    const double absorbed = -std::expm1(-depth);
    double rgb[3];
    table_.color(k, s, rgb);
    const double t = 1 - acc.a;
    acc.r += t * rgb[0] * absorbed;
    acc.g += t * rgb[1] * absorbed;
    acc.b += t * rgb[2] * absorbed;
    acc.a += t * absorbed;
}

} // namespace tetscan

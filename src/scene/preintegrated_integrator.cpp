#include "scene/preintegrated_integrator.h"

#include "core/error.h"
#include "scene/accurate_integrator.h"

#include <algorithm>
#include <cmath>

namespace tetscan {

PreintegratedIntegrator::PreintegratedIntegrator(const TransferFunction &tf, int tableSize)
    : n_(tableSize), referenceLength_(tf.unitDistance()) {
    if (tableSize < 2 || tableSize > kMaxTableSize)
        throw UsageError("preintegrated table size must be between 2 and " + std::to_string(kMaxTableSize) +
                         ", not " + std::to_string(tableSize));
    // Beyond the end points the map is constant, so the grid spans them (a single point: a unit range).
    s0_ = tf.minScalar();
    const double range = tf.maxScalar() > tf.minScalar() ? tf.maxScalar() - tf.minScalar() : 1.0;
    step_ = range / (n_ - 1);
    const AccurateIntegrator exact(tf);
    table_.resize(size_t(n_) * size_t(n_));
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) {
            Entry &e = table_[size_t(i) * size_t(n_) + size_t(j)];
            Rgba seg;
            if (!exact.segmentColor(s0_ + i * step_, s0_ + j * step_, referenceLength_, seg) || !(seg.a > 0)) {
                e = {0, {0, 0, 0}};
                continue;
            }
            e.depth = -std::log1p(-seg.a);
            for (int c = 0; c < 3; ++c) e.rgb[c] = (&seg.r)[c] / seg.a;
        }
}

std::string PreintegratedIntegrator::name() const {
    return n_ == kDefaultTableSize ? "preintegrated" : "preintegrated:" + std::to_string(n_);
}

void PreintegratedIntegrator::lookUp(double sFront, double sBack, double length, Rgba &acc) const {
    // Grid coordinates (both scalars lie in the table's range here, up to rounding).
    const double last = n_ - 1;
    const double x = std::clamp((sFront - s0_) / step_, 0.0, last), y = std::clamp((sBack - s0_) / step_, 0.0, last);
    const int i = std::min(int(x), n_ - 2), j = std::min(int(y), n_ - 2);
    const double fx = x - i, fy = y - j;
    const Entry *e00 = &table_[size_t(i) * size_t(n_) + size_t(j)];
    const Entry *e01 = e00 + 1, *e10 = e00 + n_, *e11 = e10 + 1;
    const double w00 = (1 - fx) * (1 - fy), w01 = (1 - fx) * fy, w10 = fx * (1 - fy), w11 = fx * fy;
    const double depth = w00 * e00->depth + w01 * e01->depth + w10 * e10->depth + w11 * e11->depth;
    if (!(depth > 0)) return; // zero opacity leaves the pixel untouched
    const double a = -std::expm1(-depth * length / referenceLength_);
    const double t = 1 - acc.a;
    double rgb[3];
    for (int c = 0; c < 3; ++c)
        rgb[c] = w00 * e00->rgb[c] + w01 * e01->rgb[c] + w10 * e10->rgb[c] + w11 * e11->rgb[c];
    acc.r += t * rgb[0] * a;
    acc.g += t * rgb[1] * a;
    acc.b += t * rgb[2] * a;
    acc.a += t * a;
}

void PreintegratedIntegrator::addSegment(double sFront, double sBack, double length, Rgba &acc) const {
    if (!integrableSegment(sFront, sBack, length)) return; // (a NaN would index the table out of range)
    // The parts of the segment beyond the table's range see a constant map (its end values): they are
    // looked up as constant scalars at the ends (exact at any length), front to back with the part inside.
    const double lo = s0_, hi = s0_ + step_ * (n_ - 1);
    const double ds = sBack - sFront;
    if (ds == 0 || (std::min(sFront, sBack) >= lo && std::max(sFront, sBack) <= hi)) {
        lookUp(sFront, sBack, length, acc);
        return;
    }
    // Fractions of the segment where the scalar reaches lo and hi, in front-to-back order.
    double cut[2] = {(lo - sFront) / ds, (hi - sFront) / ds};
    if (cut[0] > cut[1]) std::swap(cut[0], cut[1]);
    double f0 = 0;
    for (double f1 : {std::clamp(cut[0], 0.0, 1.0), std::clamp(cut[1], 0.0, 1.0), 1.0}) {
        if (f1 > f0) {
            const double a = std::clamp(sFront + ds * f0, lo, hi), b = std::clamp(sFront + ds * f1, lo, hi);
            lookUp(a, b, length * (f1 - f0), acc);
        }
        f0 = std::max(f0, f1);
    }
}

} // namespace tetscan

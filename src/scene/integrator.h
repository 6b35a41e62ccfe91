// Production integrators of the optical model (SPEC section 4), segment by segment.
//
// The ray through a pixel is cut by the mesh faces into segments; inside each the scalar is linear in
// the distance. An integrator adds one segment's emission and absorption behind what the pixel already
// holds (front-to-back "over"): acc.rgb += (1 - acc.a) * C_seg, acc.a += (1 - acc.a) * A_seg, where
// (C_seg, A_seg) is the segment's own premultiplied colour and opacity. Compositing exact segment
// integrals this way gives the exact integral of the whole ray.
#pragma once

#include "scene/transfer_function.h"

#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace tetscan {

struct Rgba {
    double r = 0, g = 0, b = 0, a = 0;
};

// One segment of a ray, as addSegment takes it: the scalar goes linearly from sFront to sBack over `length`.
struct RaySegment {
    double sFront, sBack, length;
};

// Whether a segment has anything to integrate: a positive, finite length and finite scalars. Validated meshes
// give no other kind; every integrator lets any other contribute nothing (rather than loop, index a table with
// NaN or turn the pixel NaN), so hostile values cannot hang or crash a render.
inline bool integrableSegment(double sFront, double sBack, double length) {
    return length > 0 && std::isfinite(length) && std::isfinite(sFront) && std::isfinite(sBack);
}

class SegmentIntegrator {
  public:
    virtual ~SegmentIntegrator() = default;
    // The scalar goes linearly from sFront (at the segment's front) to sBack over `length` world units.
    virtual void addSegment(double sFront, double sBack, double length, Rgba &acc) const = 0;
    // The segments of one ray, front to back: before each, if 1 - acc.a < terminateBelow the walk stops
    // (early ray termination); returns how many were composited (count when none was left out). Composition
    // is sequential with addSegment's formula; the default is that loop. An override may compute several
    // segments' own (C, A) at once, so its bits may differ from the loop's within the integrator's bound,
    // but they are a function of the segment list alone (the same list gives the same bits on every thread).
    virtual size_t addSegments(const RaySegment *segments, size_t count, Rgba &acc, double terminateBelow) const;
    virtual std::string name() const = 0;
};

// "midpoint" (the paper's: one sample at the middle of the segment) or "accurate" (the default, within
// 1e-4 per channel of the exact integral on every pixel). Throws UsageError for an unknown name.
std::unique_ptr<SegmentIntegrator> makeIntegrator(const std::string &name, const TransferFunction &tf);
std::vector<std::string> integratorNames();
constexpr const char *kDefaultIntegrator = "accurate";

} // namespace tetscan

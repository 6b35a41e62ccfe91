// Production integrators of the optical model (SPEC section 4), segment by segment.
//
// The ray through a pixel is cut by the mesh faces into segments; inside each the scalar is linear in
// the distance. An integrator adds one segment's emission and absorption behind what the pixel already
// holds (front-to-back "over"): acc.rgb += (1 - acc.a) * C_seg, acc.a += (1 - acc.a) * A_seg, where
// (C_seg, A_seg) is the segment's own premultiplied colour and opacity. Compositing exact segment
// integrals this way gives the exact integral of the whole ray.
#pragma once

#include "scene/transfer_function.h"

#include <memory>
#include <string>
#include <vector>

namespace tetscan {

struct Rgba {
    double r = 0, g = 0, b = 0, a = 0;
};

class SegmentIntegrator {
  public:
    virtual ~SegmentIntegrator() = default;
    // The scalar goes linearly from sFront (at the segment's front) to sBack over `length` world units.
    virtual void addSegment(double sFront, double sBack, double length, Rgba &acc) const = 0;
    virtual std::string name() const = 0;
};

// "midpoint" (the paper's: one sample at the middle of the segment) or "accurate" (the default, within
// 1e-4 per channel of the exact integral on every pixel). Throws UsageError for an unknown name.
std::unique_ptr<SegmentIntegrator> makeIntegrator(const std::string &name, const TransferFunction &tf);
std::vector<std::string> integratorNames();
constexpr const char *kDefaultIntegrator = "accurate";

} // namespace tetscan

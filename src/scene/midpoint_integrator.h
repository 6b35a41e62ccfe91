// The "midpoint" integrator: the paper's (section 2 of paper/image-space-subdivision-dvr.md), one
// sample of the transfer function at the middle of each segment between two successive faces.
// Exact for a constant scalar; otherwise its error grows with the change of opacity and colour along
// the segment (measured in docs/integrators.md).
#pragma once

#include "scene/accurate_integrator.h" // TransferFunctionTable
#include "scene/integrator.h"

namespace tetscan {

class MidpointIntegrator final : public SegmentIntegrator {
  public:
    explicit MidpointIntegrator(const TransferFunction &tf) : table_(tf) {}
    // alpha_seg = 1 - exp(-tau(s) length) and colour c(s) alpha_seg, s = (sFront + sBack) / 2.
    void addSegment(double sFront, double sBack, double length, Rgba &acc) const override;
    std::string name() const override { return "midpoint"; }

  private:
    TransferFunctionTable table_;
};

} // namespace tetscan

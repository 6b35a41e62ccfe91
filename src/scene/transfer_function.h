// TransferFunction: ParaView-style colour and opacity maps (SPEC section 3), piecewise linear in the
// scalar and constant beyond the end points, with the extinction of the optical model (SPEC section 4):
//   tau(s) = -ln(1 - min(alpha(s), 1 - 1e-6)) / unitDistance.
// Shared by the production renderer and the oracle (definition only; each integrates on its own).
#pragma once

#include <string>
#include <vector>

namespace tetscan {

struct ColorPoint {
    double s, r, g, b;
};
struct OpacityPoint {
    double s, alpha;
};

// Opacity is clamped to this before the logarithm (SPEC section 4), so tau stays finite.
constexpr double kMaxOpacity = 1.0 - 1e-6;

class TransferFunction {
  public:
    // Throws InputError if a list is empty, unsorted in s, has non-finite entries, colours or
    // opacities outside [0, 1], or unitDistance <= 0. Equal s in consecutive points is a step.
    TransferFunction(std::vector<ColorPoint> colors, std::vector<OpacityPoint> opacities, double unitDistance,
                     const std::string &source = "transfer function");

    void color(double s, double rgb[3]) const;
    double opacity(double s) const;
    double extinction(double s) const; // tau(s), per world unit

    const std::vector<ColorPoint> &colorPoints() const { return colors_; }
    const std::vector<OpacityPoint> &opacityPoints() const { return opacities_; }
    double unitDistance() const { return unitDistance_; }
    // All control-point scalars of both maps, sorted and unique: the places where the maps are not smooth.
    const std::vector<double> &breakpoints() const { return breakpoints_; }
    double minScalar() const { return breakpoints_.front(); }
    double maxScalar() const { return breakpoints_.back(); }

  private:
    std::vector<ColorPoint> colors_;
    std::vector<OpacityPoint> opacities_;
    double unitDistance_;
    std::vector<double> breakpoints_;
};

// Reads TF.json: {"RGBPoints":[s,r,g,b,...], "Points":[s,alpha,0.5,0.0,...], "unit_distance":1.0}, or a
// list holding one such object (a ParaView preset file). Midpoint/sharpness other than 0.5/0.0 would make
// the map non-linear, so they are rejected with a clear message rather than silently ignored.
// A missing "Points" list is an error: a colour-only preset says nothing about opacity.
TransferFunction readTransferFunctionFile(const std::string &path);
TransferFunction parseTransferFunctionJson(const std::string &text, const std::string &source);

// The default map over [lo, hi]: ParaView's "Cool to Warm" colours and a linear opacity ramp from 0 at
// lo to 1 at hi (ParaView's default ramp); `unitDistance` is chosen by the caller from the mesh size.
TransferFunction defaultTransferFunction(double lo, double hi, double unitDistance);

} // namespace tetscan

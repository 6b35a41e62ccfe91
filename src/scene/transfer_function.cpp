#include "scene/transfer_function.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace tetscan {

namespace {

// Index of the last point with s_k <= s (points sorted by s), or -1 when s lies before the first.
template <typename P> long segmentIndex(const std::vector<P> &pts, double s) {
    auto it = std::upper_bound(pts.begin(), pts.end(), s, [](double v, const P &p) { return v < p.s; });
    return long(it - pts.begin()) - 1;
}

bool inUnit(double v) { return v >= 0.0 && v <= 1.0; }

} // namespace

TransferFunction::TransferFunction(std::vector<ColorPoint> colors, std::vector<OpacityPoint> opacities,
                                   double unitDistance, const std::string &source)
    : colors_(std::move(colors)), opacities_(std::move(opacities)), unitDistance_(unitDistance) {
    if (colors_.empty()) throw InputError(source, "", "the colour map (RGBPoints) is empty");
    if (opacities_.empty()) throw InputError(source, "", "the opacity map (Points) is empty");
    if (!(unitDistance_ > 0) || !std::isfinite(unitDistance_))
        throw InputError(source, "", "unit_distance must be positive and finite");
    for (size_t k = 0; k < colors_.size(); ++k) {
        const ColorPoint &c = colors_[k];
        if (!std::isfinite(c.s) || !inUnit(c.r) || !inUnit(c.g) || !inUnit(c.b))
            throw InputError(source, "RGBPoints[" + std::to_string(k) + "]",
                             "needs a finite scalar and colour components in [0, 1]");
        if (k > 0 && c.s < colors_[k - 1].s)
            throw InputError(source, "RGBPoints[" + std::to_string(k) + "]", "scalars are not sorted");
    }
    for (size_t k = 0; k < opacities_.size(); ++k) {
        const OpacityPoint &o = opacities_[k];
        if (!std::isfinite(o.s) || !inUnit(o.alpha))
            throw InputError(source, "Points[" + std::to_string(k) + "]",
                             "needs a finite scalar and an opacity in [0, 1]");
        if (k > 0 && o.s < opacities_[k - 1].s)
            throw InputError(source, "Points[" + std::to_string(k) + "]", "scalars are not sorted");
    }
    for (const auto &c : colors_) breakpoints_.push_back(c.s);
    for (const auto &o : opacities_) breakpoints_.push_back(o.s);
    std::sort(breakpoints_.begin(), breakpoints_.end());
    breakpoints_.erase(std::unique(breakpoints_.begin(), breakpoints_.end()), breakpoints_.end());
}

void TransferFunction::color(double s, double rgb[3]) const {
    const long k = segmentIndex(colors_, s);
    // Constant beyond the end points (SPEC section 3): below the first point its colour, even when a step
    // at that point follows (interpolating into the step would give the colour after it).
    if (k < 0 || size_t(k) + 1 >= colors_.size()) {
        const ColorPoint &c = k < 0 ? colors_.front() : colors_.back();
        rgb[0] = c.r, rgb[1] = c.g, rgb[2] = c.b;
        return;
    }
    const ColorPoint &a = colors_[size_t(k)], &b = colors_[size_t(k) + 1];
    const double w = (b.s > a.s) ? (s - a.s) / (b.s - a.s) : 1.0;
    rgb[0] = a.r + w * (b.r - a.r);
    rgb[1] = a.g + w * (b.g - a.g);
    rgb[2] = a.b + w * (b.b - a.b);
}

double TransferFunction::opacity(double s) const {
    long k = segmentIndex(opacities_, s);
    if (k < 0) return opacities_.front().alpha;
    if (size_t(k) + 1 >= opacities_.size()) return opacities_.back().alpha;
    const OpacityPoint &a = opacities_[size_t(k)], &b = opacities_[size_t(k) + 1];
    const double w = (b.s > a.s) ? (s - a.s) / (b.s - a.s) : 1.0;
    return a.alpha + w * (b.alpha - a.alpha);
}

double TransferFunction::extinction(double s) const {
    return -std::log1p(-std::min(opacity(s), kMaxOpacity)) / unitDistance_;
}

namespace {

std::vector<double> numberList(const nlohmann::json &j, const char *key, size_t stride, const std::string &source) {
    const auto &a = j.at(key);
    if (!a.is_array()) throw InputError(source, key, "must be a list of numbers");
    if (a.size() % stride != 0)
        throw InputError(source, key,
                         "length " + std::to_string(a.size()) + " is not a multiple of " + std::to_string(stride));
    std::vector<double> out;
    for (size_t i = 0; i < a.size(); ++i) {
        if (!a[i].is_number()) throw InputError(source, std::string(key) + "[" + std::to_string(i) + "]", "not a number");
        out.push_back(a[i].get<double>());
    }
    return out;
}

} // namespace

TransferFunction parseTransferFunctionJson(const std::string &text, const std::string &source) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error &e) {
        throw InputError(source, byteWhere(e.byte), "not valid JSON");
    }
    if (j.is_array()) {
        if (j.size() != 1 || !j[0].is_object())
            throw InputError(source, "", "a list must hold exactly one transfer-function object");
        j = j[0];
    }
    if (!j.is_object()) throw InputError(source, "", "a transfer function must be a JSON object");
    if (!j.contains("RGBPoints")) throw InputError(source, "", "missing \"RGBPoints\"");
    if (!j.contains("Points")) throw InputError(source, "", "missing \"Points\" (the opacity map)");
    std::vector<double> rgb = numberList(j, "RGBPoints", 4, source);
    std::vector<ColorPoint> colors;
    for (size_t i = 0; i < rgb.size(); i += 4) colors.push_back({rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]});
    std::vector<double> pts = numberList(j, "Points", 4, source);
    std::vector<OpacityPoint> opacities;
    for (size_t i = 0; i < pts.size(); i += 4) {
        if (pts[i + 2] != 0.5 || pts[i + 3] != 0.0)
            throw InputError(source, "Points[" + std::to_string(i) + "]",
                             "midpoint/sharpness must be 0.5/0.0 (only piecewise-linear opacity is supported)");
        opacities.push_back({pts[i], pts[i + 1]});
    }
    double unitDistance = 1.0;
    if (j.contains("unit_distance")) {
        if (!j["unit_distance"].is_number()) throw InputError(source, "unit_distance", "not a number");
        unitDistance = j["unit_distance"].get<double>();
    }
    return TransferFunction(std::move(colors), std::move(opacities), unitDistance, source);
}

TransferFunction readTransferFunctionFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "cannot open transfer-function file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parseTransferFunctionJson(ss.str(), path);
}

TransferFunction defaultTransferFunction(double lo, double hi, double unitDistance) {
    if (!(hi > lo)) hi = lo + 1.0; // a constant field still gets a usable map
    const double mid = 0.5 * (lo + hi);
    // ParaView "Cool to Warm" (Moreland's diverging map) end and mid points.
    std::vector<ColorPoint> colors = {{lo, 0.23137, 0.298039, 0.752941},
                                      {mid, 0.865003, 0.865003, 0.865003},
                                      {hi, 0.705882, 0.0156863, 0.14902}};
    std::vector<OpacityPoint> opacities = {{lo, 0.0}, {hi, 1.0}};
    return TransferFunction(std::move(colors), std::move(opacities), unitDistance, "default transfer function");
}

} // namespace tetscan

#include "scene/camera.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace tetscan {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Camera::Camera(const ViewSpec &view, int width, int height, const std::string &source)
    : view_(view), width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw UsageError("image size must be positive");
    if (!isFinite(view.eye) || !isFinite(view.target) || !isFinite(view.up))
        throw InputError(source, "", "eye, target and up must be finite numbers");
    Vec3 toTarget = view.target - view.eye;
    double dist = length(toTarget);
    if (!(dist > 0)) throw InputError(source, "", "eye and target are the same point");
    forward_ = toTarget / dist;
    Vec3 side = cross(forward_, view.up);
    // A cross product shorter than 1e-9 |up| means up is parallel to the view direction within
    // about 1e-9 radians, where the right vector would be dominated by rounding.
    if (!(length(side) > 1e-9 * length(view.up)))
        throw InputError(source, "", "up is parallel to the view direction (or zero)");
    right_ = normalize(side);
    up_ = cross(right_, forward_);
    const double aspect = double(width) / double(height);
    if (view.projection == Projection::Perspective) {
        if (!(view.fovYDeg > 0 && view.fovYDeg < 180))
            throw InputError(source, "", "fov_y_deg must lie in (0, 180), got " + std::to_string(view.fovYDeg));
        halfHeight_ = std::tan(0.5 * view.fovYDeg * kPi / 180.0);
    } else {
        if (!(view.orthoHeight > 0) || !std::isfinite(view.orthoHeight))
            throw InputError(source, "", "orthographic height must be positive and finite");
        halfHeight_ = 0.5 * view.orthoHeight;
    }
    halfWidth_ = halfHeight_ * aspect;
}

Ray Camera::rayAt(double px, double py) const {
    const double u = 2.0 * px / width_ - 1.0;
    const double v = 1.0 - 2.0 * py / height_;
    if (view_.projection == Projection::Perspective)
        return {view_.eye, forward_ + right_ * (u * halfWidth_) + up_ * (v * halfHeight_)};
    return {view_.eye + right_ * (u * halfWidth_) + up_ * (v * halfHeight_), forward_};
}

namespace {

Vec3 readVec3(const nlohmann::json &j, const char *key, const std::string &source) {
    if (!j.contains(key)) throw InputError(source, "", std::string("missing key \"") + key + "\"");
    const auto &a = j.at(key);
    if (!a.is_array() || a.size() != 3)
        throw InputError(source, "", std::string("\"") + key + "\" must be an array of 3 numbers");
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!a[size_t(i)].is_number())
            throw InputError(source, "", std::string("\"") + key + "\" must be an array of 3 numbers");
        v[i] = a[size_t(i)].get<double>();
    }
    return v;
}

} // namespace

ViewSpec parseViewJson(const std::string &text, const std::string &source) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error &e) {
        throw InputError(source, byteWhere(e.byte), "not valid JSON");
    }
    if (!j.is_object()) throw InputError(source, "", "a view must be a JSON object");
    ViewSpec v;
    v.eye = readVec3(j, "eye", source);
    v.target = readVec3(j, "target", source);
    v.up = j.contains("up") ? readVec3(j, "up", source) : Vec3{0, 1, 0};
    std::string projection = j.value("projection", std::string("perspective"));
    if (projection == "perspective") {
        v.projection = Projection::Perspective;
        if (j.contains("fov_y_deg")) {
            if (!j["fov_y_deg"].is_number()) throw InputError(source, "", "\"fov_y_deg\" must be a number");
            v.fovYDeg = j["fov_y_deg"].get<double>();
        }
    } else if (projection == "orthographic") {
        v.projection = Projection::Orthographic;
        if (!j.contains("height") || !j["height"].is_number())
            throw InputError(source, "", "an orthographic view needs a numeric \"height\"");
        v.orthoHeight = j["height"].get<double>();
    } else {
        throw InputError(source, "", "\"projection\" must be \"perspective\" or \"orthographic\", got \"" +
                                         projection + "\"");
    }
    return v;
}

ViewSpec readViewFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "cannot open view file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parseViewJson(ss.str(), path);
}

ViewSpec autoFrameView(const BBox &bounds, double azimuthDeg, double elevationDeg, double zoom, int width,
                       int height) {
    if (!(zoom > 0) || !std::isfinite(zoom)) throw UsageError("--zoom must be a positive number");
    if (!std::isfinite(azimuthDeg) || !std::isfinite(elevationDeg))
        throw UsageError("--azimuth and --elevation must be finite");
    ViewSpec v;
    const Vec3 c = bounds.empty() ? Vec3{0, 0, 0} : bounds.center();
    double radius = bounds.empty() ? 1.0 : 0.5 * bounds.diagonal();
    if (!(radius > 0)) radius = 1.0;
    const double az = azimuthDeg * kPi / 180.0, el = elevationDeg * kPi / 180.0;
    // Start at +z looking down -z with +y up; azimuth turns about y, elevation tilts towards +y.
    Vec3 dir{std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
    Vec3 up{-std::sin(az) * std::sin(el), std::cos(el), -std::cos(az) * std::sin(el)};
    v.fovYDeg = 2.0 * std::atan(std::tan(0.5 * 30.0 * kPi / 180.0) / zoom) * 180.0 / kPi;
    // The bounding sphere fits the narrower image extent of the unzoomed 30 degree view.
    const double aspect = double(width) / double(height);
    double halfAngle = 0.5 * 30.0 * kPi / 180.0;
    if (aspect < 1) halfAngle = std::atan(std::tan(halfAngle) * aspect);
    const double distance = radius / std::sin(halfAngle);
    v.eye = c + dir * distance;
    v.target = c;
    v.up = up;
    v.projection = Projection::Perspective;
    return v;
}

} // namespace tetscan

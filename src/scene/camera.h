// Camera: the pixel-ray model of SPEC section 3, shared by the production renderer and the oracle.
//
// Frame: forward = normalize(target - eye), right = normalize(forward x up), trueUp = right x forward.
// Pixel (i, j) (column from the left, row from the top) has its ray through the pixel centre:
//   u = 2 (i + 0.5) / W - 1, v = 1 - 2 (j + 0.5) / H
//   perspective:  origin = eye, direction = forward + right * u * k * W/H + trueUp * v * k, k = tan(fov/2)
//   orthographic: origin = eye + right * u * (height/2) * W/H + trueUp * v * (height/2), direction = forward
#pragma once

#include "core/bbox.h"
#include "core/vec3.h"

#include <string>

namespace tetscan {

enum class Projection { Perspective, Orthographic };

struct ViewSpec {
    Vec3 eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
    Projection projection = Projection::Perspective;
    double fovYDeg = 30.0;    // perspective: angle between the top and bottom image edges
    double orthoHeight = 2.0; // orthographic: world distance between top and bottom image edges
};

// View builders (tests, tools): everything else at its default.
inline ViewSpec perspectiveView(Vec3 eye, Vec3 target, Vec3 up, double fovYDeg) {
    ViewSpec v;
    v.eye = eye, v.target = target, v.up = up;
    v.projection = Projection::Perspective;
    v.fovYDeg = fovYDeg;
    return v;
}
inline ViewSpec orthographicView(Vec3 eye, Vec3 target, Vec3 up, double height) {
    ViewSpec v;
    v.eye = eye, v.target = target, v.up = up;
    v.projection = Projection::Orthographic;
    v.orthoHeight = height;
    return v;
}

struct Ray {
    Vec3 origin;
    Vec3 direction; // not normalised: forward has unit length, the image-plane offset is added to it
};

class Camera {
  public:
    // Throws InputError (exit 1) for eye == target, up parallel to the view direction, non-finite
    // values, fov outside (0, 180) or a non-positive orthographic height. `source` names the view for messages.
    Camera(const ViewSpec &view, int width, int height, const std::string &source = "view");

    Ray pixelRay(int i, int j) const { return rayAt(i + 0.5, j + 0.5); }
    // The ray through image-plane point (px, py) in pixel units (pixel centres at +0.5).
    Ray rayAt(double px, double py) const;

    const ViewSpec &view() const { return view_; }
    int width() const { return width_; }
    int height() const { return height_; }
    Vec3 eye() const { return view_.eye; }
    Vec3 forward() const { return forward_; }
    Vec3 right() const { return right_; }
    Vec3 up() const { return up_; }
    bool orthographic() const { return view_.projection == Projection::Orthographic; }
    // Half extents of the image plane at unit distance (perspective) or in world units (orthographic).
    double halfHeight() const { return halfHeight_; }
    double halfWidth() const { return halfWidth_; }

  private:
    ViewSpec view_;
    int width_, height_;
    Vec3 forward_, right_, up_;
    double halfHeight_, halfWidth_;
};

// Reads VIEW.json (SPEC section 3). Throws InputError naming the file and the bad key.
ViewSpec readViewFile(const std::string &path);
ViewSpec parseViewJson(const std::string &text, const std::string &source);

// The auto-framed view (no --view): looks at the box centre from +z with +y up (VTK's and ParaView's
// default camera), rotated by azimuth about the up axis and elevation about the right axis (as
// vtkCamera::Azimuth/Elevation), with a 30 degree field of view at a distance where the bounding
// sphere fills the image; zoom > 1 narrows the field of view (as vtkCamera::Zoom).
ViewSpec autoFrameView(const BBox &bounds, double azimuthDeg, double elevationDeg, double zoom, int width,
                       int height);

} // namespace tetscan

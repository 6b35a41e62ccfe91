// ScreenTriangle: a face projected to the screen, with its exact coverage rule and the plane equations
// that give, per pixel, the ray's depth and scalar at the crossing (paper, section 2: "the intersection
// of the ray shot from the pixel and spans that cover that pixel").
//
// Coverage is decided on the projected vertex positions with exact orientation signs and the perturbed
// (top-left) rule of exact_orient.h, so neighbouring faces, which share projected vertices bit for bit,
// are watertight at edges and vertices. Depth and scalar are interpolated with the same projected
// triangle's barycentric weights (perspective-correct), evaluated per pixel from the triangle's own
// vertices, so a crossing always lies on its face even for faces seen nearly edge-on, and a pixel's
// values do not depend on where a scanline or region starts.
#pragma once

#include "render/render_triangle.h"
#include "scene/camera.h"

#include <cstdint>

namespace tetscan {

// c + cu * u + cv * v, with u = 2 (i + 0.5) / W - 1 and v = 1 - 2 (j + 0.5) / H (SPEC section 3).
struct LinearForm {
    double c = 0, cu = 0, cv = 0;
    double at(double u, double v) const { return c + cu * u + cv * v; }
};

struct ScreenTriangle {
    double x[3], y[3];      // projected pixel coordinates (x right, y down; pixel centres at +0.5)
    int orientation = 0;    // exact sign of orient2d(x, y); 0 covers nothing
    int rowBegin = 0;       // candidate rows [rowBegin, rowEnd): every row whose centre line may be covered
    int rowEnd = 0;
    // Crossing depth from the pixel's 2D barycentric weights w_k (proportional to the edge functions, so they
    // are consistent with the coverage rule and stay in [0, 1] for a covered pixel):
    //   t = sum w_k tWeight[k] / sum w_k norm[k].
    // Perspective: norm = 1/z_k, tWeight = 1 (perspective-correct; t = z because the ray direction has unit
    // forward component). Orthographic: norm = 1, tWeight = z_k.
    double tWeight[3], norm[3];
    LinearForm fromSlope;   // ds/dt inside the tet the ray comes from (extrapolation to the eye)
    // The face's plane along the pixel ray (each a LinearForm in the pixel's u and v):
    //   scalar at depth t on the ray:  s = sBase + t * sPerT  (the face's linear field, for every face: for a
    //     face seen nearly edge-on, whose weights the rounding does not determine, the depth lands anywhere
    //     along the face but the scalar is still the field on the ray at that depth);
    //   depth of a triangle cut by the perspective near plane: t = tNum / tDen, clamped to [tLo, tHi] (its
    //     clip points project up to ~1e9 image widths away, where screen-space weights lose their precision).
    bool nearClipped = false;
    LinearForm tNum, tDen, sBase, sPerT;
    double tLo = 0, tHi = 0; // near-clipped: the depths of the clipped polygon, which bound tNum / tDen
    int32_t fromTet = kOutside, toTet = kOutside;
    double cellFrom = 0, cellTo = 0;
    uint32_t faceId = 0;

    // Whether the pixel centre (px, py) is covered, by the exact perturbed rule.
    bool covers(double px, double py) const;
    // The covered pixels [first, last] of row j within columns [colBegin, colEnd); false if none.
    bool rowSpan(int j, int colBegin, int colEnd, int &first, int &last) const;
};

// Projects faces for one camera: clips at the near plane (a face crossing it yields up to two screen
// triangles, a face behind the eye none) and sets up the linear forms.
class TriangleSetup {
  public:
    explicit TriangleSetup(const Camera &camera, double sceneRadius);
    // Writes 0, 1 or 2 screen triangles to `out` and returns how many.
    int setup(const RenderTriangle &tri, ScreenTriangle out[2]) const;

  private:
    // Camera-space depth along forward, and the projection of a point (in front of the near plane).
    double depth(Vec3 p) const { return dot(p - camera_.eye(), camera_.forward()); }
    void project(Vec3 p, double &px, double &py) const;
    const Camera &camera_;
    double nearDepth_; // the near plane's distance in front of the eye (0 for orthographic)
};

} // namespace tetscan

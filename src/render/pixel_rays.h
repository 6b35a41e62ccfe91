// PixelRays: the ray of every pixel-space point as exact doubles, and the exact 3D coverage predicates
// of the rasteriser on them.
//
// A point (px, py) of the image (x right, y down, pixel centres at i + 0.5; SPEC section 3) has u = 2 px / W - 1,
// v = 1 - 2 py / H and the ray
//   perspective:  origin eye,                  direction fw + u ru + v rv
//   orthographic: origin eye + u ru + v rv,    direction fw
// with fw, ru = right * halfWidth and rv = up * halfHeight the camera's doubles. Those doubles and the
// exact real u, v *define* the rays: every predicate below is exact on them and on the mesh's own vertex
// coordinates (scaled by W H, u and v are integers times the basis), so whether a ray passes left or right
// of an edge is decided in 3D without first rounding the edge's projection or the ray (issue 7: a face
// whose plane contains a ray projects, once rounded, to a sliver that covers it; exactly it is seen
// edge-on and covers nothing; and the centre ray of an odd-sized image is exactly fw).
//
// Edge function of the directed edge (a, b): the signed volume E_ab(p) = det[a - o, b - o, d] of the ray
// (o, d) through p, linear in (px, py): E = ea + eb px + ec py. A ray crosses triangle (a, b, c) in front of
// its origin iff E_ab, E_bc and E_ca all have the sign of the triangle's orientation, E_ab at the ray
// through c (Shewchuk's orient3d of eye, a, b, c in perspective). Shared edges are watertight because
// E_ba = -E_ab exactly.
//
// Ties (a ray exactly through an edge line) follow a symbolic perturbation of the point, p + (e, e^2) for
// an infinitesimal e > 0, the same for every face: a ray through a shared edge or vertex is covered by
// exactly the faces a slightly shifted ray would cross (the "top-left" rule of rasterisers).
#pragma once

#include "core/vec3.h"
#include "render/plane_depth.h"
#include "scene/camera.h"

namespace tetscan {

// An edge function in double with a bound on its rounding: |value(px, py) - exact| <= bound(px, py)
// (each coefficient's bound times the absolute value of its variable).
struct EdgeFunction {
    double a = 0, b = 0, c = 0;             // E(px, py) = a + b px + c py
    double boundA = 0, boundB = 0, boundC = 0;
};

class PixelRays {
  public:
    explicit PixelRays(const Camera &camera);

    bool orthographic() const { return basis_.orthographic; }
    // The rays' doubles (plane_depth.h).
    const RayBasis &basis() const { return basis_; }
    // Depth of a point along the camera's forward axis from the eye plane: the ray parameter of a point on
    // the ray (the direction's forward component is 1 in both projections).
    double depth(Vec3 p) const { return dot(p - basis_.eye, basis_.forward); }

    // The edge function of directed edge (a, b) in double, with its rounding bound.
    EdgeFunction edge(Vec3 a, Vec3 b) const;
    // A triangle's three edge functions, edge[k] = edge(p[k + 1], p[k + 2]) (indices mod 3), and its vertices'
    // depths, depth[k] = depth(p[k]), bit for bit the same as those calls: the per-vertex offsets from the eye
    // and their absolute values are computed once instead of once per edge they belong to (a face set-up's
    // work, once per face and frame).
    void triangleEdges(const Vec3 (&p)[3], EdgeFunction (&edge)[3], double (&depth)[3]) const;
    // Exact sign of E_ab at p + (e, e^2): -1 or +1, or 0 when the edge function vanishes identically
    // (a == b, an edge through the eye in perspective or along the view direction in orthographic).
    int perturbedEdgeSign(Vec3 a, Vec3 b, double px, double py) const;
    // Exact sign of the triangle's orientation, E_ab at the ray through c: 0 when the triangle is seen
    // exactly edge-on (its plane contains the eye, or the view direction in orthographic).
    int orientation(Vec3 a, Vec3 b, Vec3 c) const;
    // The ray parameter (depth) where the ray through (px, py) meets the plane of triangle (a, b, c), from
    // the exact numerator and denominator, each rounded once: for a face whose plane nearly contains the
    // ray, where barycentric weights in double do not determine the crossing. NaN if the ray is parallel.
    double planeDepth(Vec3 a, Vec3 b, Vec3 c, double px, double py) const;
    // The same depth in double with a bound on its error (|result - exact| <= bound), or NaN where the bound
    // derivation does not hold (numerator or denominator within half its rounding bound of 0): the cheap
    // first try for a face whose weights are ill-conditioned only because it is small and far away
    // (plane_depth.h, which also computes it four columns at a time with the same bits).
    double planeDepthInDouble(Vec3 a, Vec3 b, Vec3 c, double px, double py, double &bound) const;

  private:
    // The edge function's parts in double: E = F + u R + v U, each with the permanent that bounds its rounding.
    struct Parts {
        double f, r, u, pf, pr, pu;
    };
    Parts parts(Vec3 a, Vec3 b) const;
    EdgeFunction assemble(const Parts &p) const;
    RayBasis basis_;
    double twoOverWidth_, twoOverHeight_; // 2 / W and 2 / H, the edge functions' pixel scales
};

} // namespace tetscan

// The depth where a pixel's ray meets a face's plane, in double with a bound on its error: the crossing of a
// face whose barycentric weights the rounding does not determine (a small face far from the eye, whose edge
// functions det[a - o, b - o, d] cancel by the ratio of distance to size, or a face whose plane nearly
// contains the ray). The quotient n . (a - o) / n . d takes n from the face's own edges, so its rounding is
// relative to the face's size and the coordinates, not to the eye's distance.
//
// The parts that do not depend on the pixel are computed once per face (FacePlane); the per-pixel part is
// one template over the number type, so that a column alone (double) and four columns in SIMD lanes
// (span_crossings.cpp) run the same IEEE operations in the same order and give the same bits.
#pragma once

#include "core/vec3.h"

#include <cmath>

namespace tetscan {

// A camera's pixel rays as doubles (PixelRays, pixel_rays.h): pixel (px, py) has U = 2 px / W - 1,
// V = 1 - 2 py / H and the ray (eye, forward + U ru + V rv) in perspective, (eye + U ru + V rv, forward) in
// orthographic; the absolute values are the rounding bounds' inputs.
struct RayBasis {
    bool orthographic = false;
    Vec3 eye, forward, ru, rv;
    Vec3 absEye, absForward, absRu, absRv;
    double width = 0, height = 0;
};

// Rounding of the plane depth's numerator and denominator, in units of u = 2^-53 times the permanents below
// (forward error, per component i, N+ the permanent of the computed normal):
//   e1 = b - a, e2 = c - a: relative u each; n = e1 x e2: |n_i - N_i| <= 4 u N+_i.
//   perspective: w = a - eye (relative u), d = fw + U ru + V rv with U, V rounded (|d_i - D_i| <= 4 u D+_i,
//   D+_i = |fw_i| + |U ru_i| + |V rv_i|); the dot products then add 3 u of their terms:
//   |num - N.W| <= 9 u sum N+_i |w_i|, |den - N.D| <= 12 u sum N+_i D+_i.
//   orthographic: o = eye + U ru + V rv, w = a - o (|w_i - W_i| <= 4 u W+_i, W+_i = |a_i| + |eye_i| +
//   |U ru_i| + |V rv_i|), d = fw: |num - N.W| <= 12 u sum N+_i W+_i, |den - N.fw| <= 8 u sum N+_i |fw_i|.
// 16 u covers each (at most 12 needed, and the rounding of the bounds themselves).
constexpr double kPlaneUnitRoundoff = 0x1p-53;
constexpr double kPlaneRounding = 16 * kPlaneUnitRoundoff;

// What the plane depth needs of face (a, b, c) that does not depend on the pixel.
struct FacePlane {
    Vec3 n, np; // (b - a) x (c - a) and its permanent (|e1_y e2_z| + |e1_z e2_y|, ...)
    // Perspective: the numerator n . (a - eye), its bound and the bound's share of it (planeDepthAt's an).
    // Orthographic: the denominator n . fw, its bound and their ratio (ad).
    double fixed = 0, fixedBound = 0, fixedShare = 0;
    Vec3 a, absAEye; // orthographic: the vertex a and |a| + |eye| (the numerator's per-pixel inputs)
};

inline FacePlane facePlane(const RayBasis &r, Vec3 a, Vec3 b, Vec3 c) {
    FacePlane f;
    const Vec3 e1 = b - a, e2 = c - a;
    f.n = cross(e1, e2);
    const Vec3 a1 = absolute(e1), a2 = absolute(e2);
    f.np = {a1.y * a2.z + a1.z * a2.y, a1.z * a2.x + a1.x * a2.z, a1.x * a2.y + a1.y * a2.x};
    f.a = a;
    f.absAEye = absolute(a) + r.absEye;
    if (!r.orthographic) {
        const Vec3 w = a - r.eye;
        f.fixed = dot(f.n, w);
        f.fixedBound = kPlaneRounding * dot(f.np, absolute(w));
    } else {
        f.fixed = dot(f.n, r.forward);
        f.fixedBound = kPlaneRounding * dot(f.np, r.absForward);
    }
    f.fixedShare = f.fixedBound / std::fabs(f.fixed);
    return f;
}

// A pixel's U = 2 px / W - 1 and V = 1 - 2 py / H as the plane depth rounds them.
inline double planeU(double px, double width) { return (2 * px - width) / width; }
inline double planeV(double py, double height) { return (height - 2 * py) / height; }

// The plane depth at the pixel whose planeU, planeV are U, V, and the relative sizes an, ad of the numerator's
// and denominator's bounds. With an, ad both at most 1/2 the depth is within `bound` = (2 an + 2 ad + 2 u) |t| of the exact one (the quotient's own rounding included); where
// they are not (or the quotient is not finite) the caller takes the exact depth. `Ops` gives T's absolute
// value, Ops::abs (fabs for double, a sign mask for lanes), and a double in every lane, Ops::all.
// (Always inlined: on SIMD lanes no vector crosses a call, so GCC's psABI note on passing them does not apply.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <class T, class Ops>
[[gnu::always_inline]] inline T planeDepthAt(const RayBasis &r, const FacePlane &f, T U, T V, T &bound, T &an, T &ad) {
    const auto abs = [](T x) { return Ops::abs(x); };
    const T absU = abs(U), absV = abs(V);
    // side = ru U + rv V and its bound's sideAbs = |ru| |U| + |rv| |V|, per component.
    const T sx = r.ru.x * U + r.rv.x * V, sy = r.ru.y * U + r.rv.y * V, sz = r.ru.z * U + r.rv.z * V;
    const T ax = r.absRu.x * absU + r.absRv.x * absV, ay = r.absRu.y * absU + r.absRv.y * absV,
            az = r.absRu.z * absU + r.absRv.z * absV;
    // an = |num|'s bound / |num|, ad likewise; the pixel-independent one is the face's (FacePlane::fixedShare,
    // the same quotient taken once).
    T num, den;
    if (!r.orthographic) {
        num = Ops::all(f.fixed);
        den = f.n.x * (r.forward.x + sx) + f.n.y * (r.forward.y + sy) + f.n.z * (r.forward.z + sz);
        const T boundDen = kPlaneRounding * (f.np.x * (r.absForward.x + ax) + f.np.y * (r.absForward.y + ay) +
                                             f.np.z * (r.absForward.z + az));
        an = Ops::all(f.fixedShare);
        ad = boundDen / abs(den);
    } else {
        num = f.n.x * (f.a.x - (r.eye.x + sx)) + f.n.y * (f.a.y - (r.eye.y + sy)) + f.n.z * (f.a.z - (r.eye.z + sz));
        const T boundNum = kPlaneRounding * (f.np.x * (f.absAEye.x + ax) + f.np.y * (f.absAEye.y + ay) +
                                             f.np.z * (f.absAEye.z + az));
        den = Ops::all(f.fixed);
        an = boundNum / abs(num);
        ad = Ops::all(f.fixedShare);
    }
    const T t = num / den;
    bound = (2 * an + 2 * ad + 2 * kPlaneUnitRoundoff) * abs(t);
    return t;
}
#pragma GCC diagnostic pop

// Ops for one column in double.
struct ScalarOps {
    static double abs(double x) { return std::fabs(x); }
    static double all(double x) { return x; }
};

} // namespace tetscan

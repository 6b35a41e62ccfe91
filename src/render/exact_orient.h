// Exact 2D orientation and the perturbed coverage rule of the rasteriser.
//
// orient2d(a, b, c) = (bx - ax)(cy - ay) - (by - ay)(cx - ax), with its sign computed exactly
// (Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997:
// a floating-point filter with his error bound, then exact expansion arithmetic when the filter fails).
//
// Coverage rule (the rasteriser's "top-left" rule, in the form of a symbolic perturbation): a sample point
// p exactly on an edge line is treated as the point p + (e, e^2) for an infinitesimal e > 0. Every
// triangle sees the same perturbed point, so a ray through a shared edge or a shared vertex is covered
// by exactly the triangles that a slightly shifted ray would cross: never lost, never doubled.
#pragma once

namespace tetscan {

// Sign (-1, 0, +1) of orient2d(a, b, c), exact for any finite doubles whose products do not overflow.
int orient2dSign(double ax, double ay, double bx, double by, double cx, double cy);

// Sign of orient2d(a, b, p + (e, e^2)) for infinitesimal e > 0: never 0 unless a == b.
inline int perturbedEdgeSign(double ax, double ay, double bx, double by, double px, double py) {
    int s = orient2dSign(ax, ay, bx, by, px, py);
    if (s != 0) return s;
    // d/dpx orient2d = -(by - ay), d/dpy = (bx - ax); comparisons of doubles are exact.
    if (ay != by) return ay > by ? 1 : -1;
    if (bx != ax) return bx > ax ? 1 : -1;
    return 0;
}

} // namespace tetscan

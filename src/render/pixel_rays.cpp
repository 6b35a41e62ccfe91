#include "render/pixel_rays.h"

#include "render/exact_expansion.h"

#include <array>
#include <cmath>

namespace tetscan {

namespace {

// Rounding bound of an edge function or orientation evaluated in double, relative to its permanent M (the
// same expression with every term replaced by its absolute value). Along the longest chain: a coordinate
// difference, the cross product (two rounded factors, a product, a difference), a dot product (a product
// and two sums), assembling a = F - R + U and b = R (2 / W) (two operations), then the evaluation
// (a + c py) + b px (two products, two sums): each rounding adds at most u = 2^-53 times M to first order,
// 14u in all; 24u covers the second-order terms and the rounding of M itself. No overflow is possible for
// the coordinates the mesh reader accepts.
constexpr double kUnitRoundoff = 1.1102230246251565e-16;
constexpr double kEdgeRounding = 24 * kUnitRoundoff;

// The permanent of a cross product from its factors' absolute values: |p_y q_z| + |p_z q_y|, ... (an upper
// bound on each component's size).
Vec3 crossPermanentOfAbsolute(Vec3 a, Vec3 b) {
    return {a.y * b.z + a.z * b.y, a.z * b.x + a.x * b.z, a.x * b.y + a.y * b.x};
}
Vec3 crossPermanent(Vec3 p, Vec3 q) { return crossPermanentOfAbsolute(absolute(p), absolute(q)); }

template <int N>
using ExactVec = std::array<Expansion<N>, 3>;

ExactVec<2> exactDifference(Vec3 a, Vec3 b) {
    return {exactDiff(a.x, b.x), exactDiff(a.y, b.y), exactDiff(a.z, b.z)};
}
ExactVec<1> exactVec(Vec3 a) { return {exactValue(a.x), exactValue(a.y), exactValue(a.z)}; }

template <int N, int M>
ExactVec<4 * N * M> cross(const ExactVec<N> &p, const ExactVec<M> &q) {
    return {p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]};
}

template <int N, int M>
Expansion<6 * N * M> dot(const ExactVec<N> &p, const ExactVec<M> &q) {
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
}

// Exact perturbed sign of W H E = W H F + (2 px - W) H R + (H - 2 py) W U at (px + e, py + e^2): the
// scaling by W H > 0 makes every factor an exact double (2 px is an integer, W and H at most 65536).
template <int A, int B, int C>
int perturbedSign(const Expansion<A> &f, const Expansion<B> &r, const Expansion<C> &u, double px, double py,
                  double width, double height) {
    const int s = sign(scale(f, width * height) + scale(r, (2 * px - width) * height) + scale(u, (height - 2 * py) * width));
    if (s != 0) return s;
    // d/dpx = 2 H R, d/dpy = -2 W U.
    const int sr = sign(r);
    return sr != 0 ? sr : -sign(u);
}

// The value of an expansion rounded to double: its terms summed from the smallest, which is within one
// rounding of the exact value (the terms do not overlap).
template <int N>
double approximate(const Expansion<N> &e) {
    double sum = 0;
    for (int i = 0; i < e.size; ++i) sum += e.term[i];
    return sum;
}

} // namespace

namespace {

RayBasis basisOf(const Camera &camera) {
    RayBasis r;
    r.orthographic = camera.orthographic();
    r.eye = camera.eye();
    r.forward = camera.forward();
    r.ru = camera.right() * camera.halfWidth();
    r.rv = camera.up() * camera.halfHeight();
    r.absEye = absolute(r.eye);
    r.absForward = absolute(r.forward);
    r.absRu = absolute(r.ru);
    r.absRv = absolute(r.rv);
    r.width = camera.width();
    r.height = camera.height();
    return r;
}

} // namespace

PixelRays::PixelRays(const Camera &camera)
    : basis_(basisOf(camera)), twoOverWidth_(2.0 / basis_.width), twoOverHeight_(2.0 / basis_.height) {}

// Perspective: det[a - eye, b - eye, fw + u ru + v rv] = n . fw + u n . ru + v n . rv, n = (a - eye) x (b - eye).
// Orthographic: det[a - o, b - a, fw] = (a - o) . m, m = (b - a) x fw, o = eye + u ru + v rv:
//   (a - eye) . m - u ru . m - v rv . m.
PixelRays::Parts PixelRays::parts(Vec3 a, Vec3 b) const {
    Parts p;
    if (!basis_.orthographic) {
        const Vec3 d1 = a - basis_.eye, d2 = b - basis_.eye;
        const Vec3 n = cross(d1, d2), np = crossPermanent(d1, d2);
        p.f = dot(n, basis_.forward), p.r = dot(n, basis_.ru), p.u = dot(n, basis_.rv);
        p.pf = dot(np, basis_.absForward), p.pr = dot(np, basis_.absRu), p.pu = dot(np, basis_.absRv);
    } else {
        const Vec3 q = b - a, d = a - basis_.eye;
        const Vec3 m = cross(q, basis_.forward), mp = crossPermanent(q, basis_.forward);
        p.f = dot(d, m), p.r = -dot(basis_.ru, m), p.u = -dot(basis_.rv, m);
        p.pf = dot(absolute(d), mp), p.pr = dot(basis_.absRu, mp), p.pu = dot(basis_.absRv, mp);
    }
    return p;
}

EdgeFunction PixelRays::assemble(const Parts &p) const {
    // E = F + (2 px / W - 1) R + (1 - 2 py / H) U = (F - R + U) + px (2 R / W) + py (-2 U / H).
    EdgeFunction e;
    e.a = p.f - p.r + p.u;
    e.b = p.r * twoOverWidth_;
    e.c = -p.u * twoOverHeight_;
    e.boundA = kEdgeRounding * (p.pf + p.pr + p.pu);
    e.boundB = kEdgeRounding * p.pr * twoOverWidth_;
    e.boundC = kEdgeRounding * p.pu * twoOverHeight_;
    return e;
}

EdgeFunction PixelRays::edge(Vec3 a, Vec3 b) const { return assemble(parts(a, b)); }

void PixelRays::triangleEdges(const Vec3 (&p)[3], EdgeFunction (&edge)[3], double (&depth)[3]) const {
    // parts() term for term (the same operations on the same doubles, so the same bits), with each vertex's
    // offset w = p - eye (both parts' a - eye and b - eye in perspective, a - eye in orthographic, and
    // depth()'s) and its absolute value taken once.
    Vec3 w[3], wAbs[3];
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
        w[k] = p[k] - basis_.eye;
        wAbs[k] = absolute(w[k]);
        depth[k] = dot(w[k], basis_.forward);
    }
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
        const int from = k == 2 ? 0 : k + 1, to = k == 0 ? 2 : k - 1; // (k + 1) % 3, (k + 2) % 3
        Parts q;
        if (!basis_.orthographic) {
            const Vec3 n = cross(w[from], w[to]), np = crossPermanentOfAbsolute(wAbs[from], wAbs[to]);
            q.f = dot(n, basis_.forward), q.r = dot(n, basis_.ru), q.u = dot(n, basis_.rv);
            q.pf = dot(np, basis_.absForward), q.pr = dot(np, basis_.absRu), q.pu = dot(np, basis_.absRv);
        } else {
            const Vec3 d = p[to] - p[from];
            const Vec3 m = cross(d, basis_.forward), mp = crossPermanentOfAbsolute(absolute(d), basis_.absForward);
            q.f = dot(w[from], m), q.r = -dot(basis_.ru, m), q.u = -dot(basis_.rv, m);
            q.pf = dot(wAbs[from], mp), q.pr = dot(basis_.absRu, mp), q.pu = dot(basis_.absRv, mp);
        }
        edge[k] = assemble(q);
    }
}

int PixelRays::perturbedEdgeSign(Vec3 a, Vec3 b, double px, double py) const {
    const ExactVec<1> fw = exactVec(basis_.forward), ru = exactVec(basis_.ru), rv = exactVec(basis_.rv);
    if (!basis_.orthographic) {
        const ExactVec<16> n = cross(exactDifference(a, basis_.eye), exactDifference(b, basis_.eye));
        return perturbedSign(dot(n, fw), dot(n, ru), dot(n, rv), px, py, basis_.width, basis_.height);
    }
    const ExactVec<8> m = cross(exactDifference(b, a), fw);
    return perturbedSign(dot(exactDifference(a, basis_.eye), m), -dot(ru, m), -dot(rv, m), px, py, basis_.width, basis_.height);
}

double PixelRays::planeDepth(Vec3 a, Vec3 b, Vec3 c, double px, double py) const {
    // n . (a - o) / n . d with n = (b - a) x (c - a), scaled by W H so that u and v are integers times W, H:
    //   perspective  (o = eye, d = fw + u ru + v rv): W H n.(a - eye) / (W H n.fw + (2px - W) H n.ru + (H - 2py) W n.rv)
    //   orthographic (o = eye + u ru + v rv, d = fw): (W H n.(a - eye) - (2px - W) H n.ru - (H - 2py) W n.rv) / W H n.fw
    const ExactVec<16> n = cross(exactDifference(b, a), exactDifference(c, a));
    const ExactVec<1> fw = exactVec(basis_.forward), ru = exactVec(basis_.ru), rv = exactVec(basis_.rv);
    const double wh = basis_.width * basis_.height, x = (2 * px - basis_.width) * basis_.height, y = (basis_.height - 2 * py) * basis_.width;
    const auto toFace = scale(dot(n, exactDifference(a, basis_.eye)), wh);
    const auto along = scale(dot(n, fw), wh);
    const auto side = scale(dot(n, ru), x) + scale(dot(n, rv), y);
    if (!basis_.orthographic) return approximate(toFace) / approximate(along + side);
    return approximate(toFace - side) / approximate(along);
}

double PixelRays::planeDepthInDouble(Vec3 a, Vec3 b, Vec3 c, double px, double py, double &bound) const {
    double an, ad, b0;
    const double t = planeDepthAt<double, ScalarOps>(basis_, facePlane(basis_, a, b, c), planeU(px, basis_.width),
                                                     planeV(py, basis_.height), b0, an, ad);
    if (!(an <= 0.5 && ad <= 0.5) || !std::isfinite(b0)) return NAN; // also NaN and zero quotients: the exact path decides
    bound = b0;
    return t;
}

int PixelRays::orientation(Vec3 a, Vec3 b, Vec3 c) const {
    // Filter in double (the same bound as the edge functions), exact when it cannot decide.
    double value, bound;
    if (!basis_.orthographic) {
        const Vec3 p = a - basis_.eye, q = b - basis_.eye, r = c - basis_.eye;
        value = dot(cross(p, q), r);
        bound = kEdgeRounding * dot(crossPermanent(p, q), absolute(r));
    } else {
        const Vec3 q = b - a, r = a - c;
        value = dot(r, cross(q, basis_.forward));
        bound = kEdgeRounding * dot(absolute(r), crossPermanent(q, basis_.forward));
    }
    if (value > bound) return 1;
    if (value < -bound) return -1;
    if (!basis_.orthographic) {
        const ExactVec<16> n = cross(exactDifference(a, basis_.eye), exactDifference(b, basis_.eye));
        return sign(dot(n, exactDifference(c, basis_.eye)));
    }
    return sign(dot(exactDifference(a, c), cross(exactDifference(b, a), exactVec(basis_.forward))));
}

} // namespace tetscan

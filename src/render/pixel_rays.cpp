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
// planeDepthInDouble's rounding factor, derived there (at most 12 units needed).
constexpr double kPlaneRounding = 16 * kUnitRoundoff;

Vec3 absolute(Vec3 v) { return {std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}; }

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

PixelRays::PixelRays(const Camera &camera)
    : orthographic_(camera.orthographic()), eye_(camera.eye()), forward_(camera.forward()),
      ru_(camera.right() * camera.halfWidth()), rv_(camera.up() * camera.halfHeight()), absForward_(absolute(forward_)),
      absRu_(absolute(ru_)), absRv_(absolute(rv_)), width_(camera.width()), height_(camera.height()),
      twoOverWidth_(2.0 / width_), twoOverHeight_(2.0 / height_) {}

// Perspective: det[a - eye, b - eye, fw + u ru + v rv] = n . fw + u n . ru + v n . rv, n = (a - eye) x (b - eye).
// Orthographic: det[a - o, b - a, fw] = (a - o) . m, m = (b - a) x fw, o = eye + u ru + v rv:
//   (a - eye) . m - u ru . m - v rv . m.
PixelRays::Parts PixelRays::parts(Vec3 a, Vec3 b) const {
    Parts p;
    if (!orthographic_) {
        const Vec3 d1 = a - eye_, d2 = b - eye_;
        const Vec3 n = cross(d1, d2), np = crossPermanent(d1, d2);
        p.f = dot(n, forward_), p.r = dot(n, ru_), p.u = dot(n, rv_);
        p.pf = dot(np, absForward_), p.pr = dot(np, absRu_), p.pu = dot(np, absRv_);
    } else {
        const Vec3 q = b - a, d = a - eye_;
        const Vec3 m = cross(q, forward_), mp = crossPermanent(q, forward_);
        p.f = dot(d, m), p.r = -dot(ru_, m), p.u = -dot(rv_, m);
        p.pf = dot(absolute(d), mp), p.pr = dot(absRu_, mp), p.pu = dot(absRv_, mp);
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
        w[k] = p[k] - eye_;
        wAbs[k] = absolute(w[k]);
        depth[k] = dot(w[k], forward_);
    }
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
        const int from = k == 2 ? 0 : k + 1, to = k == 0 ? 2 : k - 1; // (k + 1) % 3, (k + 2) % 3
        Parts q;
        if (!orthographic_) {
            const Vec3 n = cross(w[from], w[to]), np = crossPermanentOfAbsolute(wAbs[from], wAbs[to]);
            q.f = dot(n, forward_), q.r = dot(n, ru_), q.u = dot(n, rv_);
            q.pf = dot(np, absForward_), q.pr = dot(np, absRu_), q.pu = dot(np, absRv_);
        } else {
            const Vec3 d = p[to] - p[from];
            const Vec3 m = cross(d, forward_), mp = crossPermanentOfAbsolute(absolute(d), absForward_);
            q.f = dot(w[from], m), q.r = -dot(ru_, m), q.u = -dot(rv_, m);
            q.pf = dot(wAbs[from], mp), q.pr = dot(absRu_, mp), q.pu = dot(absRv_, mp);
        }
        edge[k] = assemble(q);
    }
}

int PixelRays::perturbedEdgeSign(Vec3 a, Vec3 b, double px, double py) const {
    const ExactVec<1> fw = exactVec(forward_), ru = exactVec(ru_), rv = exactVec(rv_);
    if (!orthographic_) {
        const ExactVec<16> n = cross(exactDifference(a, eye_), exactDifference(b, eye_));
        return perturbedSign(dot(n, fw), dot(n, ru), dot(n, rv), px, py, width_, height_);
    }
    const ExactVec<8> m = cross(exactDifference(b, a), fw);
    return perturbedSign(dot(exactDifference(a, eye_), m), -dot(ru, m), -dot(rv, m), px, py, width_, height_);
}

double PixelRays::planeDepth(Vec3 a, Vec3 b, Vec3 c, double px, double py) const {
    // n . (a - o) / n . d with n = (b - a) x (c - a), scaled by W H so that u and v are integers times W, H:
    //   perspective  (o = eye, d = fw + u ru + v rv): W H n.(a - eye) / (W H n.fw + (2px - W) H n.ru + (H - 2py) W n.rv)
    //   orthographic (o = eye + u ru + v rv, d = fw): (W H n.(a - eye) - (2px - W) H n.ru - (H - 2py) W n.rv) / W H n.fw
    const ExactVec<16> n = cross(exactDifference(b, a), exactDifference(c, a));
    const ExactVec<1> fw = exactVec(forward_), ru = exactVec(ru_), rv = exactVec(rv_);
    const double wh = width_ * height_, x = (2 * px - width_) * height_, y = (height_ - 2 * py) * width_;
    const auto toFace = scale(dot(n, exactDifference(a, eye_)), wh);
    const auto along = scale(dot(n, fw), wh);
    const auto side = scale(dot(n, ru), x) + scale(dot(n, rv), y);
    if (!orthographic_) return approximate(toFace) / approximate(along + side);
    return approximate(toFace - side) / approximate(along);
}

double PixelRays::planeDepthInDouble(Vec3 a, Vec3 b, Vec3 c, double px, double py, double &bound) const {
    // The same quotient n . (a - o) / n . d in double, with n from the face's own edges: its rounding is
    // relative to the face's size and the coordinates, not to the eye's distance (what makes a small face far
    // away ill-conditioned for the barycentric weights, whose edge functions cancel in det[a - o, b - o, d]).
    // Forward error, u = 2^-53, per component i, N+ the cross product's permanent of the computed edges:
    //   e1 = b - a, e2 = c - a: relative u each; n = e1 x e2: |n_i - N_i| <= 4 u N+_i.
    //   perspective: w = a - eye (relative u), d = fw + U ru + V rv with U, V rounded (|d_i - D_i| <= 4 u D+_i,
    //   D+_i = |fw_i| + |U ru_i| + |V rv_i|); the dot products then add 3 u of their terms:
    //   |num - N.W| <= 9 u sum N+_i |w_i|, |den - N.D| <= 12 u sum N+_i D+_i.
    //   orthographic: o = eye + U ru + V rv, w = a - o (|w_i - W_i| <= 4 u W+_i, W+_i = |a_i| + |eye_i| +
    //   |U ru_i| + |V rv_i|), d = fw: |num - N.W| <= 12 u sum N+_i W+_i, |den - N.fw| <= 8 u sum N+_i |fw_i|.
    // 16 u covers each (and the rounding of the bounds themselves). With an = bn / |num|, ad = bd / |den| both
    // at most 1/2, |t - T| <= (2 an + 2 ad + 2 u) |t| (the quotient's own rounding included).
    const Vec3 e1 = b - a, e2 = c - a;
    const Vec3 n = cross(e1, e2), np = crossPermanent(e1, e2);
    const double U = (2 * px - width_) / width_, V = (height_ - 2 * py) / height_;
    const Vec3 side = ru_ * U + rv_ * V;
    const Vec3 sideAbs = absRu_ * std::fabs(U) + absRv_ * std::fabs(V);
    double num, den, boundNum, boundDen;
    if (!orthographic_) {
        const Vec3 w = a - eye_, d = forward_ + side;
        num = dot(n, w), den = dot(n, d);
        boundNum = kPlaneRounding * dot(np, absolute(w));
        boundDen = kPlaneRounding * dot(np, absForward_ + sideAbs);
    } else {
        const Vec3 w = a - (eye_ + side);
        num = dot(n, w), den = dot(n, forward_);
        boundNum = kPlaneRounding * dot(np, absolute(a) + absolute(eye_) + sideAbs);
        boundDen = kPlaneRounding * dot(np, absForward_);
    }
    const double an = boundNum / std::fabs(num), ad = boundDen / std::fabs(den);
    if (!(an <= 0.5 && ad <= 0.5)) return NAN; // also NaN and zero quotients: the exact path decides
    const double t = num / den;
    bound = (2 * an + 2 * ad + 2 * kUnitRoundoff) * std::fabs(t);
    return std::isfinite(bound) ? t : NAN;
}

int PixelRays::orientation(Vec3 a, Vec3 b, Vec3 c) const {
    // Filter in double (the same bound as the edge functions), exact when it cannot decide.
    double value, bound;
    if (!orthographic_) {
        const Vec3 p = a - eye_, q = b - eye_, r = c - eye_;
        value = dot(cross(p, q), r);
        bound = kEdgeRounding * dot(crossPermanent(p, q), absolute(r));
    } else {
        const Vec3 q = b - a, r = a - c;
        value = dot(r, cross(q, forward_));
        bound = kEdgeRounding * dot(absolute(r), crossPermanent(q, forward_));
    }
    if (value > bound) return 1;
    if (value < -bound) return -1;
    if (!orthographic_) {
        const ExactVec<16> n = cross(exactDifference(a, eye_), exactDifference(b, eye_));
        return sign(dot(n, exactDifference(c, eye_)));
    }
    return sign(dot(exactDifference(a, c), cross(exactDifference(b, a), exactVec(forward_))));
}

} // namespace tetscan

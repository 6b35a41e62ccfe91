// The exact path of a pixel's own ray (docs/fuzzing.md, "The exact ray"): the ray production promises to
// integrate, traced through every tetrahedron in exact rational arithmetic (CGAL::Exact_rational), for the
// render check (fuzz_render_check.h).
//
// Production decides coverage exactly on the camera's doubles (docs/design.md, "Watertight coverage"): the ray
// of pixel point (px, py) is (eye, fw + U ru + V rv) in perspective and (eye + U ru + V rv, fw) in orthographic,
// with U = 2 px / W - 1, V = 1 - 2 py / H exact and fw, ru = right * halfWidth, rv = up * halfHeight the stored
// doubles, and where that ray meets an edge or a vertex or lies in a face plane (a tie), it is the ray of the
// point (px + e, py + e^2) for an infinitesimal e > 0. So is this path: each tet's barycentric weights along the
// ray are affine in the ray parameter with coefficients that are polynomials in e, every sign and comparison is
// decided for e -> 0+ (the sign of the first non-zero coefficient), and the chords are the limits. Production's
// crossings are this path's (its depths within rounding), so its value must be this path's integral to within the
// tolerance, at ties too, however nearly parallel to a face the ray runs. The oracle's double clip cannot give that
// there: a ray within rounding of a face or an edge may switch tets anywhere along it.
#pragma once

#include "core/image.h"
#include "fuzz/fuzz_checks.h"
#include "oracle/oracle_integrator.h"
#include "oracle/oracle_renderer.h"
#include "scene/scene.h"

#include <CGAL/Exact_rational.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace tetscan {

struct FuzzExactPath {
    Ray ray;                           // the ray in double (its direction rounded), for lengths and mixtures
    std::vector<OracleSegment> chords; // front to back, depths and scalars rounded once from the exact limits
    bool tie = false; // the unperturbed ray meets an edge or a vertex, lies in a face plane, or starts on a face
    std::array<double, 4> rgba{}; // its integral, rounded to float like an image
};

namespace fuzz_exact {

using Q = CGAL::Exact_rational;
using QVec = std::array<Q, 3>;

inline QVec qvec(Vec3 p) { return {Q(p.x), Q(p.y), Q(p.z)}; }
inline QVec sub(const QVec &a, const QVec &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline QVec add(const QVec &a, const QVec &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline QVec scale(const Q &s, const QVec &a) { return {s * a[0], s * a[1], s * a[2]}; }
inline Q dot(const QVec &a, const QVec &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline QVec cross(const QVec &a, const QVec &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// A polynomial in the perturbation e, c[0] + c[1] e + ... (degree at most 4 here: products of two of degree 2),
// signed for e -> 0+.
struct EPoly {
    std::array<Q, 5> c{};
};
inline EPoly operator-(const EPoly &a, const EPoly &b) {
    EPoly r;
    for (size_t i = 0; i < 5; ++i) r.c[i] = a.c[i] - b.c[i];
    return r;
}
inline EPoly operator*(const EPoly &a, const EPoly &b) {
    EPoly r;
    for (size_t i = 0; i < 5; ++i)
        for (size_t j = 0; i + j < 5; ++j) r.c[i + j] += a.c[i] * b.c[j];
    return r;
}
inline int sign(const EPoly &a) {
    for (const Q &x : a.c)
        if (x != 0) return x > 0 ? 1 : -1;
    return 0;
}
// n . (v0 + e v1 + e^2 v2).
inline EPoly dotE(const QVec &n, const std::array<QVec, 3> &v) {
    EPoly r;
    for (size_t i = 0; i < 3; ++i) r.c[i] = dot(n, v[i]);
    return r;
}

} // namespace fuzz_exact

// The exact path of pixel (i, j) of the scene's camera through the scene's mesh (tets of either orientation),
// perturbed as production perturbs a tie, integrated with the oracle's integrator. Fails the check (fuzzFail) if
// two chords overlap, which tets that tile space cannot give.
inline FuzzExactPath fuzzExactPath(const Scene &scene, int i, int j) {
    using namespace fuzz_exact;
    const Camera &camera = *scene.camera;
    const Q u = Q(2 * i + 1) / Q(camera.width()) - 1, v = 1 - Q(2 * j + 1) / Q(camera.height());
    const QVec fw = qvec(camera.forward()), ru = qvec(camera.right() * camera.halfWidth()),
               rv = qvec(camera.up() * camera.halfHeight()), eye = qvec(camera.eye());
    const QVec offset = add(scale(u, ru), scale(v, rv));
    // The perturbed point (px + e, py + e^2) moves U by 2 e / W and V by -2 e^2 / H.
    const QVec shiftU = scale(Q(2) / Q(camera.width()), ru), shiftV = scale(Q(-2) / Q(camera.height()), rv);
    const QVec zero{Q(0), Q(0), Q(0)};
    // The ray's origin and direction as polynomials in e: {value, e coefficient, e^2 coefficient}.
    const std::array<QVec, 3> origin = camera.orthographic() ? std::array<QVec, 3>{add(eye, offset), shiftU, shiftV}
                                                              : std::array<QVec, 3>{eye, zero, zero};
    const std::array<QVec, 3> direction = camera.orthographic() ? std::array<QVec, 3>{fw, zero, zero}
                                                                 : std::array<QVec, 3>{add(fw, offset), shiftU, shiftV};

    FuzzExactPath path;
    path.ray = {{CGAL::to_double(origin[0][0]), CGAL::to_double(origin[0][1]), CGAL::to_double(origin[0][2])},
                {CGAL::to_double(direction[0][0]), CGAL::to_double(direction[0][1]), CGAL::to_double(direction[0][2])}};
    const TetMesh &mesh = scene.mesh;
    const bool cellData = scene.scalar.association == FieldAssociation::Cell;
    struct Chord {
        Q tEnter, tExit, sEnter, sExit;
        Index tet;
    };
    std::vector<Chord> chords;
    for (Index t = 0; t < Index(mesh.tets.size()); ++t) {
        const std::array<Index, 4> &tet = mesh.tets[size_t(t)];
        std::array<QVec, 4> p;
        for (int k = 0; k < 4; ++k) p[size_t(k)] = qvec(mesh.position(tet[size_t(k)]));
        // Barycentric weight k along the ray: (alpha_k + beta_k t) / volume, with the plane of the face
        // opposite vertex k oriented towards that vertex (volume: six times the tet's, the same for every k);
        // alpha_k and beta_k are polynomials in e.
        const Q volume = CGAL::abs(dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])));
        if (volume == 0) continue; // a flat tet holds no chord (a mesh valid by construction has none)
        std::array<EPoly, 4> alpha, beta;
        for (int k = 0; k < 4; ++k) {
            const QVec &a = p[size_t((k + 1) % 4)], &b = p[size_t((k + 2) % 4)], &c = p[size_t((k + 3) % 4)];
            QVec n = cross(sub(b, a), sub(c, a));
            if (dot(n, sub(p[size_t(k)], a)) < 0) n = scale(Q(-1), n);
            alpha[size_t(k)] = dotE(n, {sub(origin[0], a), origin[1], origin[2]});
            beta[size_t(k)] = dotE(n, direction);
        }
        // The unperturbed ray's tie: its closed chord is not empty, and it lies in a face plane, touches the tet at
        // one point, enters or leaves through an edge or a vertex (two or more weights vanish there), or starts on
        // the tet's boundary.
        {
            Q lo0 = 0, hi0 = 0;
            bool bounded = false, empty = false, inPlane = false;
            for (int k = 0; k < 4 && !empty; ++k) {
                const Q &al = alpha[size_t(k)].c[0], &be = beta[size_t(k)].c[0];
                if (be == 0) {
                    empty = al < 0;
                    inPlane = inPlane || al == 0;
                    continue;
                }
                const Q root = -al / be;
                if (be > 0) lo0 = std::max(lo0, root);
                else if (!bounded || root < hi0) hi0 = root, bounded = true;
            }
            if (!empty && bounded && lo0 <= hi0) {
                int atEntry = 0, atExit = 0;
                for (int k = 0; k < 4; ++k) {
                    atEntry += alpha[size_t(k)].c[0] + beta[size_t(k)].c[0] * lo0 == 0;
                    atExit += alpha[size_t(k)].c[0] + beta[size_t(k)].c[0] * hi0 == 0;
                }
                path.tie = path.tie || inPlane || lo0 == hi0 || atEntry > 1 || atExit > 1 || (lo0 == 0 && atEntry > 0);
            }
        }
        // The perturbed chord: t >= 0 with every weight >= 0. A bound is 0 (k = -1) or the root -alpha_k / beta_k
        // of weight k; rootSign and compare decide for e -> 0+.
        auto rootSign = [&](int k) { return k < 0 ? 0 : -sign(alpha[size_t(k)]) * sign(beta[size_t(k)]); };
        auto compare = [&](int a, int b) { // sign of bound a - bound b
            if (a < 0) return -rootSign(b);
            if (b < 0) return rootSign(a);
            return sign(alpha[size_t(b)] * beta[size_t(a)] - alpha[size_t(a)] * beta[size_t(b)]) *
                   sign(beta[size_t(a)]) * sign(beta[size_t(b)]);
        };
        int lo = -1, hi = -2; // hi = -2: no upper bound yet
        bool empty = false;
        for (int k = 0; k < 4 && !empty; ++k) {
            const int b = sign(beta[size_t(k)]);
            if (b == 0) {
                empty = sign(alpha[size_t(k)]) < 0; // never both 0: ru, rv and fw span space
                continue;
            }
            if (b > 0 && compare(k, lo) > 0) lo = k;
            if (b < 0 && (hi == -2 || compare(k, hi) < 0)) hi = k;
        }
        if (empty || hi == -2 || compare(hi, lo) <= 0) continue; // a bounded tet: some beta is negative
        auto limitOf = [&](int k) -> Q { // the bound's value at e = 0 (finite: the chord lies in a bounded tet)
            if (k < 0) return Q(0);
            const EPoly &al = alpha[size_t(k)], &be = beta[size_t(k)];
            size_t m = 0;
            while (be.c[m] == 0) ++m;
            for (size_t l = 0; l < m; ++l)
                if (al.c[l] != 0) fuzzFail("render", "an exact chord bound has no finite limit");
            return Q(-al.c[m] / be.c[m]);
        };
        const Q tLo = limitOf(lo), tHi = limitOf(hi);
        if (!(tHi > tLo)) continue; // a chord of the perturbed ray that vanishes in the limit adds nothing
        auto scalarAt = [&](const Q &at) {
            if (cellData) return Q(scene.scalar.values[size_t(t)]);
            Q s = 0;
            for (int k = 0; k < 4; ++k)
                s += (alpha[size_t(k)].c[0] + beta[size_t(k)].c[0] * at) / volume *
                     Q(scene.scalar.values[size_t(tet[size_t(k)])]);
            return s;
        };
        chords.push_back({tLo, tHi, scalarAt(tLo), scalarAt(tHi), t});
    }
    std::sort(chords.begin(), chords.end(), [](const Chord &a, const Chord &b) { return a.tEnter < b.tEnter; });
    for (const Chord &c : chords)
        path.chords.push_back({c.tet, CGAL::to_double(c.tEnter), CGAL::to_double(c.tExit), CGAL::to_double(c.sEnter),
                               CGAL::to_double(c.sExit)});
    for (size_t k = 1; k < chords.size(); ++k)
        if (chords[k].tEnter < chords[k - 1].tExit)
            fuzzFail("render", "the exact path of pixel (" + std::to_string(i) + ", " + std::to_string(j) +
                                   ") has overlapping chords in tets " + std::to_string(chords[k - 1].tet) +
                                   " and " + std::to_string(chords[k].tet));
    const OracleIntegrator integrator(*scene.tf);
    OracleAccumulator acc;
    const double speed = length(path.ray.direction);
    for (size_t k = 0; k < chords.size(); ++k)
        integrator.addSegment(CGAL::to_double(Q(speed) * (chords[k].tExit - chords[k].tEnter)), path.chords[k].sEnter,
                              path.chords[k].sExit, acc);
    for (int ch = 0; ch < 3; ++ch) path.rgba[size_t(ch)] = double(float(double(acc.rgb[ch])));
    path.rgba[3] = double(float(double(acc.alpha())));
    return path;
}

// The largest difference over the four channels between a pixel value and the exact path's.
inline double fuzzExactPathDifference(const FuzzExactPath &exact, const std::array<double, 4> &rgba) {
    double off = 0;
    for (int ch = 0; ch < 4; ++ch) off = std::max(off, std::fabs(rgba[size_t(ch)] - exact.rgba[size_t(ch)]));
    return off;
}

// The image a production image is held to, pixel by pixel: the oracle's value where production is within
// `tolerance` of it in every channel, else the exact path of the pixel's own ray (its crossings are production's
// promise; the oracle's double clip can stray within rounding of a face, and its closed tets see both sides of a
// tie). The test suite's comparisons of aligned meshes use it (render_property_test, stress_support.h).
inline Image exactPathReference(const Scene &scene, const Image &production, const Image &oracle, double tolerance) {
    Image out = oracle;
    for (int j = 0; j < production.height; ++j)
        for (int i = 0; i < production.width; ++i) {
            double e = 0;
            for (int c = 0; c < 4; ++c) e = std::max(e, std::fabs(double(production.pixel(i, j)[c]) - oracle.pixel(i, j)[c]));
            if (e <= tolerance) continue;
            const FuzzExactPath exact = fuzzExactPath(scene, i, j);
            for (int c = 0; c < 4; ++c) out.pixel(i, j)[c] = float(exact.rgba[size_t(c)]);
        }
    return out;
}

} // namespace tetscan

// The exact path of a pixel's own ray (docs/fuzzing.md, "The exact ray"): the ray production promises to
// integrate, traced through every tetrahedron in exact rational arithmetic (CGAL::Exact_rational), for the
// render check (fuzz_render_check.h).
//
// Production decides coverage exactly on the camera's doubles (docs/design.md, "Watertight coverage"): the ray
// of pixel (i, j) is (eye, fw + U ru + V rv) in perspective and (eye + U ru + V rv, fw) in orthographic, with
// U = (2 i + 1) / W - 1, V = 1 - (2 j + 1) / H exact and fw, ru = right * halfWidth, rv = up * halfHeight the
// stored doubles. Where that ray meets no edge or vertex and lies in no face plane (not a tie), its tet chords
// are unique, and production's crossings are theirs (its depths within rounding), so its value must be this
// path's to within the tolerance, however nearly parallel to a face the ray runs. The oracle's double clip
// cannot give that there: a ray within rounding of a face or an edge may switch tets anywhere along it.
// At a tie the path is flagged and the check falls back to the shifted rays.
#pragma once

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
    std::vector<OracleSegment> chords; // front to back, depths and scalars rounded once from the exact values
    bool tie = false;                  // the ray meets an edge or a vertex, lies in a face plane, or starts on a face
    std::array<double, 4> rgba{};      // its integral, rounded to float like an image (when not a tie)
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

} // namespace fuzz_exact

// The exact path of pixel (i, j) of the scene's camera through the scene's mesh (tets of either orientation),
// integrated with the oracle's integrator; at a tie only the flag is set. Fails
// the check (fuzzFail) if two chords of a ray that is no tie overlap, which tets that tile space cannot give.
inline FuzzExactPath fuzzExactPath(const Scene &scene, int i, int j) {
    using namespace fuzz_exact;
    const Camera &camera = *scene.camera;
    const Q u = Q(2 * i + 1) / Q(camera.width()) - 1, v = 1 - Q(2 * j + 1) / Q(camera.height());
    const QVec fw = qvec(camera.forward()), ru = qvec(camera.right() * camera.halfWidth()),
               rv = qvec(camera.up() * camera.halfHeight()), eye = qvec(camera.eye());
    const QVec offset = add(scale(u, ru), scale(v, rv));
    const QVec origin = camera.orthographic() ? add(eye, offset) : eye;
    const QVec direction = camera.orthographic() ? fw : add(fw, offset);

    FuzzExactPath path;
    path.ray = {{CGAL::to_double(origin[0]), CGAL::to_double(origin[1]), CGAL::to_double(origin[2])},
                {CGAL::to_double(direction[0]), CGAL::to_double(direction[1]), CGAL::to_double(direction[2])}};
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
        // opposite vertex k oriented towards that vertex (volume: six times the tet's, the same for every k).
        const Q volume = CGAL::abs(dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])));
        if (volume == 0) continue; // a flat tet holds no chord (a mesh valid by construction has none)
        std::array<Q, 4> alpha, beta;
        for (int k = 0; k < 4; ++k) {
            const QVec &a = p[size_t((k + 1) % 4)], &b = p[size_t((k + 2) % 4)], &c = p[size_t((k + 3) % 4)];
            QVec n = cross(sub(b, a), sub(c, a));
            if (dot(n, sub(p[size_t(k)], a)) < 0) n = scale(Q(-1), n);
            alpha[size_t(k)] = dot(n, sub(origin, a));
            beta[size_t(k)] = dot(n, direction);
        }
        // The chord: t >= 0 with every weight >= 0.
        Q lo = 0, hi = 0;
        bool bounded = false, empty = false, inPlane = false;
        for (int k = 0; k < 4 && !empty; ++k) {
            const Q &al = alpha[size_t(k)], &be = beta[size_t(k)];
            if (be == 0) {
                empty = al < 0;
                inPlane = inPlane || al == 0;
                continue;
            }
            const Q root = -al / be;
            if (be > 0) lo = std::max(lo, root);
            else if (!bounded || root < hi) hi = root, bounded = true;
        }
        if (empty || !bounded || !(hi > lo)) continue; // a bounded tet: some beta is negative
        // A tie: the ray lies in a face plane, or enters or leaves through an edge or a vertex (two or more
        // weights vanish there), or starts on the tet's boundary.
        int atEntry = 0, atExit = 0;
        for (int k = 0; k < 4; ++k) {
            atEntry += alpha[size_t(k)] + beta[size_t(k)] * lo == 0;
            atExit += alpha[size_t(k)] + beta[size_t(k)] * hi == 0;
        }
        path.tie = path.tie || inPlane || atEntry > 1 || atExit > 1 || (lo == 0 && atEntry > 0);
        auto scalarAt = [&](const Q &at) {
            if (cellData) return Q(scene.scalar.values[size_t(t)]);
            Q s = 0;
            for (int k = 0; k < 4; ++k)
                s += (alpha[size_t(k)] + beta[size_t(k)] * at) / volume *
                     Q(scene.scalar.values[size_t(tet[size_t(k)])]);
            return s;
        };
        chords.push_back({lo, hi, scalarAt(lo), scalarAt(hi), t});
    }
    std::sort(chords.begin(), chords.end(), [](const Chord &a, const Chord &b) { return a.tEnter < b.tEnter; });
    for (const Chord &c : chords)
        path.chords.push_back({c.tet, CGAL::to_double(c.tEnter), CGAL::to_double(c.tExit), CGAL::to_double(c.sEnter),
                               CGAL::to_double(c.sExit)});
    if (path.tie) return path; // the closed tets around a tie share the ray: their chords may overlap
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

} // namespace tetscan

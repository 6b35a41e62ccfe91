// The structure-aware render target (docs/fuzzing.md): the input bytes are decoded into a small mesh that
// is valid by construction and a view, and the production renderer (accurate integrator) is compared with
// the oracle pixel by pixel. Header-only, shared by fuzz/render_fuzzer.cpp and the regression test.
//
// Any byte string decodes to a scene (missing bytes read as zero), so the fuzzer never wastes inputs on a
// parse failure and every mutation moves a parameter: grid size, split, jitter, permutation, scale and
// translation of the mesh; eye, target, up, field of view or orthographic height, image size; the
// control points of the transfer function and its unit distance.
#pragma once

#include "fuzz/fuzz_checks.h"
#include "fuzz/fuzz_exact_ray.h"

#include "mesh/mesh_generators.h"
#include "oracle/oracle_integrator.h"
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>

namespace tetscan {

// SPEC section 4: the accurate integrator is within 1e-4 per channel of the exact integral on every pixel,
// and the oracle is within about 1e-7 of it (docs/oracle.md), so 1e-4 against the oracle is the promise
// itself; tests/oracle_comparison_test.cpp uses the same bound.
constexpr double kFuzzOracleTolerance = 1e-4;
// Rays in a ring around a pixel centre the check tries where a ray is a tie: 15 degrees apart, finer than the
// wedges of the tets around an edge of any mesh the decoder builds (at least 30 degrees in a 6-split grid
// seen along its main diagonal, the thinnest case).
constexpr int kRingRays = 24;

// Reads the input front to back; past its end every read is zero, so truncation keeps a valid decoding.
class FuzzByteDecoder {
  public:
    explicit FuzzByteDecoder(std::string_view bytes) : bytes_(bytes) {}

    uint8_t byte() { return at_ < bytes_.size() ? static_cast<uint8_t>(bytes_[at_++]) : 0; }
    uint16_t u16() { return uint16_t(byte() | (unsigned(byte()) << 8)); }
    uint64_t u64() {
        uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= uint64_t(byte()) << (8 * i);
        return v;
    }
    // A value in [0, 1] from 16 bits, both ends reachable.
    double unit() { return double(u16()) / 65535.0; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
    // Log-uniform in [lo, hi] (lo > 0): scales and spacings spread over orders of magnitude.
    double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
    int intIn(int lo, int hi) { return lo + int(byte() % unsigned(hi - lo + 1)); }
    Vec3 vecIn(double lo, double hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }

  private:
    std::string_view bytes_;
    size_t at_ = 0;
};

struct FuzzRenderCase {
    Scene scene;
    std::string description; // the decoded parameters, printed when a check fails
    bool cellField = false, sixSplit = false;
};

inline std::string fuzzVecText(Vec3 v) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "(%.17g, %.17g, %.17g)", v.x, v.y, v.z);
    return buffer;
}

// Decodes a scene. Throws FuzzCheckFailure only if a generator or constructor rejects parameters that the
// decoder keeps inside their documented domains (that would be a bug).
inline FuzzRenderCase decodeFuzzRenderCase(std::string_view input) {
    FuzzByteDecoder in(input);
    FuzzRenderCase c;
    std::string &d = c.description;

    // Mesh: a jittered grid of at most 3 x 3 x 3 cubes (135 or 162 tets: a tiny image still sees many faces).
    const int nx = in.intIn(1, 3), ny = in.intIn(1, 3), nz = in.intIn(1, 3);
    const CubeSplit split = (in.byte() & 1) ? CubeSplit::Six : CubeSplit::Five;
    // Strictly below the proven bound (jitteredGrid requires fraction < maxJitterFraction()).
    const double jitter = in.unit() * maxJitterFraction() * 0.999;
    const uint64_t jitterSeed = in.u64();
    const Vec3 spacing{in.logUniform(0.25, 4), in.logUniform(0.25, 4), in.logUniform(0.25, 4)};
    const uint8_t fieldKind = in.byte() % 3; // 0 linear point field, 1 constant point field, 2 cell field
    const Vec3 gradient = in.vecIn(-2, 2);
    const double offset = in.uniform(-3, 3);
    const uint8_t permuteFlag = in.byte();
    const uint64_t permuteSeed = in.u64();
    const double scale = in.logUniform(0.01, 100);
    const Vec3 translation = in.vecIn(-100, 100);
    d += "grid " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) +
         (split == CubeSplit::Six ? " six" : " five") + " jitter " + std::to_string(jitter) + " seed " +
         std::to_string(jitterSeed) + " spacing " + fuzzVecText(spacing) + " field " + std::to_string(fieldKind) +
         " gradient " + fuzzVecText(gradient) + " offset " + std::to_string(offset) + " permute " +
         std::to_string(permuteFlag & 1) + " seed " + std::to_string(permuteSeed) + " scale " + std::to_string(scale) +
         " translation " + fuzzVecText(translation);

    TetMesh mesh;
    try {
        const PointFunction field =
            fieldKind == 1 ? constantFunction(offset) : PointFunction(LinearFunction{gradient, offset});
        mesh = jitteredGrid(nx, ny, nz, jitter, jitterSeed, {0, 0, 0}, spacing, split, field);
        if (fieldKind == 2) {
            // Per-tet values from a splitmix64-style hash of the tet id: neighbours differ, so every face shows.
            Field f;
            f.name = "cellvalue";
            f.association = FieldAssociation::Cell;
            for (size_t t = 0; t < mesh.tetCount(); ++t) {
                uint64_t z = (t + permuteSeed) * 0x9E3779B97F4A7C15ull;
                z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
                z ^= z >> 27;
                f.values.push_back(offset + double(z % 1000) / 250.0);
            }
            mesh.cellFields.push_back(std::move(f));
        }
        if (permuteFlag & 1) mesh = permuted(mesh, permuteSeed);
        mesh = translated(scaled(mesh, scale), translation);
    } catch (const std::exception &e) {
        fuzzFail("render", "a generator rejected parameters inside its domain (" + d + "): " + e.what());
    }
    // Valid by construction: the repairs must find nothing to do.
    const RepairReport repairs = repairForRendering(mesh);
    if (repairs.changed())
        fuzzFail("render", "the repairs changed a mesh that is valid by construction (" + d + "): " +
                               repairs.messages().front());

    Scene &scene = c.scene;
    scene.mesh = std::move(mesh);
    try {
        scene.scalar = bindScalar(scene.mesh, fieldKind == 2 ? "cellvalue" : kDefaultFieldName);
    } catch (const std::exception &e) {
        fuzzFail("render", std::string("cannot bind the generated field: ") + e.what());
    }

    // View: a direction and distance from a target near the mesh; distances below the radius put the eye
    // inside the mesh.
    const BBox box = scene.mesh.bounds();
    const Vec3 centre = box.center(), extent = box.extent();
    const double radius = 0.5 * box.diagonal();
    Vec3 direction = in.vecIn(-1, 1);
    if (length(direction) < 1e-3) direction = {0, 0, 1}; // too short to normalise reliably: a fixed axis
    direction = normalize(direction);
    const double distance = radius * in.logUniform(0.05, 4);
    const Vec3 target = centre + Vec3{extent.x * in.uniform(-0.5, 0.5), extent.y * in.uniform(-0.5, 0.5),
                                      extent.z * in.uniform(-0.5, 0.5)};
    ViewSpec view;
    view.target = target;
    view.eye = target + direction * distance;
    view.up = in.vecIn(-1, 1);
    // Camera rejects an up parallel to the view direction; keep it at least ~6 degrees away (sin > 0.1).
    if (length(cross(view.up, direction)) < 0.1 * length(view.up) || length(view.up) < 1e-3)
        view.up = std::fabs(direction.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    view.projection = (in.byte() & 1) ? Projection::Orthographic : Projection::Perspective;
    view.fovYDeg = in.uniform(10, 120);
    view.orthoHeight = 2 * radius * in.logUniform(0.1, 2);
    const int width = in.intIn(4, 12), height = in.intIn(4, 12);
    d += " eye " + fuzzVecText(view.eye) + " target " + fuzzVecText(view.target) + " up " + fuzzVecText(view.up) +
         (view.projection == Projection::Orthographic ? " ortho height " + std::to_string(view.orthoHeight)
                                                      : " fov " + std::to_string(view.fovYDeg)) +
         " size " + std::to_string(width) + "x" + std::to_string(height);

    // Transfer function: 1 to 4 colour and opacity points over a little more than the field range, sorted
    // (equal neighbours make steps), colours and opacities anywhere in [0, 1].
    double lo = scene.scalar.lo, hi = scene.scalar.hi;
    if (!(hi > lo)) hi = lo + 1;
    const int colorCount = in.intIn(1, 4), opacityCount = in.intIn(1, 4);
    std::vector<ColorPoint> colors;
    for (int k = 0; k < colorCount; ++k)
        colors.push_back({lo + (hi - lo) * in.uniform(-0.2, 1.2), in.unit(), in.unit(), in.unit()});
    std::vector<OpacityPoint> opacities;
    for (int k = 0; k < opacityCount; ++k) opacities.push_back({lo + (hi - lo) * in.uniform(-0.2, 1.2), in.unit()});
    std::sort(colors.begin(), colors.end(), [](const ColorPoint &a, const ColorPoint &b) { return a.s < b.s; });
    std::sort(opacities.begin(), opacities.end(), [](const OpacityPoint &a, const OpacityPoint &b) { return a.s < b.s; });
    const double unitDistance = defaultUnitDistance(scene.mesh) * in.logUniform(0.1, 10);
    d += " tf " + std::to_string(colorCount) + " colours " + std::to_string(opacityCount) + " opacities unit " +
         std::to_string(unitDistance);
    try {
        scene.camera.emplace(view, width, height, "fuzz view");
        scene.tf.emplace(colors, opacities, unitDistance, "fuzz transfer function");
    } catch (const std::exception &e) {
        fuzzFail("render", "the decoded view or transfer function was rejected (" + d + "): " + e.what());
    }
    c.cellField = fieldKind == 2;
    c.sixSplit = split == CubeSplit::Six;
    return c;
}

// ---- Mixed two-path rays at a proven tie (docs/fuzzing.md, "Ties") ----
//
// A ray nearly parallel to a face crosses it anywhere along its chord as it moves by less than the
// resolution of a double pixel coordinate, so production's exact ray may follow one shifted ray's tets up
// to a depth t* and another's behind it. Such a "mixed path" is a ray of the shift disc in the following
// sense. Camera::rayAt is affine in the pixel point, and the traced rays share the parametrisation (one
// origin, or one direction), so for traced rays A, B and w in [0, 1] the ray R_w = (1 - w) A + w B has
// R_w(t) = (1 - w) A(t) + w B(t) at every depth t, and lies in the disc (it is convex). Hence:
//   - where A(t) and B(t) lie in one tet, R_w(t) lies in it too (tets are convex);
//   - on a window where A is in tet a and B in tet b, a and b sharing face F, and the segment A(t)B(t)
//     crosses the plane of F inside F (checked at the window's ends; in between the crossing point moves
//     along a straight line in F's plane, so the ends suffice), R_w(t) is in a or b by the side of F;
//   - the plane value of R_w along the ray is affine in t with slope n . d (n from a to b). For a switch
//     depth t* in the window, the w with R_w(t*) on F exists (A(t*), B(t*) are on either side), and when
//     n . d >= 0 that ray is in a before t* and in b after it: its tets are A's before t* and B's after t*
//     within the window and wherever the paths agree.
// Where the paths differ elsewhere (a well-conditioned crossing moved by the shift, say at the mesh
// boundary), R_w may follow either; changing the medium along a world length l changes every channel by at
// most 2 (1 - exp(-tauMax l)) <= 2 tauMax l (the emission of that length, and the attenuation of everything
// behind it), and the tolerance for the mixture is reduced by that much. So a value accepted here is, to
// within kFuzzOracleTolerance, the value of a ray of the disc; nothing is accepted for a pair whose
// tets do not meet across a face on the window or whose crossing would run against the ray direction.

// A traced oracle ray: the ray, its chords trimmed as the oracle integrates them (each depth once, from
// t = 0; OracleRenderer::Impl::trace), and its value rounded to float like an image.
struct FuzzTracedRay {
    Ray ray;
    std::vector<OracleSegment> chords; // front to back, disjoint
    std::array<double, 4> rgba{};
};

inline double fuzzScalarAt(const OracleSegment &seg, double t) {
    if (!(seg.tExit > seg.tEnter)) return seg.sEnter;
    return seg.sEnter + (seg.sExit - seg.sEnter) * (t - seg.tEnter) / (seg.tExit - seg.tEnter);
}

inline std::vector<OracleSegment> fuzzTrimmedChords(const std::vector<OracleSegment> &segments) {
    std::vector<OracleSegment> out;
    double covered = 0;
    for (OracleSegment seg : segments) {
        if (covered >= seg.tExit) continue;
        if (covered > seg.tEnter) {
            seg.sEnter = fuzzScalarAt(seg, covered);
            seg.tEnter = covered;
        }
        out.push_back(seg);
        covered = seg.tExit;
    }
    return out;
}

// The tet of a trimmed chord list at depth t, or -1 outside the mesh.
inline int64_t fuzzTetAt(const std::vector<OracleSegment> &chords, double t) {
    for (const OracleSegment &seg : chords)
        if (seg.tEnter <= t && t < seg.tExit) return int64_t(seg.tet);
    return -1;
}

// The pixel offsets the check traces around a pixel centre where production differs from the image's ray:
// the unshifted ray first (mixtures may start from it), the four of the production tie rule,
// (+-kTieShiftX, +-kTieShiftY), and a ring of kRingRays at the same distance.
inline std::vector<std::pair<double, double>> fuzzTieShifts() {
    std::vector<std::pair<double, double>> shifts{{0.0, 0.0}};
    for (double sx : {1.0, -1.0})
        for (double sy : {1.0, -1.0}) shifts.emplace_back(sx * kTieShiftX, sy * kTieShiftY);
    for (int k = 0; k < kRingRays; ++k) {
        const double angle = 8 * std::atan(1.0) * (k + 0.5) / kRingRays; // a full turn is 8 atan(1)
        shifts.emplace_back(kTieShiftX * std::cos(angle), kTieShiftX * std::sin(angle));
    }
    return shifts;
}

// The oracle's ray through image point (px, py). Throws what OracleRenderer::traceRay throws.
inline FuzzTracedRay fuzzTraceRay(const OracleRenderer &oracle, const Camera &camera, double px, double py) {
    FuzzTracedRay traced;
    traced.ray = camera.rayAt(px, py);
    const OraclePixel o = oracle.traceRay(traced.ray);
    for (int ch = 0; ch < 4; ++ch) traced.rgba[size_t(ch)] = double(float(o.rgba[ch]));
    traced.chords = fuzzTrimmedChords(o.segments);
    return traced;
}

// One ray per distinct tet sequence (rays with equal sequences make no new mixture), first ones kept.
inline std::vector<FuzzTracedRay> fuzzDistinctPaths(std::vector<FuzzTracedRay> rays) {
    auto sameTets = [](const FuzzTracedRay &a, const FuzzTracedRay &b) {
        return std::equal(a.chords.begin(), a.chords.end(), b.chords.begin(), b.chords.end(),
                          [](const OracleSegment &x, const OracleSegment &y) { return x.tet == y.tet; });
    };
    std::vector<FuzzTracedRay> distinct;
    for (FuzzTracedRay &r : rays)
        if (std::none_of(distinct.begin(), distinct.end(), [&](const FuzzTracedRay &d) { return sameTets(d, r); }))
            distinct.push_back(std::move(r));
    return distinct;
}

// A depth window where `front` is in one tet and `back` in a face neighbour, crossing allowed (see above).
struct FuzzSwitchWindow {
    double tBegin = 0, tEnd = 0;
    double otherLength = 0; // world length, outside this window, along which the two paths' tets differ
};

// Relative rounding of a unit face normal from double vertices and of a cosine with a double direction:
// the cross product of rounded edge vectors errs by a few units of 2^-52 of |e1||e2|, i.e. of
// |e1||e2| / |n| relative to n; 8 units cover the edges, the cross product, the normalisations and the dot.
inline double fuzzDirectionRounding(Vec3 e1, Vec3 e2, Vec3 n) {
    return 8 * DBL_EPSILON * (length(e1) * length(e2) / length(n) + 1);
}

inline std::vector<FuzzSwitchWindow> fuzzSwitchWindows(const TetMesh &mesh, const FuzzTracedRay &front,
                                                       const FuzzTracedRay &back) {
    std::vector<double> cuts;
    for (const auto *chords : {&front.chords, &back.chords})
        for (const OracleSegment &seg : *chords) {
            cuts.push_back(seg.tEnter);
            cuts.push_back(seg.tExit);
        }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    struct Run {
        double t0, t1;
        int64_t a, b;
    };
    std::vector<Run> runs; // maximal depth intervals with one tet (or none) on each path, where they differ
    double differing = 0;
    const double speed = length(front.ray.direction);
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double mid = 0.5 * (cuts[k] + cuts[k + 1]);
        const int64_t a = fuzzTetAt(front.chords, mid), b = fuzzTetAt(back.chords, mid);
        if (a == b) continue;
        differing += (cuts[k + 1] - cuts[k]) * speed;
        if (!runs.empty() && runs.back().t1 == cuts[k] && runs.back().a == a && runs.back().b == b)
            runs.back().t1 = cuts[k + 1];
        else
            runs.push_back({cuts[k], cuts[k + 1], a, b});
    }
    std::vector<FuzzSwitchWindow> windows;
    for (const Run &run : runs) {
        if (run.a < 0 || run.b < 0) continue;
        const std::array<Index, 4> &ta = mesh.tets[size_t(run.a)], &tb = mesh.tets[size_t(run.b)];
        std::vector<Index> shared;
        Index apex = ta[0]; // a's vertex off the shared face
        for (Index v : ta) {
            if (std::find(tb.begin(), tb.end(), v) != tb.end())
                shared.push_back(v);
            else
                apex = v;
        }
        if (shared.size() != 3) continue;
        const Vec3 p[3] = {mesh.position(shared[0]), mesh.position(shared[1]), mesh.position(shared[2])};
        Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
        if (!(length(n) > 0)) continue;
        if (dot(n, mesh.position(apex) - p[0]) > 0) n = n * -1.0; // from a into b
        const double cosine = std::max(dot(n, front.ray.direction) / length(front.ray.direction),
                                       dot(n, back.ray.direction) / length(back.ray.direction)) /
                              length(n);
        if (cosine < -fuzzDirectionRounding(p[1] - p[0], p[2] - p[0], n)) continue;
        // The crossing point of segment A(t)B(t) with F's plane must lie in F, up to the rays' separation
        // (a ray of twice the shift through F's interior) at both ends of the window.
        bool inFace = true;
        for (double t : {run.t0, run.t1}) {
            const Vec3 pa = front.ray.origin + front.ray.direction * t, pb = back.ray.origin + back.ray.direction * t;
            const double fa = dot(n, pa - p[0]), fb = dot(n, pb - p[0]);
            const double w = fa == fb ? 0.5 : std::min(1.0, std::max(0.0, fa / (fa - fb)));
            const Vec3 x = pa + (pb - pa) * w;
            for (int e = 0; e < 3; ++e) {
                const Vec3 from = p[e], to = p[(e + 1) % 3], opposite = p[(e + 2) % 3];
                Vec3 out = cross(to - from, n);
                if (dot(out, opposite - from) > 0) out = out * -1.0;
                inFace = inFace && dot(out, x - from) / length(out) <= length(pb - pa);
            }
        }
        if (!inFace) continue;
        windows.push_back({run.t0, run.t1, differing - (run.t1 - run.t0) * speed});
    }
    return windows;
}

// The value of the path "front's chords before tSwitch, back's after it", and the transmittance at the switch.
struct FuzzMixedValue {
    std::array<double, 4> rgba{};
    double switchTransmittance = 1;
};

inline FuzzMixedValue fuzzMixedValue(const OracleIntegrator &integrator, const FuzzTracedRay &front,
                                     const FuzzTracedRay &back, double tSwitch) {
    OracleAccumulator acc;
    const double frontSpeed = length(front.ray.direction), backSpeed = length(back.ray.direction);
    for (const OracleSegment &seg : front.chords) {
        if (seg.tEnter >= tSwitch) break;
        const double end = std::min(seg.tExit, tSwitch);
        integrator.addSegment((end - seg.tEnter) * frontSpeed, seg.sEnter,
                              end == seg.tExit ? seg.sExit : fuzzScalarAt(seg, end), acc);
    }
    FuzzMixedValue value;
    value.switchTransmittance = double(acc.transmittance());
    for (const OracleSegment &seg : back.chords) {
        if (seg.tExit <= tSwitch) continue;
        const double start = std::max(seg.tEnter, tSwitch);
        integrator.addSegment((seg.tExit - start) * backSpeed,
                              start == seg.tEnter ? seg.sEnter : fuzzScalarAt(seg, start), seg.sExit, acc);
    }
    for (int ch = 0; ch < 3; ++ch)
        value.rgba[size_t(ch)] = double(acc.rgb[ch]);
    value.rgba[3] = double(acc.alpha());
    return value;
}

// Mixture values within this of each other at the ends of an unresolved depth interval end the search
// there: production within kFuzzOracleTolerance - kMixedResolution / 2 of a mixture is always accepted.
constexpr double kMixedResolution = 0.1 * kFuzzOracleTolerance;
// A pair whose paths differ outside the window by more than this bound (2 tauMax l) is not tried: the
// tolerance left for the mixture would be below half the promise.
constexpr double kMixedOtherBound = 0.5 * kFuzzOracleTolerance;
// Mixture evaluations per pixel before the search gives up (and the pixel fails): a bisection to
// kMixedResolution needs about log2(2 tauMax chord / kMixedResolution) < 40 levels with a handful of
// live intervals each, far below this.
constexpr int kMaxMixedEvaluations = 1 << 14;

// Whether `production` is within the tolerance of a mixture of two of `rays` (any order) at some switch
// depth. `evaluations` counts the mixture integrals (for the failure message).
inline bool fuzzMatchesMixedPath(const Scene &scene, const std::vector<FuzzTracedRay> &rays,
                                 const std::array<double, 4> &production, int &evaluations) {
    const TransferFunction &tf = *scene.tf;
    const OracleIntegrator integrator(tf);
    double alphaMax = 0;
    for (const OpacityPoint &o : tf.opacityPoints()) alphaMax = std::max(alphaMax, std::min(o.alpha, kMaxOpacity));
    // The opacity map is piecewise linear between its points and constant beyond, so this is its maximum.
    const double tauMax = -std::log1p(-alphaMax) / tf.unitDistance();
    for (size_t i = 0; i < rays.size(); ++i)
        for (size_t j = 0; j < rays.size(); ++j) {
            if (i == j) continue;
            const FuzzTracedRay &front = rays[i], &back = rays[j];
            const double speed = length(front.ray.direction);
            for (const FuzzSwitchWindow &window : fuzzSwitchWindows(scene.mesh, front, back)) {
                const double other = 2 * tauMax * window.otherLength;
                if (other > kMixedOtherBound) continue;
                const double tolerance = kFuzzOracleTolerance - other;
                // Per channel, how far a value lies outside the accepted band around production.
                auto excess = [&](const FuzzMixedValue &v, int ch) {
                    return std::max(0.0, std::fabs(v.rgba[size_t(ch)] - production[size_t(ch)]) - tolerance);
                };
                auto matches = [&](const FuzzMixedValue &v) {
                    for (int ch = 0; ch < 4; ++ch)
                        if (excess(v, ch) > 0) return false;
                    return true;
                };
                // Lipschitz search over the switch depth s (Piyavskii-style branch and bound). Moving s by
                // a world length h swaps the medium of a for b's there: with prefix transmittance T(s), the
                // derivative is T(s) (tau_a (c_a - C) - tau_b (c_b - C)) in each channel (C: the colour behind
                // s, all in [0, 1]; alpha alike), at most 2 tauMax T(s0) on [s0, s1] as T decreases. A channel
                // at excess e0 and e1 at the ends can enter the band inside only if e0 + e1 <= L h.
                struct Interval {
                    double s0, s1;
                    FuzzMixedValue v0, v1;
                };
                std::vector<Interval> stack;
                const FuzzMixedValue first = fuzzMixedValue(integrator, front, back, window.tBegin),
                                     last = fuzzMixedValue(integrator, front, back, window.tEnd);
                evaluations += 2;
                if (matches(first) || matches(last)) return true;
                stack.push_back({window.tBegin, window.tEnd, first, last});
                while (!stack.empty()) {
                    const Interval iv = stack.back();
                    stack.pop_back();
                    const double lipschitzStep = 2 * tauMax * iv.v0.switchTransmittance * (iv.s1 - iv.s0) * speed;
                    bool possible = true;
                    for (int ch = 0; ch < 4; ++ch)
                        possible = possible && excess(iv.v0, ch) + excess(iv.v1, ch) <= lipschitzStep;
                    if (!possible || lipschitzStep <= kMixedResolution) continue;
                    if (evaluations >= kMaxMixedEvaluations) return false;
                    const double mid = 0.5 * (iv.s0 + iv.s1);
                    if (!(mid > iv.s0 && mid < iv.s1)) continue; // the interval is one double wide
                    const FuzzMixedValue vm = fuzzMixedValue(integrator, front, back, mid);
                    ++evaluations;
                    if (matches(vm)) return true;
                    stack.push_back({mid, iv.s1, vm, iv.v1});
                    stack.push_back({iv.s0, mid, iv.v0, vm});
                }
            }
        }
    return false;
}

// Renders the decoded scene with the production renderer and the oracle. Checks: no exception, every
// value finite, alpha and premultiplied colours in [0, 1], no broken tet chain, and every channel of every
// pixel within kFuzzOracleTolerance of the oracle's ray; where it is not, within that of the exact path of
// its own ray (fuzzExactPath) unless that ray is a tie; at a tie, within that of one of the oracle's rays
// shifted by kTieShiftX pixel (fuzzTieShifts): production promises the crossings of *some* slightly shifted ray where a ray is a tie
// (exactly through an edge or in a face plane, where cell data jump; docs/design.md). A shift that small
// moves the integral by far less than the tolerance except at such a jump; at a proven jump (the shifted
// rays disagree) production must lie within the range of their values or match a mixed path of two of them
// (fuzzMatchesMixedPath).
inline FuzzResult fuzzRender(std::string_view input) {
    const FuzzRenderCase c = decodeFuzzRenderCase(input);
    const Scene &scene = c.scene;
    const int w = scene.camera->width(), h = scene.camera->height();
    Image production, oracle;
    RenderStats stats;
    std::unique_ptr<OracleRenderer> shiftedOracle;
    try {
        const FrameSetup frame = setUpFrame(scene);
        const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator("accurate", *scene.tf);
        ScanlineRenderer renderer(*scene.camera, *integrator, scene.scalar.association == FieldAssociation::Cell,
                                  frame.sceneRadius);
        production = Image(w, h);
        stats = renderer.render(frame.triangles, {0, 0, w, h}, production);
        OracleOptions options;
        options.threads = 1; // one worker: the fuzzer process runs one input at a time
        oracle = renderOracle(scene, options);
    } catch (const std::exception &e) {
        fuzzFail("render", std::string("rendering threw (") + c.description + "): " + e.what());
    }
    if (stats.brokenChains != 0)
        fuzzFail("render", std::to_string(stats.brokenChains) + " broken tet chains (" + c.description + ")");
    if (oracle.width != w || oracle.height != h) fuzzFail("render", "the oracle image has the wrong size");
    // The oracle's ray through (px, py): its chords and its value (rounded to float like an image).
    auto oracleAt = [&](double px, double py) {
        if (!shiftedOracle) shiftedOracle = std::make_unique<OracleRenderer>(scene.mesh, scene.scalar, *scene.tf, *scene.camera);
        try {
            return fuzzTraceRay(*shiftedOracle, *scene.camera, px, py);
        } catch (const std::exception &e) {
            fuzzFail("render", std::string("the oracle threw (") + c.description + "): " + e.what());
        }
    };
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            bool within = true;
            for (int ch = 0; ch < 4; ++ch) {
                const double p = production.pixel(i, j)[ch], o = oracle.pixel(i, j)[ch];
                const std::string where = "pixel (" + std::to_string(i) + ", " + std::to_string(j) + ") channel " +
                                          std::to_string(ch) + ": production " + std::to_string(p) + ", oracle " +
                                          std::to_string(o) + " (" + c.description + ")";
                if (!std::isfinite(p) || !std::isfinite(o)) fuzzFail("render", "non-finite value at " + where);
                if (p < 0 || p > 1) fuzzFail("render", "value outside [0, 1] at " + where);
                within = within && std::fabs(p - o) <= kFuzzOracleTolerance;
            }
            if (within) continue;
            // Production's own ray, traced exactly (fuzz_exact_ray.h): unless it is a tie, its chords are
            // unique and production's value must be their integral.
            const FuzzExactPath exact = fuzzExactPath(scene, i, j);
            if (!exact.tie) {
                std::array<double, 4> p;
                for (int ch = 0; ch < 4; ++ch) p[size_t(ch)] = production.pixel(i, j)[ch];
                const double off = fuzzExactPathDifference(exact, p);
                if (off <= kFuzzOracleTolerance) continue;
                fuzzFail("render", "production differs from the exact path of its own ray (no tie) by " +
                                       std::to_string(off) + " at pixel (" + std::to_string(i) + ", " +
                                       std::to_string(j) + "); misordered rays " + std::to_string(stats.misordered) +
                                       " (" + c.description + ")");
            }
            // Shifted rays (fuzzTieShifts). Production must match one, or, where they differ among
            // themselves by more than the tolerance (the integral jumps within 1e-7 pixel: a proven tie), lie
            // within the range of their values. Production's exact ray is within that distance of the
            // oracle's: a ray that passes within rounding of an edge lies in whichever of the tets around the
            // edge the rounding of its own doubles puts it (the ring samples each of them), and a ray nearly
            // parallel to a face crosses it anywhere along the chord as it moves by less than the double
            // resolution of a pixel coordinate, so any value between is a ray of the shift's range that no
            // double-precision ray reproduces (docs/fuzzing.md).
            double nearest = INFINITY;
            std::array<double, 4> lo, hi;
            lo.fill(INFINITY);
            hi.fill(-INFINITY);
            std::vector<FuzzTracedRay> traced;
            for (const auto &[dx, dy] : fuzzTieShifts()) {
                traced.push_back(oracleAt(i + 0.5 + dx, j + 0.5 + dy));
                if (dx == 0 && dy == 0) continue; // already compared (the image's ray)
                const std::array<double, 4> &v = traced.back().rgba;
                double d = 0;
                for (int ch = 0; ch < 4; ++ch) {
                    d = std::max(d, std::fabs(double(production.pixel(i, j)[ch]) - v[size_t(ch)]));
                    lo[size_t(ch)] = std::min(lo[size_t(ch)], v[size_t(ch)]);
                    hi[size_t(ch)] = std::max(hi[size_t(ch)], v[size_t(ch)]);
                }
                nearest = std::min(nearest, d);
            }
            if (nearest <= kFuzzOracleTolerance) continue;
            bool tie = false, inRange = true;
            for (int ch = 0; ch < 4; ++ch) {
                const double p = production.pixel(i, j)[ch];
                tie = tie || hi[size_t(ch)] - lo[size_t(ch)] > kFuzzOracleTolerance;
                inRange = inRange && p >= lo[size_t(ch)] - kFuzzOracleTolerance && p <= hi[size_t(ch)] + kFuzzOracleTolerance;
            }
            if (tie && inRange) continue;
            // At a proven tie, a ray of the shift disc may follow one traced ray's tets in front of a
            // nearly parallel face crossing and another's behind it (fuzzMatchesMixedPath).
            int mixtureEvaluations = 0;
            if (tie) {
                std::array<double, 4> p;
                for (int ch = 0; ch < 4; ++ch)
                    p[size_t(ch)] = production.pixel(i, j)[ch];
                if (fuzzMatchesMixedPath(scene, fuzzDistinctPaths(std::move(traced)), p, mixtureEvaluations)) continue;
            }
            fuzzFail("render",
                     "production differs from the oracle's ray and from all shifted rays, the nearest by " +
                         std::to_string(nearest) +
                         (tie ? ", lies outside the range of their values and matches no mixed path of two (" +
                                    std::to_string(mixtureEvaluations) + " mixtures integrated)"
                              : "") +
                         ", at pixel (" + std::to_string(i) + ", " + std::to_string(j) + "); misordered rays " +
                         std::to_string(stats.misordered) + " (" + c.description + ")");
        }
    return {FuzzOutcome::Accepted, std::to_string(stats.fragments) + " fragments"};
}

} // namespace tetscan

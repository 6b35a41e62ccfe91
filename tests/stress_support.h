// Helpers of the numerical stress suite (issue 7; tests/stress_*_test.cpp, docs/stress.md): build a scene,
// render it with the production renderer (accurate integrator) and with the oracle, compare pixel by pixel
// against a stated tolerance, assert that no ray lost or doubled a crossing, and record one row per case
// for the table of docs/stress.md.
//
// Rows: when the environment variable TETSCAN_STRESS_REPORT names a directory, every checked case writes
// one JSON object to DIR/<test>.<case>.json; tools/stress_table.py turns them into the markdown table.
//
// Tolerance sizes (each case states which one it uses and why):
//   - against the oracle: the renderer's promise (SPEC section 4: `accurate` within 1e-4 per channel of the
//     exact integral) plus the oracle's (about 1e-7 per channel, docs/oracle.md);
//   - two production renders of the same scene up to a geometric perturbation (translation, scaling): the
//     accurate integrator's own bound (1e-7 per channel of the exact integral, docs/integrators.md) for each
//     render, two float roundings of the stored pixels, and the change of the exact integral under the
//     perturbation (perturbationLipschitz * displacement, derived below).
#pragma once

#include "core/error.h"
#include "core/vec3.h"
#include "fuzz/fuzz_exact_ray.h"
#include "mesh/mesh_generators.h"
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"
#include "scene/scene.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tetscan::stress {

// SPEC section 4: the accurate integrator agrees with the exact integral to 1e-4 per channel on every pixel.
constexpr double kRendererPromise = 1e-4;
// SPEC section 4 and docs/oracle.md: the oracle evaluates the integral to about 1e-7 per channel.
constexpr double kOraclePromise = 1e-7;
// Production against oracle: the two promises add.
constexpr double kOracleTolerance = kRendererPromise + kOraclePromise;
// docs/integrators.md: the accurate integrator is within 1e-7 per channel of the exact integral of its
// segments, whatever their number (a per-segment bound of 1e-7 of the segment's opacity telescopes).
constexpr double kIntegratorBound = 1e-7;
// Pixels are stored as float: round to nearest of a value in [0, 1] is off by at most 2^-25; two images.
constexpr double kTwoFloatRoundings = 2 * 0x1p-25;
// Production against production (same integrator, same exact integral): both integrator errors and both
// float roundings.
constexpr double kSameIntegralTolerance = 2 * kIntegratorBound + kTwoFloatRoundings;

inline constexpr double kPi = 3.14159265358979323846;


// ---------------------------------------------------------------------------------------------------------
// Scenes and views



// A transfer function over [lo, hi] with colour varying over the whole range (a lost or doubled crossing
// changes the colour, not only the opacity) and opacity at most `maxAlpha`, linear pieces only.
inline TransferFunction smoothTransferFunction(double lo, double hi, double unitDistance, double maxAlpha = 0.5) {
    if (!(hi > lo)) hi = lo + 1;
    const double d = hi - lo;
    return TransferFunction({{lo, 0.1, 0.2, 0.9}, {lo + 0.5 * d, 0.9, 0.8, 0.2}, {hi, 0.9, 0.1, 0.1}},
                            {{lo, 0.05 * maxAlpha}, {lo + 0.6 * d, maxAlpha}, {hi, 0.4 * maxAlpha}}, unitDistance,
                            "stress smooth map");
}

// The banded map of tests/oracle_comparison_test.cpp: a colour step, an opacity peak and an opacity step.
inline TransferFunction bandedTransferFunction(double lo, double hi, double unitDistance) {
    if (!(hi > lo)) hi = lo + 1;
    const double d = hi - lo;
    return TransferFunction(
        {{lo, 0.1, 0.2, 0.9}, {lo + 0.4 * d, 0.9, 0.9, 0.1}, {lo + 0.4 * d, 0.9, 0.1, 0.1}, {hi, 1, 1, 1}},
        {{lo, 0.0}, {lo + 0.3 * d, 0.05}, {lo + 0.5 * d, 0.9}, {lo + 0.55 * d, 0.1}, {lo + 0.55 * d, 0.6}, {hi, 0.2}},
        unitDistance, "stress banded map");
}

// A scene of `mesh` (valid by construction: no repairs) seen by `view` at width x height, with `tf`
// (default: smoothTransferFunction over the field range with the default unit distance).
inline Scene makeScene(TetMesh mesh, const ViewSpec &view, int width, int height,
                       std::optional<TransferFunction> tf = std::nullopt, const std::string &field = "") {
    Scene scene;
    scene.mesh = std::move(mesh);
    scene.scalar = bindScalar(scene.mesh, field);
    scene.camera.emplace(view, width, height, "stress view");
    if (tf)
        scene.tf.emplace(*tf);
    else
        scene.tf.emplace(smoothTransferFunction(scene.scalar.lo, scene.scalar.hi, defaultUnitDistance(scene.mesh)));
    return scene;
}

// Adds a cell field `name` whose value differs between neighbouring tets (a hash of the tet index mapped to
// [0, 1)): with cell data a lost or doubled crossing changes the colour abruptly.
inline void addHashedCellField(TetMesh &mesh, const std::string &name) {
    Field f;
    f.name = name;
    f.association = FieldAssociation::Cell;
    f.values.resize(mesh.tetCount());
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        uint64_t h = uint64_t(t) * 0x9E3779B97F4A7C15ull;
        h ^= h >> 29;
        f.values[t] = double(h >> 11) * 0x1p-53;
    }
    mesh.cellFields.insert(mesh.cellFields.begin(), std::move(f));
}

// ---------------------------------------------------------------------------------------------------------
// Perturbation bound: how much an exact pixel value can change when every point of the scene (vertices,
// eye, target) moves by at most `displacement` (world units).
//
// Along a ray, C = integral c(s) tau(s) exp(-Lambda(t)) dt and A = 1 - exp(-Lambda), Lambda = integral tau.
//  - Each mesh boundary crossing moves along the ray by at most displacement / cosMin (cosMin: the smallest
//    |cos| between a ray and a boundary face it crosses); the integrand there is at most tauMax, so each of
//    the `boundaryCrossings` ends changes C and A by at most tauMax * displacement / cosMin.
//  - The scalar at a fixed point changes by at most eta = gradientNorm * displacement (linear field; the
//    field travels with its vertices). With Lc = max |dc/ds|, Lt = max |dtau/ds| and the chord length L:
//    |dC| <= eta * ((Lc * tauMax + Lt) * L + tauMax * Lt * L^2 / 2) and |dA| <= eta * Lt * L.
//  - Interior faces move too, but point data is continuous across them, so they contribute only to
//    second order (the piecewise-linear interpolant changes by O(displacement) on a length O(displacement)).
struct TransferFunctionSlopes {
    double tauMax = 0;       // per world unit
    double colorSlope = 0;   // max |dc/ds| over the colour pieces
    double tauSlope = 0;     // max |dtau/ds| over the opacity pieces (per world unit per scalar unit)
};

// Slopes of a transfer function without steps (a step has an infinite slope: the bound does not apply).
inline TransferFunctionSlopes slopesOf(const TransferFunction &tf) {
    TransferFunctionSlopes s;
    const double u = tf.unitDistance();
    const auto &cp = tf.colorPoints();
    for (size_t k = 0; k + 1 < cp.size(); ++k) {
        const double ds = cp[k + 1].s - cp[k].s;
        const double dc = std::max({std::fabs(cp[k + 1].r - cp[k].r), std::fabs(cp[k + 1].g - cp[k].g),
                                    std::fabs(cp[k + 1].b - cp[k].b)});
        s.colorSlope = std::max(s.colorSlope, ds > 0 ? dc / ds : (dc > 0 ? INFINITY : 0.0));
    }
    const auto &op = tf.opacityPoints();
    for (size_t k = 0; k < op.size(); ++k) {
        const double a = std::min(op[k].alpha, kMaxOpacity);
        s.tauMax = std::max(s.tauMax, -std::log1p(-a) / u);
        if (k + 1 == op.size()) break;
        // tau = -ln(1 - alpha) / u, dtau/ds = (dalpha/ds) / ((1 - alpha) u), largest at the larger alpha.
        const double ds = op[k + 1].s - op[k].s, da = std::fabs(op[k + 1].alpha - op[k].alpha);
        const double aHi = std::min(std::max(op[k].alpha, op[k + 1].alpha), kMaxOpacity);
        s.tauSlope = std::max(s.tauSlope, ds > 0 ? da / ds / ((1 - aHi) * u) : (da > 0 ? INFINITY : 0.0));
    }
    return s;
}

inline double perturbationLipschitz(const TransferFunction &tf, double gradientNorm, double chordMax, double cosMin,
                                    int boundaryCrossings = 2) {
    const TransferFunctionSlopes s = slopesOf(tf);
    const double ends = boundaryCrossings * s.tauMax / cosMin;
    const double fieldC = gradientNorm * ((s.colorSlope * s.tauMax + s.tauSlope) * chordMax +
                                          s.tauMax * s.tauSlope * chordMax * chordMax / 2);
    const double fieldA = gradientNorm * s.tauSlope * chordMax;
    return ends + std::max(fieldC, fieldA);
}

// The spacing of doubles at magnitude m: 2^(floor(log2 m) - 52).
inline double ulpAt(double m) { return std::ldexp(1.0, std::ilogb(m) - 52); }

// Smallest |cos| between the camera's pixel rays and the normals of the axis-aligned box `box`, over the
// faces each ray actually crosses (rays that miss the box are skipped).
inline double minBoxCosine(const Camera &camera, const BBox &box) {
    double cosMin = 1;
    for (int j = 0; j < camera.height(); ++j)
        for (int i = 0; i < camera.width(); ++i) {
            const Ray ray = camera.pixelRay(i, j);
            double tIn = 0, tOut = INFINITY;
            bool miss = false;
            for (int a = 0; a < 3 && !miss; ++a) {
                if (ray.direction[a] == 0) {
                    miss = ray.origin[a] <= box.lo[a] || ray.origin[a] >= box.hi[a];
                    continue;
                }
                double t0 = (box.lo[a] - ray.origin[a]) / ray.direction[a];
                double t1 = (box.hi[a] - ray.origin[a]) / ray.direction[a];
                if (t0 > t1) std::swap(t0, t1);
                tIn = std::max(tIn, t0);
                tOut = std::min(tOut, t1);
            }
            if (miss || !(tOut > tIn)) continue;
            const double len = length(ray.direction);
            for (int a = 0; a < 3; ++a)
                if (ray.direction[a] != 0) cosMin = std::min(cosMin, std::fabs(ray.direction[a]) / len);
        }
    return cosMin;
}

// ---------------------------------------------------------------------------------------------------------
// Rendering

struct ProductionRender {
    Image image;
    RenderStats stats;
    double seconds = 0;
};

inline ProductionRender renderProduction(const Scene &scene) {
    const auto t0 = std::chrono::steady_clock::now();
    const FrameSetup frame = setUpFrame(scene);
    const std::unique_ptr<SegmentIntegrator> integrator = makeIntegrator(kDefaultIntegrator, *scene.tf);
    const ScanlineRenderer renderer(*scene.camera, *integrator, scene.scalar.association == FieldAssociation::Cell,
                                    frame.sceneRadius);
    ProductionRender out;
    out.image = Image(scene.camera->width(), scene.camera->height());
    out.stats = renderer.render(frame.triangles, {0, 0, out.image.width, out.image.height}, out.image);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

struct OracleRender {
    Image image;
    OracleStats stats;
    double seconds = 0;
};

inline OracleRender renderReference(const Scene &scene) {
    const auto t0 = std::chrono::steady_clock::now();
    OracleRender out;
    out.image = renderOracle(scene, {}, &out.stats);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

// ---------------------------------------------------------------------------------------------------------
// Comparison

struct ImageError {
    double maxError = 0, rmsError = 0;
    int worstI = -1, worstJ = -1, worstChannel = -1;
    long long nonFinite = 0; // values that are NaN or infinite in either image (counted as infinite error)
};

// Per-channel comparison over all pixels (or only those with mask(i, j) true).
template <class Mask>
ImageError imageError(const Image &a, const Image &b, Mask mask) {
    ImageError e;
    double sum2 = 0;
    long long n = 0;
    if (a.width != b.width || a.height != b.height) {
        ADD_FAILURE() << "image sizes differ: " << a.width << "x" << a.height << " and " << b.width << "x" << b.height;
        e.maxError = INFINITY;
        return e;
    }
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i) {
            if (!mask(i, j)) continue;
            for (int c = 0; c < 4; ++c) {
                const double x = a.pixel(i, j)[c], y = b.pixel(i, j)[c];
                double d = std::fabs(x - y);
                if (!std::isfinite(x) || !std::isfinite(y)) d = INFINITY, ++e.nonFinite;
                if (std::isfinite(d)) sum2 += d * d;
                ++n;
                if (d > e.maxError || e.worstI < 0) e.maxError = d, e.worstI = i, e.worstJ = j, e.worstChannel = c;
            }
        }
    e.rmsError = n ? std::sqrt(sum2 / double(n)) : 0;
    return e;
}

inline ImageError imageError(const Image &a, const Image &b) {
    return imageError(a, b, [](int, int) { return true; });
}

// Largest alpha over the image: a case whose image is empty would pass any comparison, so cases assert
// that something was drawn.
inline double maxAlpha(const Image &image) {
    double m = 0;
    for (size_t k = 3; k < image.rgba.size(); k += 4) m = std::max(m, double(image.rgba[k]));
    return m;
}

// ---------------------------------------------------------------------------------------------------------
// Report rows

struct Row {
    std::string caseName;
    std::string comparedWith = "oracle"; // or the reference render's name ("untranslated", ...)
    int width = 0, height = 0;
    double tolerance = 0;
    std::string toleranceReason;
    ImageError error;
    uint64_t brokenChains = 0;
    uint64_t misordered = 0; // consistent crossings walked out of chain order (RenderStats::misordered)
    double productionSeconds = 0, oracleSeconds = 0;
    std::string note;
    bool pass = false;
};

inline std::string currentTestName() {
    const ::testing::TestInfo *info = ::testing::UnitTest::GetInstance()->current_test_info();
    return info ? std::string(info->test_suite_name()) + "." + info->name() : "unknown";
}

// Writes the row to $TETSCAN_STRESS_REPORT/<test>.<case>.json (nothing if the variable is unset).
inline void recordRow(const Row &row) {
    const char *dir = std::getenv("TETSCAN_STRESS_REPORT");
    if (!dir || !*dir) return;
    const std::string test = currentTestName();
    std::string file = test + "." + row.caseName;
    for (char &ch : file)
        if (!(std::isalnum((unsigned char)ch) || ch == '.' || ch == '-' || ch == '_')) ch = '_';
    nlohmann::json j;
    j["test"] = test;
    j["case"] = row.caseName;
    j["compared_with"] = row.comparedWith;
    j["size"] = std::to_string(row.width) + "x" + std::to_string(row.height);
    j["tolerance"] = row.tolerance;
    j["tolerance_reason"] = row.toleranceReason;
    j["max_error"] = std::isfinite(row.error.maxError) ? nlohmann::json(row.error.maxError) : nlohmann::json("inf");
    j["rms_error"] = row.error.rmsError;
    j["worst_pixel"] = {row.error.worstI, row.error.worstJ, row.error.worstChannel};
    j["non_finite"] = row.error.nonFinite;
    j["broken_chains"] = row.brokenChains;
    j["misordered"] = row.misordered;
    j["production_s"] = row.productionSeconds;
    j["oracle_s"] = row.oracleSeconds;
    j["note"] = row.note;
    j["pass"] = row.pass;
    std::ofstream out(std::string(dir) + "/" + file + ".json");
    out << j.dump(1) << "\n";
    if (!out) ADD_FAILURE() << "cannot write the stress report row to " << dir;
}

// Asserts (non-fatally) error <= tolerance with the worst pixel in the message, and records the row.
inline bool expectWithin(Row row) {
    row.pass = row.error.nonFinite == 0 && row.error.maxError <= row.tolerance && row.brokenChains == 0 &&
               row.misordered == 0;
    EXPECT_EQ(row.error.nonFinite, 0) << row.caseName << ": NaN or infinite pixel values";
    EXPECT_LE(row.error.maxError, row.tolerance)
        << row.caseName << " against " << row.comparedWith << ": worst pixel (" << row.error.worstI << ", "
        << row.error.worstJ << ") channel " << row.error.worstChannel << "; tolerance: " << row.toleranceReason;
    EXPECT_EQ(row.brokenChains, 0u) << row.caseName << ": rays with lost or doubled crossings";
    EXPECT_EQ(row.misordered, 0u) << row.caseName << ": rays whose crossings are out of chain order";
    std::printf("%-44s vs %-12s %5dx%-5d max %.3g (tol %.3g) rms %.3g broken %llu misordered %llu\n",
                row.caseName.c_str(), row.comparedWith.c_str(), row.width, row.height, row.error.maxError,
                row.tolerance, row.error.rmsError, (unsigned long long)row.brokenChains,
                (unsigned long long)row.misordered);
    recordRow(row);
    return row.pass;
}

struct CaseOutcome {
    ProductionRender production;
    OracleRender oracle;
    ImageError error;
};

// Renders `scene` with production and oracle, asserts brokenChains == 0 and the error within `tolerance`
// (its size explained by `reason`), checks that the oracle's float margin covers every tetrahedron (else a
// grazing ray could be lost by the reference itself), and records the row.
// With `exactWhereItDiffers`, a pixel that differs from the oracle by more than the tolerance is held to the exact
// path of its own ray instead (exactPathReference, fuzz/fuzz_exact_ray.h): for lattices with cell data, whose rays
// in face planes and through edges are ties that the renderer resolves by its perturbation (docs/design.md) and the
// oracle's closed tets see from both sides.
inline CaseOutcome checkAgainstOracle(const std::string &caseName, const Scene &scene, double tolerance,
                                      const std::string &reason, const std::string &note = "",
                                      bool exactWhereItDiffers = false) {
    CaseOutcome out;
    out.production = renderProduction(scene);
    out.oracle = renderReference(scene);
    out.error = imageError(out.production.image,
                           exactWhereItDiffers ? exactPathReference(scene, out.production.image, out.oracle.image, tolerance)
                                               : out.oracle.image);
    EXPECT_EQ(out.oracle.stats.tetsWithoutMarginGuarantee, 0u)
        << caseName << ": the oracle cannot guarantee its candidates for tets thinner than its float margin";
    Row row;
    row.caseName = caseName;
    if (exactWhereItDiffers) row.comparedWith = "oracle, else the exact perturbed path";
    row.width = scene.camera->width();
    row.height = scene.camera->height();
    row.tolerance = tolerance;
    row.toleranceReason = reason;
    row.error = out.error;
    row.brokenChains = out.production.stats.brokenChains;
    row.misordered = out.production.stats.misordered;
    row.productionSeconds = out.production.seconds;
    row.oracleSeconds = out.oracle.seconds;
    row.note = note;
    expectWithin(row);
    return out;
}


inline const std::string kOracleReason =
    "renderer promise 1e-4 (SPEC 4) + oracle 1e-7 (docs/oracle.md)";

// Compares two production renders of the same scene up to a perturbation (the tolerance is derived by
// the caller) and records the row; brokenChains is that of the render under test.
inline void checkAgainstReference(const std::string &caseName, const std::string &referenceName,
                                  const ProductionRender &render, const ProductionRender &reference,
                                  double tolerance, const std::string &reason) {
    Row row;
    row.caseName = caseName;
    row.comparedWith = referenceName;
    row.width = render.image.width;
    row.height = render.image.height;
    row.tolerance = tolerance;
    row.toleranceReason = reason;
    row.error = imageError(render.image, reference.image);
    row.brokenChains = render.stats.brokenChains;
    row.misordered = render.stats.misordered;
    row.productionSeconds = render.seconds;
    expectWithin(row);
}

} // namespace tetscan::stress

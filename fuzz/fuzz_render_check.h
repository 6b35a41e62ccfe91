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
#include "oracle/oracle_renderer.h"
#include "render/frame_setup.h"
#include "render/scanline_renderer.h"
#include "scene/integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>

namespace tetscan {

// SPEC section 4: the accurate integrator is within 1e-4 per channel of the exact integral on every pixel,
// and the oracle is within about 1e-7 of it (docs/oracle.md), so 1e-4 against the oracle is the promise
// itself; tests/oracle_comparison_test.cpp uses the same bound.
constexpr double kFuzzOracleTolerance = 1e-4;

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

// Renders the decoded scene with the production renderer and the oracle. Checks: no exception, every
// value finite, alpha and premultiplied colours in [0, 1], no broken tet chain, and every channel of every
// pixel within kFuzzOracleTolerance of the oracle's ray, or where it is not, of the exact path of its own ray
// (fuzzExactPath: traced in rationals, a tie perturbed as production perturbs it; docs/fuzzing.md, "The exact
// ray"). The oracle is the independent reference; the exact path decides where the oracle's double clip cannot
// (a ray within rounding of a face or an edge, or exactly through one).
inline FuzzResult fuzzRender(std::string_view input) {
    const FuzzRenderCase c = decodeFuzzRenderCase(input);
    const Scene &scene = c.scene;
    const int w = scene.camera->width(), h = scene.camera->height();
    Image production, oracle;
    RenderStats stats;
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
            std::array<double, 4> p;
            for (int ch = 0; ch < 4; ++ch) p[size_t(ch)] = production.pixel(i, j)[ch];
            const FuzzExactPath exact = fuzzExactPath(scene, i, j);
            const double off = fuzzExactPathDifference(exact, p);
            if (off <= kFuzzOracleTolerance) continue;
            fuzzFail("render", "production differs from the oracle and by " + std::to_string(off) +
                                   " from the exact path of its own ray" + (exact.tie ? " (a tie)" : "") +
                                   " at pixel (" + std::to_string(i) + ", " + std::to_string(j) +
                                   "); misordered rays " + std::to_string(stats.misordered) + " (" + c.description +
                                   ")");
        }
    return {FuzzOutcome::Accepted, std::to_string(stats.fragments) + " fragments"};
}

} // namespace tetscan

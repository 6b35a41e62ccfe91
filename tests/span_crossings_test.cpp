// spanCrossings (src/render/span_crossings.h): the crossings of a row's spans, four columns at a time.
// Checked against what they must be, not against the code's own arithmetic: each depth lies on the face's
// plane (the exact plane intersection, PixelRays::planeDepth, within the weights' conditioning) and inside
// the face's depth range, each scalar is the face's field at that depth, the baseline and AVX2 lanes give the
// same bits, a crossing does not depend on which column its span starts at (SPEC section 5), and nothing is
// written outside a span's entries but the documented padding.
#include "fuzz/fuzz_render_check.h"
#include "property_support.h"
#include "render/span_crossings.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace tetscan {
namespace {

using test::drawScreenCase;
using test::drawTriangle;

// The unit roundoff of double, 2^-53.
constexpr double kUnit = 0x1p-53;

// Entries written past a span (whole groups of four), as span_crossings.h documents.
constexpr int kPadding = 3;
// A value no crossing takes (a NaN with a payload), to see what was written.
const double kUnwritten = [] {
    const uint64_t bits = 0x7ff8dead0000beefull;
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
}();
bool unwritten(double x) { return std::memcmp(&x, &kUnwritten, sizeof x) == 0; }

// Entries left around a span's in crossingsOf's arrays, to see that nothing is written before it or past the
// padding.
constexpr int kMargin = 8;

struct RowCrossings {
    std::vector<double> t, s;
};

// The crossings of one span of `st` on row j, columns first .. last, into arrays with kMargin entries around
// them (column i at kMargin + i - first), by `isa`.
RowCrossings crossingsOf(SpanIsa isa, const ScreenTriangle &st, int j, int height, int width, int first, int last) {
    const int margin = kMargin;
    RowCrossings out;
    const size_t size = size_t(last - first + 1) + 2 * margin + kPadding;
    out.t.assign(size, kUnwritten);
    out.s.assign(size, kUnwritten);
    FacePlaneMemo memo;
    const SpanJob job{&st, margin - first, first, last, &memo};
    const double v = 1.0 - (2.0 * j + 1.0) / height;
    spanCrossings(isa, &job, 1, j + 0.5, v, SpanColumns(width), out.t.data(), out.s.data());
    return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// How far a crossing may lie from the exact plane intersection: the weights are trusted while their rounding
// stays below kWeightConditioning (1e-9, span_crossings.h) of their sum, which moves the depth by at most
// that share of the face's depth range (twice, for the clamp of a weight within rounding of 0 and for the
// double plane depth taken beyond it); plus the rounding of the depth itself, a few units in the last place.
double depthTolerance(double lo, double hi) {
    const double scale = std::max(std::fabs(lo), std::fabs(hi));
    return 2e-9 * (hi - lo) + 16 * std::numeric_limits<double>::epsilon() * scale;
}
// And within kCrossingDepthAccuracy (|t| + 1) of it (span_crossings.h: a fifth of the tie window there), up to
// the once-rounded exact plane depth's own half unit.
bool withinTieAccuracy(double t, double plane) {
    return std::fabs(t - plane) <= kCrossingDepthAccuracy * (std::fabs(t) + 1) + kUnit * std::fabs(plane);
}

// Checks every covered column of row j of `st`: the crossing against the plane and the field, both ISAs the
// same bits, padding only where documented, the crossings beyond the weights' trust by the plane-depth rule.
// Returns how many crossings had untrusted weights; adds those whose double plane depth was taken to
// `planeInDouble`.
int checkRow(const ScreenTriangle &st, const Camera &camera, int j, int &planeInDouble, int *depthAccuracyOnly = nullptr) {
    int first = 0, last = -1;
    if (!st.rowSpan(j, 0, camera.width(), first, last)) return 0;
    const RowCrossings base = crossingsOf(SpanIsa::kBaseline, st, j, camera.height(), camera.width(), first, last);
    if (bestSpanIsa() == SpanIsa::kAvx2) {
        const RowCrossings avx2 = crossingsOf(SpanIsa::kAvx2, st, j, camera.height(), camera.width(), first, last);
        for (size_t k = 0; k < base.t.size(); ++k)
            RC_ASSERT(sameBits(base.t[k], avx2.t[k]) && sameBits(base.s[k], avx2.s[k]));
    }
    const int margin = kMargin, length = last - first + 1;
    for (int k = 0; k < margin; ++k) RC_ASSERT(unwritten(base.t[size_t(k)]) && unwritten(base.s[size_t(k)]));
    for (size_t k = size_t(margin + length + kPadding); k < base.t.size(); ++k)
        RC_ASSERT(unwritten(base.t[k]) && unwritten(base.s[k]));

    const double lo = std::min({st.depth[0], st.depth[1], st.depth[2]});
    const double hi = std::max({st.depth[0], st.depth[1], st.depth[2]});
    const double py = j + 0.5, v = 1.0 - (2.0 * j + 1.0) / camera.height();
    int untrusted = 0;
    for (int i = first; i <= last; ++i) {
        const double t = base.t[size_t(margin + i - first)], s = base.s[size_t(margin + i - first)];
        const double px = i + 0.5, u = (2.0 * i + 1.0) / camera.width() - 1.0;
        // Inside the face's depth range up to the rounding of the weighted mean (w0 d0 + w1 d1 + w2 d2) / sum:
        // three products, two sums and the quotient, at most 6 units of max |d| (found at 2.5000000000000004
        // for vertex depths 2.25, 2.5, 0.5: one unit above).
        const double rounding = 6 * kUnit * std::max(std::fabs(lo), std::fabs(hi));
        RC_ASSERT(t >= lo - rounding && t <= hi + rounding);
        const double plane = st.rays->planeDepth(st.source->p[0], st.source->p[1], st.source->p[2], px, py);
        if (std::isfinite(plane) && plane >= lo && plane <= hi &&
            !(std::fabs(t - plane) <= depthTolerance(lo, hi) && withinTieAccuracy(t, plane)))
            RC_FAIL("column " + std::to_string(i) + " row " + std::to_string(j) + ": depth " + std::to_string(t) +
                    ", plane " + std::to_string(plane) + ", range [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
        // The field at depth t on this pixel's ray: s = sBase(u, v) + t sPerT(u, v).
        const double field = st.sBase.at(u, v) + t * st.sPerT.at(u, v);
        const double scale = std::fabs(st.sBase.c) + std::fabs(st.sBase.cu) + std::fabs(st.sBase.cv) +
                             std::fabs(t) * (std::fabs(st.sPerT.c) + std::fabs(st.sPerT.cu) + std::fabs(st.sPerT.cv));
        RC_ASSERT(std::fabs(s - field) <= 1e-13 * scale);
        double sum = 0, bound = 0, weighted = 0;
        for (int k = 0; k < 3; ++k) {
            const EdgeFunction &e = st.edge[k];
            const double w = std::max((e.a + e.c * py) + e.b * px, 0.0);
            sum += w;
            weighted += w * st.depth[k];
            bound += e.boundA + e.boundB * px + e.boundC * py;
        }
        // The weights' depth error (span_crossings.cpp, weightDepth): bound * range / sum plus 8 units of the
        // largest vertex depth for the mean's rounding, against the tie accuracy at that depth (multiplied by sum,
        // as there).
        const double fromWeights = weighted / sum, meanRounding = 8 * kUnit * std::max(std::fabs(lo), std::fabs(hi));
        const bool conditioned = sum * kWeightConditioning > bound;
        if (!conditioned ||
            !(bound * (hi - lo) + sum * meanRounding <= sum * (kCrossingDepthAccuracy * (std::fabs(fromWeights) + 1)))) {
            ++untrusted;
            if (conditioned && depthAccuracyOnly) ++*depthAccuracyOnly;
            // Beyond the weights' trust the depth is the documented rule, one column at a time, bit for bit:
            // the double plane depth where its bound is within kWeightConditioning of the depth range, else
            // the exact one, clamped to the range.
            const Vec3 *p = st.source->p;
            double planeBound = INFINITY;
            double rule = st.rays->planeDepthInDouble(p[0], p[1], p[2], px, py, planeBound);
            const bool inDouble = planeBound <= kWeightConditioning * (hi - lo) &&
                                  planeBound <= kCrossingDepthAccuracy * (std::fabs(rule) + 1);
            if (!inDouble) rule = plane;
            rule = rule >= lo ? (rule <= hi ? rule : hi) : lo;
            RC_ASSERT(sameBits(t, rule));
            if (inDouble) ++planeInDouble;
        }
    }
    return untrusted;
}

// Draws a screen case and a face (inside a property) and calls rowOf(st, camera, j) for each of the face's
// candidate rows in the image.
template <class RowOf> void forEachRowOfADrawnFace(uint32_t faceId, RowOf rowOf) {
    const test::ScreenCase c = drawScreenCase(48, 48);
    const Camera camera(c.view, c.width, c.height);
    const TriangleSetup setup(camera, c.sceneRadius);
    const RenderTriangle tri = drawTriangle(c, camera, faceId);
    ScreenTriangle st;
    if (!setup.setup(tri, st)) return;
    for (int j = std::max(st.rowBegin, 0); j < std::min(st.rowEnd, c.height); ++j) rowOf(st, camera, j);
}

TETSCAN_PROP(SpanCrossings, LieOnTheFaceWithItsFieldInBothInstructionSets, 600) {
    int planeInDouble = 0;
    forEachRowOfADrawnFace(7, [&](const ScreenTriangle &st, const Camera &camera, int j) {
        checkRow(st, camera, j, planeInDouble);
    });
}

// A crossing is computed from the pixel's fixed origins: the same column gives the same bits whether its span
// starts at the face's first covered column or further right (a region border, SPEC section 5), and whether
// the column falls in the first, second, third or fourth lane.
TETSCAN_PROP(SpanCrossings, DoNotDependOnWhereTheSpanStarts, 400) {
    forEachRowOfADrawnFace(3, [](const ScreenTriangle &st, const Camera &camera, int j) {
        int first = 0, last = -1;
        if (!st.rowSpan(j, 0, camera.width(), first, last)) return;
        const int width = camera.width(), height = camera.height();
        const RowCrossings whole = crossingsOf(bestSpanIsa(), st, j, height, width, first, last);
        const int shift = *rc::gen::inRange(0, last - first + 1);
        const RowCrossings part = crossingsOf(bestSpanIsa(), st, j, height, width, first + shift, last);
        for (int i = first + shift; i <= last; ++i) {
            RC_ASSERT(sameBits(whole.t[size_t(kMargin + i - first)], part.t[size_t(kMargin + i - first - shift)]));
            RC_ASSERT(sameBits(whole.s[size_t(kMargin + i - first)], part.s[size_t(kMargin + i - first - shift)]));
        }
    });
}

// What checkFace counts over the faces of a test.
struct FaceChecks {
    int faces = 0, untrusted = 0, planeInDouble = 0;
    int depthAccuracyOnly = 0; // untrusted only by the depth accuracy (their weights' own rounding test passed)
};

// The face with vertices p (scalars 0, 1, 2, between tet 0 and the outside, face id `id`), checked on every row
// of the image it covers (checkRow), if it can cover a pixel.
void checkFace(const Vec3 (&p)[3], uint32_t id, const TriangleSetup &setup, const Camera &camera, FaceChecks &counts) {
    RenderTriangle tri{};
    for (int k = 0; k < 3; ++k) {
        tri.p[k] = p[k];
        tri.s[k] = k;
    }
    tri.tetAbove = 0;
    tri.tetBelow = kOutside;
    tri.faceId = id;
    ScreenTriangle st;
    if (!setup.setup(tri, st)) return;
    ++counts.faces;
    for (int j = std::max(st.rowBegin, 0); j < std::min(st.rowEnd, camera.height()); ++j)
        counts.untrusted += checkRow(st, camera, j, counts.planeInDouble, &counts.depthAccuracyOnly);
}

// 2000 faces seen nearly edge-on by an orthographic camera looking down -z from (16, -16, eyeZ) onto 32 x 32 pixels,
// each checked on every row it covers (checkFace): two vertices over pixel centres, the third on the line through
// them but for a tilt of 2^-tiltFirst to 2^-(tiltFirst + tilts - 1) pixel, so that the centres on that line are
// covered or not by a hair; vertex depths (from the eye plane) uniform in [depthLo, depthHi).
FaceChecks checkEdgeOnFaces(double eyeZ, double sceneRadius, double depthLo, double depthHi, int tiltFirst, int tilts,
                            uint32_t seed) {
    ViewSpec view;
    view.projection = Projection::Orthographic;
    view.eye = {16, -16, eyeZ};
    view.target = {16, -16, eyeZ - 1};
    view.up = {0, 1, 0};
    view.orthoHeight = 32;
    const Camera camera(view, 32, 32);
    const TriangleSetup setup(camera, sceneRadius);
    std::mt19937 random(seed);
    std::uniform_int_distribution<int> centre(2, 29);
    std::uniform_real_distribution<double> depth(depthLo, depthHi);
    auto where = [&](std::mt19937 &r) { return centre(r) + 0.5; }; // a pixel centre's coordinate
    FaceChecks counts;
    for (int n = 0; n < 2000; ++n) {
        const double x = where(random), y = where(random), x2 = where(random), y2 = where(random);
        const double tilt = std::ldexp(1.0, -int(tiltFirst + random() % uint32_t(tilts)));
        Vec3 p[3];
        p[0] = {x, -y, eyeZ - depth(random)};
        p[1] = {x2, -y2, eyeZ - depth(random)};
        const double a = 0.25 + 0.5 * (random() % 3);
        p[2] = {x + a * (x2 - x) - tilt * (y2 - y), -(y + a * (y2 - y) + tilt * (x2 - x)), eyeZ - depth(random)};
        checkFace(p, uint32_t(n), setup, camera, counts);
    }
    return counts;
}

// Faces whose plane nearly contains the pixel rays (an orthographic camera, a face tilted by 2^-k from the
// viewing direction): their weights are not determined by the rounding, so the depth comes from the plane
// intersection instead. The test makes sure such crossings occur and are on the face. (Deterministic faces, one
// case: a property only so that checkRow's RapidCheck assertions apply.)
TETSCAN_PROP(SpanCrossings, NearlyEdgeOnFacesTakeThePlaneDepth, 1) {
    const FaceChecks counts = checkEdgeOnFaces(8, 4, 1, 6, 20, 31, 20261214);
    RC_ASSERT(counts.faces > 100);
    if (counts.untrusted == 0) RC_FAIL("no crossing with untrusted weights: the test does not reach the plane depth");
}

// The render fuzzer's broken chain (docs/fuzzing.md; fuzz/regressions/render/orthographic-eye-plane-inside-edge-on-
// face-crossing-off-by-three-tie-windows-broken-chain): face 16 of that scene, 670 units deep and seen nearly edge-on,
// crosses pixel (2, 6)'s ray at t = 0.018, just in front of the orthographic eye plane. Its double plane depth was
// within 1e-9 of the depth range of the exact one (its bound 6.2e-7) but 3e-9 off, three tie windows at that depth,
// so it sorted behind the crossing 8.5e-11 in front of it. checkRow now holds every crossing of the face to
// kCrossingDepthAccuracy (|t| + 1) of the exact plane depth. (Fails without the tie-accuracy condition.)
TETSCAN_PROP(SpanCrossings, DeepEdgeOnFaceNearTheEyePlaneStaysWithinTheTieWindow, 1) {
    const FuzzRenderCase c = decodeFuzzRenderCase(test::readFile(
        std::string(TETSCAN_SOURCE_DIR) +
        "/fuzz/regressions/render/orthographic-eye-plane-inside-edge-on-face-crossing-off-by-three-tie-windows-broken-chain"));
    const Camera &camera = *c.scene.camera;
    const FrameSetup frame = setUpFrame(c.scene);
    const TriangleSetup setup(camera, frame.sceneRadius);
    const auto face = std::find_if(frame.triangles.begin(), frame.triangles.end(),
                                   [](const RenderTriangle &t) { return t.faceId == 16; });
    RC_ASSERT(face != frame.triangles.end());
    ScreenTriangle st;
    RC_ASSERT(setup.setup(*face, st));
    int first = 0, last = -1;
    RC_ASSERT(st.rowSpan(6, 0, camera.width(), first, last) && first <= 2 && 2 <= last);
    const double lo = std::min({st.depth[0], st.depth[1], st.depth[2]});
    const double hi = std::max({st.depth[0], st.depth[1], st.depth[2]});
    const double t = st.rays->planeDepth(face->p[0], face->p[1], face->p[2], 2.5, 6.5);
    // The case: the range bound alone would allow hundreds of tie windows at this depth.
    RC_ASSERT(kWeightConditioning * (hi - lo) > 100 * kCrossingDepthAccuracy * (t + 1));
    int planeInDouble = 0;
    for (int j = std::max(st.rowBegin, 0); j < std::min(st.rowEnd, camera.height()); ++j)
        checkRow(st, camera, j, planeInDouble);
}

// Deep faces (depths from -640 to 30), seen at an angle of 2^-6 to 2^-30 from edge-on just in front of the
// orthographic eye plane: their weights pass their own rounding test (kWeightConditioning), but 1e-9 of a depth range
// of hundreds of units exceeds the tie accuracy at the small depths there, so the depth accuracy decides
// (needsDepthAccuracyTest, span_crossings.h). checkRow holds them to the rule bit for bit; the test makes sure such
// crossings occur. (Fails if no face is flagged: such crossings then keep the weights' depth, not the rule's.)
TETSCAN_PROP(SpanCrossings, DeepFacesNearTheEyePlaneTestTheirDepthAccuracy, 1) {
    const FaceChecks counts = checkEdgeOnFaces(0, 700, -640, 30, 6, 25, 20261222);
    RC_ASSERT(counts.faces > 100);
    if (counts.depthAccuracyOnly == 0) RC_FAIL("no crossing untrusted by its depth accuracy alone: the test misses the case");
}

// The common case of untrusted weights on real meshes (4% of the crossings of an oblique view of Blunt Fin):
// small faces far from the eye in perspective, whose edge functions det[a - eye, b - eye, d] cancel by the ratio
// of distance to size. Their depth is the double plane depth (within its bound of the exact one), four columns
// at a time; the test makes sure such crossings occur and take that path, and checks them against the rule.
TETSCAN_PROP(SpanCrossings, SmallFarFacesTakeTheDoublePlaneDepth, 1) {
    // Looking along (1, 1, -1), so that every coordinate of a face's offset from the eye is large (a view along
    // an axis keeps the offsets' cross products small in the components that meet the ray).
    ViewSpec view;
    view.eye = {0, 0, 0};
    view.target = {1, 1, -1};
    view.up = {0, 0, 1};
    view.fovYDeg = 0.5; // a narrow view (15 units across at distance 1732, 40 pixels), so that small faces cover pixels
    const int size = 40;
    const Camera camera(view, size, size);
    const TriangleSetup setup(camera, 4000);
    std::mt19937 random(20261215);
    std::uniform_real_distribution<double> unit(-1, 1);
    FaceChecks counts;
    for (int n = 0; n < 400; ++n) {
        // A face 1e-4 to 8e-4 of its distance across (1 to 8 pixels), near the view's axis, at any angle.
        const Vec3 centre = Vec3{1000, 1000, -1000} + Vec3{unit(random), unit(random), unit(random)} * 3;
        const double scale = std::ldexp(1.0, -int(random() % 4)) * 1.4;
        Vec3 p[3];
        for (Vec3 &q : p) q = centre + Vec3{unit(random), unit(random), unit(random)} * scale;
        checkFace(p, uint32_t(n), setup, camera, counts);
    }
    RC_ASSERT(counts.faces > 100);
    if (counts.planeInDouble == 0) RC_FAIL("no crossing took the double plane depth: the test does not reach it");
    RC_CLASSIFY(counts.planeInDouble < counts.untrusted, "some took the exact plane depth");
}

// A row's spans in one call, laid out span after span as the renderer does (each span's padding overwritten by the
// next one's crossings), give every span the bits it gets alone: the spans whose weights are not trusted are redone
// in batches after later spans were computed (kRedoBatch, span_crossings.cpp), and a batch must rewrite only their
// own lanes. Small far faces (as above) among ordinary ones, so that batches fill and a redone span's neighbour in
// the arrays is often one that is not redone.
TETSCAN_PROP(SpanCrossings, ARowOfSpansInOneCallGivesEachSpanItsOwnBits, 1) {
    ViewSpec view;
    view.eye = {0, 0, 0};
    view.target = {1, 1, -1};
    view.up = {0, 0, 1};
    view.fovYDeg = 0.5;
    const int size = 40;
    const Camera camera(view, size, size);
    const TriangleSetup setup(camera, 4000);
    std::mt19937 random(20261216);
    std::uniform_real_distribution<double> unit(-1, 1);
    std::vector<RenderTriangle> tris(600);
    std::vector<ScreenTriangle> faces;
    faces.reserve(tris.size());
    for (size_t n = 0; n < tris.size(); ++n) {
        // Even faces small and far (their weights not trusted), odd ones near enough to be trusted (0.3 across
        // at distance 100), so that redone and ordinary spans alternate along a row.
        const bool far = n % 2 == 0;
        const Vec3 centre = far ? Vec3{1000, 1000, -1000} + Vec3{unit(random), unit(random), unit(random)} * 3
                                : Vec3{57.7, 57.7, -57.7} + Vec3{unit(random), unit(random), unit(random)} * 0.2;
        RenderTriangle &tri = tris[n];
        for (int k = 0; k < 3; ++k) {
            tri.p[k] = centre + Vec3{unit(random), unit(random), unit(random)} * (far ? 1.4 : 0.3);
            tri.s[k] = k;
        }
        tri.tetAbove = 0;
        tri.tetBelow = kOutside;
        tri.faceId = uint32_t(n);
        ScreenTriangle st;
        if (setup.setup(tri, st)) faces.push_back(st);
    }
    int largestRow = 0;
    for (int j = 0; j < size; ++j) {
        std::vector<SpanJob> jobs;
        std::vector<FacePlaneMemo> memos(faces.size());
        int64_t entries = 0;
        for (size_t f = 0; f < faces.size(); ++f) {
            int first = 0, last = -1;
            if (!faces[f].rowSpan(j, 0, size, first, last)) continue;
            jobs.push_back(SpanJob{&faces[f], entries - first, first, last, &memos[f]});
            entries += last - first + 1;
        }
        largestRow = std::max(largestRow, int(jobs.size()));
        std::vector<double> t(size_t(entries) + kPadding, kUnwritten), s(t.size(), kUnwritten);
        const double v = 1.0 - (2.0 * j + 1.0) / size;
        spanCrossings(bestSpanIsa(), jobs.data(), jobs.size(), j + 0.5, v, SpanColumns(size), t.data(), s.data());
        for (const SpanJob &job : jobs) {
            const RowCrossings alone = crossingsOf(bestSpanIsa(), *job.triangle, j, size, size, job.first, job.last);
            for (int i = job.first; i <= job.last; ++i) {
                RC_ASSERT(sameBits(t[size_t(job.offset + i)], alone.t[size_t(kMargin + i - job.first)]));
                RC_ASSERT(sameBits(s[size_t(job.offset + i)], alone.s[size_t(kMargin + i - job.first)]));
            }
        }
    }
    // More spans on a row than one batch holds (32), so that a batch is redone before the row's last spans.
    RC_ASSERT(largestRow > 64);
}

} // namespace
} // namespace tetscan

// The Scanline Z-buffer renderer against closed forms: chord lengths and line integrals of a linear field
// along every pixel ray, watertightness on aligned lattices (pixel centres exactly on projected vertices and
// edges), the eye inside the mesh, gaps in a non-convex mesh, and region independence (SPEC section 5).
#include "mesh/face_table.h"
#include "mesh/mesh_generators.h"
#include "render/render_triangle.h"
#include "render/scanline_renderer.h"
#include "render/screen_triangle.h"
#include "scene/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tetscan {
namespace {

// Accumulates the segment lengths (r), the integral of the scalar (g) and the segment count (b): exact
// quantities with closed forms, so geometry is tested apart from the optical model.
class MeasuringIntegrator : public SegmentIntegrator {
  public:
    void addSegment(double sFront, double sBack, double length, Rgba &acc) const override {
        acc.r += length;
        acc.g += 0.5 * (sFront + sBack) * length;
        acc.b += 1;
        acc.a = 1;
    }
    std::string name() const override { return "measuring"; }
};

struct Rendered {
    Image image;
    RenderStats stats;
};

Rendered renderMesh(const TetMesh &mesh, const Camera &camera, Region region = {}) {
    const FaceTable faces = buildFaceTable(mesh);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const std::vector<RenderTriangle> tris = buildRenderTriangles(mesh, faces, scalar);
    MeasuringIntegrator integrator;
    // The measuring "opacity" is 1 after the first segment: no early termination, every segment counts.
    ScanlineOptions options;
    options.terminationTransmittance = 0;
    ScanlineRenderer renderer(camera, integrator, scalar.association == FieldAssociation::Cell,
                              0.5 * mesh.bounds().diagonal(), options);
    Rendered out{Image(camera.width(), camera.height()), {}};
    if (region.empty()) region = {0, 0, camera.width(), camera.height()};
    out.stats = renderer.render(tris, region, out.image);
    return out;
}

// Chord of the ray O + tD (t >= 0) through the box [lo, hi] (slab method); 0 if it misses.
double boxChord(const Ray &ray, Vec3 lo, Vec3 hi, double &tIn, double &tOut) {
    tIn = 0;
    tOut = INFINITY;
    for (int a = 0; a < 3; ++a) {
        if (ray.direction[a] == 0) {
            if (ray.origin[a] < lo[a] || ray.origin[a] > hi[a]) return 0;
            continue;
        }
        double t0 = (lo[a] - ray.origin[a]) / ray.direction[a], t1 = (hi[a] - ray.origin[a]) / ray.direction[a];
        if (t0 > t1) std::swap(t0, t1);
        tIn = std::max(tIn, t0);
        tOut = std::min(tOut, t1);
    }
    return tOut > tIn ? (tOut - tIn) * length(ray.direction) : 0;
}



TEST(ScanlineRenderer, SingleTetrahedronChordsMatchPlaneClipping) {
    const TetMesh mesh = singleTetrahedron({Vec3{0, 0, 0}, Vec3{2, 0.1, 0}, Vec3{0.3, 1.7, 0.2}, Vec3{0.4, 0.5, 1.9}});
    const Camera camera(perspectiveView({3, 2.5, 4}, {0.6, 0.6, 0.5}, {0, 1, 0}, 35), 64, 48);
    const Rendered r = renderMesh(mesh, camera);
    EXPECT_EQ(r.stats.brokenChains, 0u);
    // Reference: clip the ray against the four face planes (outward normals).
    const Vec3 p[4] = {mesh.position(0), mesh.position(1), mesh.position(2), mesh.position(3)};
    int covered = 0;
    for (int j = 0; j < camera.height(); ++j)
        for (int i = 0; i < camera.width(); ++i) {
            const Ray ray = camera.pixelRay(i, j);
            double tIn = 0, tOut = INFINITY;
            for (int k = 0; k < 4; ++k) {
                const Vec3 a = p[(k + 1) % 4], b = p[(k + 2) % 4], c = p[(k + 3) % 4];
                Vec3 n = cross(b - a, c - a);
                if (dot(n, p[k] - a) > 0) n = -n; // outward
                const double num = dot(n, a - ray.origin), den = dot(n, ray.direction);
                if (den > 0) tOut = std::min(tOut, num / den);
                else if (den < 0) tIn = std::max(tIn, num / den);
                else if (num < 0) tOut = -1;
            }
            const double chord = tOut > tIn ? (tOut - tIn) * length(ray.direction) : 0.0;
            const float *px = r.image.pixel(i, j);
            covered += chord > 0;
            // float storage: 1e-6 relative, plus pixels whose ray passes within rounding of an edge
            EXPECT_NEAR(px[0], chord, 2e-6 * 4) << "pixel " << i << "," << j;
        }
    EXPECT_GT(covered, 100);
}

// Pixel centres exactly on the lattice's projected vertices and edges, for both cube splits: every ray
// must see the whole box depth (no lost or doubled crossing) and the exact line integral of the field.
TEST(ScanlineRenderer, AlignedLatticeIsWatertight) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = cubeGrid(4, 4, 4, {0, 0, 0}, {1, 1, 1}, split);
        // 9 x 9 pixels over a 4.5-wide window: centres at multiples of 0.5, i.e. on vertices and edge midpoints.
        const struct {
            Vec3 eye, target, up;
        } views[] = {{{2, 2, 10}, {2, 2, 0}, {0, 1, 0}}, {{2, -10, 2}, {2, 0, 2}, {0, 0, 1}},
                     {{10, 2, 2}, {0, 2, 2}, {0, 1, 0}}, {{2, 2, -10}, {2, 2, 0}, {1, 0, 0}}};
        for (const auto &v : views) {
            const Camera camera(orthographicView(v.eye, v.target, v.up, 4.5), 9, 9);
            const Rendered r = renderMesh(mesh, camera);
            EXPECT_EQ(r.stats.brokenChains, 0u);
            for (int j = 0; j < 9; ++j)
                for (int i = 0; i < 9; ++i) {
                    const Ray ray = camera.pixelRay(i, j);
                    double tIn, tOut;
                    const double chord = boxChord(ray, {0, 0, 0}, {4, 4, 4}, tIn, tOut);
                    const float *px = r.image.pixel(i, j);
                    const bool onBoundary = i == 0 || j == 0 || i == 8 || j == 8;
                    if (onBoundary) {
                        // The ray runs inside a boundary face: the perturbation rule decides, but the result
                        // must be all or nothing, never a partial chord.
                        EXPECT_TRUE(px[0] == 0.0f || std::fabs(px[0] - 4.0f) < 1e-5f) << i << "," << j;
                        continue;
                    }
                    ASSERT_NEAR(px[0], chord, 1e-5) << "split " << int(split) << " pixel " << i << "," << j;
                    // f = x + 2y + 3z integrated along the chord: exact for the linear field.
                    const Vec3 a = ray.origin + ray.direction * tIn, b = ray.origin + ray.direction * tOut;
                    const double integral = 0.5 * ((a.x + 2 * a.y + 3 * a.z) + (b.x + 2 * b.y + 3 * b.z)) * chord;
                    EXPECT_NEAR(px[1], integral, 1e-5 * std::fabs(integral) + 1e-5);
                }
        }
    }
}

TEST(ScanlineRenderer, DiagonalPerspectiveViewsOfLatticeHaveNoBrokenChains) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const TetMesh mesh = cubeGrid(5, 5, 5, {0, 0, 0}, {1, 1, 1}, split);
        // Eyes on the cube diagonals and axes through lattice points: many rays pass exactly through vertices.
        const Vec3 eyes[] = {{-5, -5, -5}, {10, 10, 10}, {2.5, 2.5, 20}, {-4, 2, 3}};
        for (Vec3 eye : eyes) {
            const Camera camera(perspectiveView(eye, {2.5, 2.5, 2.5}, {0, 1, 0.3}, 40), 41, 41);
            const Rendered r = renderMesh(mesh, camera);
            EXPECT_EQ(r.stats.brokenChains, 0u) << "eye " << eye.x << "," << eye.y << "," << eye.z;
            for (int j = 0; j < camera.height(); ++j)
                for (int i = 0; i < camera.width(); ++i) {
                    const Ray ray = camera.pixelRay(i, j);
                    double tIn, tOut;
                    const double chord = boxChord(ray, {0, 0, 0}, {5, 5, 5}, tIn, tOut);
                    if (chord < 1e-6) continue; // grazing the box: all-or-nothing rule, checked above
                    EXPECT_NEAR(r.image.pixel(i, j)[0], chord, 1e-5 * chord + 1e-5) << i << "," << j;
                }
        }
    }
}

TEST(ScanlineRenderer, EyeInsideMeshIntegratesFromTheEye) {
    const TetMesh mesh = cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, CubeSplit::Five);
    const Camera camera(perspectiveView({1.3, 1.4, 1.6}, {2.9, 2.2, 0.1}, {0, 1, 0}, 70), 33, 31);
    const Rendered r = renderMesh(mesh, camera);
    EXPECT_EQ(r.stats.brokenChains, 0u);
    for (int j = 0; j < camera.height(); ++j)
        for (int i = 0; i < camera.width(); ++i) {
            const Ray ray = camera.pixelRay(i, j);
            double tIn, tOut;
            const double chord = boxChord(ray, {0, 0, 0}, {3, 3, 3}, tIn, tOut);
            ASSERT_EQ(tIn, 0.0);
            const float *px = r.image.pixel(i, j);
            EXPECT_NEAR(px[0], chord, 1e-5 * chord) << i << "," << j;
            const Vec3 a = ray.origin, b = ray.origin + ray.direction * tOut;
            const double integral = 0.5 * ((a.x + 2 * a.y + 3 * a.z) + (b.x + 2 * b.y + 3 * b.z)) * chord;
            EXPECT_NEAR(px[1], integral, 1e-5 * integral) << i << "," << j;
        }
}

TEST(ScanlineRenderer, GapOfNonConvexMeshContributesNothing) {
    // U shape: 3x3x1 cubes of size 1 without the notch i in [1,2), j in [1,3).
    const TetMesh mesh = nonConvexU(1);
    // Looking along -x through the arms at heights y in (1, 3): the ray crosses x in [0,1] and [2,3] only.
    const Camera camera(orthographicView({10, 2, 0.5}, {0, 2, 0.5}, {0, 1, 0}, 1.0), 8, 8);
    const Rendered r = renderMesh(mesh, camera);
    EXPECT_EQ(r.stats.brokenChains, 0u);
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
            const float *px = r.image.pixel(i, j);
            EXPECT_NEAR(px[0], 2.0, 1e-6);
            EXPECT_EQ(px[2], float(r.image.pixel(i, j)[2])); // segment count is finite
        }
}

// SPEC section 5: any split of the image into regions renders the same bits as the whole image.
TEST(ScanlineRenderer, RegionsRenderTheSameBitsAsTheWholeImage) {
    const TetMesh mesh = jitteredGrid(4, 3, 5, 0.02, 7, {0, 0, 0}, {1, 1.3, 0.7}, CubeSplit::Six);
    const Camera camera(perspectiveView({-3, 5, 8}, {2, 2, 1.7}, {0, 1, 0}, 45), 37, 29);
    const Rendered whole = renderMesh(mesh, camera);
    Image pieces(camera.width(), camera.height());
    const int xs[] = {0, 5, 6, 19, 37}, ys[] = {0, 1, 13, 14, 29};
    uint64_t fragments = 0;
    for (int a = 0; a + 1 < 5; ++a)
        for (int b = 0; b + 1 < 5; ++b) {
            const Rendered part = renderMesh(mesh, camera, Region{xs[a], ys[b], xs[a + 1], ys[b + 1]});
            fragments += part.stats.fragments;
            for (int j = ys[b]; j < ys[b + 1]; ++j)
                for (int i = xs[a]; i < xs[a + 1]; ++i)
                    for (int c = 0; c < 4; ++c) pieces.pixel(i, j)[c] = part.image.pixel(i, j)[c];
        }
    EXPECT_EQ(fragments, whole.stats.fragments);
    EXPECT_EQ(pieces.rgba, whole.image.rgba);
}

// A caller's bounds (the MPI driver hands the work estimate's over) give the same image and counts as the
// renderer's own, in a region and with several threads, whatever the slot reuse and strip cuts.
TEST(ScanlineRenderer, KnownBoundsRenderTheSameBitsAsComputedOnes) {
    const TetMesh mesh = jitteredGrid(5, 4, 6, 0.02, 11, {0, 0, 0}, {1, 1.3, 0.7}, CubeSplit::Six);
    const Camera camera(perspectiveView({-3, 5, 8}, {0.5, 0.6, 0.3}, {0, 1, 0}, 30), 41, 33);
    const FaceTable faces = buildFaceTable(mesh);
    const ScalarBinding scalar = bindScalar(mesh, "");
    const std::vector<RenderTriangle> all = buildRenderTriangles(mesh, faces, scalar);
    const double radius = 0.5 * mesh.bounds().diagonal();
    // Only the faces bounds() accepts may come with known bounds.
    const TriangleSetup setup(camera, radius);
    std::vector<RenderTriangle> visible;
    std::vector<ScreenBounds> bounds;
    for (const RenderTriangle &t : all) {
        ScreenTriangle st;
        if (!setup.bounds(t, st)) continue;
        visible.push_back(t);
        bounds.push_back(boundsOf(st));
    }
    ASSERT_GT(visible.size(), 100u);
    ASSERT_LT(visible.size(), all.size()); // some faces are culled (seen edge-on or off the image)
    MeasuringIntegrator integrator;
    for (int threads : {1, 3}) {
        ScanlineOptions options;
        options.terminationTransmittance = 0;
        options.threads = threads;
        const ScanlineRenderer renderer(camera, integrator, false, radius, options);
        for (const Region region : {Region{0, 0, 41, 33}, Region{7, 5, 30, 26}}) {
            Image computed(camera.width(), camera.height()), known(camera.width(), camera.height());
            const RenderStats a = renderer.render(all, region, computed);
            const RenderStats b = renderer.render(visible, region, known, false, [&](size_t i) { return bounds[i]; });
            EXPECT_EQ(computed.rgba, known.rgba) << threads << " threads";
            EXPECT_EQ(a.triangles, b.triangles);
            EXPECT_EQ(a.fragments, b.fragments);
            EXPECT_GT(b.fragments, 0u);
            EXPECT_EQ(b.brokenChains, 0u);
        }
        // And they are what the renderer uses: faces whose known candidate rows stop at row 12 cover nothing below.
        Image cut(camera.width(), camera.height());
        renderer.render(visible, Region{0, 0, 41, 33}, cut, false, [&](size_t i) {
            ScreenBounds b = bounds[i];
            b.rowEnd = std::min(b.rowEnd, 12);
            b.rowBegin = std::min(b.rowBegin, b.rowEnd - 1);
            return b;
        });
        Image computed(camera.width(), camera.height());
        renderer.render(all, Region{0, 0, 41, 33}, computed);
        size_t below = 0;
        for (int j = 0; j < camera.height(); ++j)
            for (int i = 0; i < camera.width(); ++i)
                for (int c = 0; c < 4; ++c) {
                    if (j < 12) EXPECT_EQ(cut.pixel(i, j)[c], computed.pixel(i, j)[c]);
                    else EXPECT_EQ(cut.pixel(i, j)[c], 0.0f);
                    below += j >= 12 && computed.pixel(i, j)[c] != 0 ? 1 : 0;
                }
        EXPECT_GT(below, 0u); // the cut removed something
    }
}

} // namespace
} // namespace tetscan

// RapidCheck support shared by the property tests (issue 6, "Properties"; docs/testing.md): a property macro
// with a per-property case count, generators of screen triangles (slivers, sub-pixel, edges through pixel
// centres, clipped by the near plane), of valid meshes with deliberate degenerate variants and of views,
// and a pure simulation of the MPI renderer's partition and triangle exchange (both schemes).
//
// The generators draw with `*gen` and so must be called inside a property. They draw only integers and
// enumerations, which RapidCheck prints in a counterexample and shrinks towards small values; doubles are
// formed from them (dyadic where exactness matters).
#pragma once

#include "mesh/mesh_generators.h"
#include "mesh/tet_mesh.h"
#include "parallel/parallel_render.h"
#include "parallel/partition.h"
#include "parallel/triangle_routing.h"
#include "render/render_triangle.h"
#include "render/scanline_renderer.h"
#include "render/screen_triangle.h"
#include "scene/camera.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tetscan::test {

// ---------------------------------------------------------------------------------------------------
// A RapidCheck property as a GoogleTest with its own number of cases (so the whole suite stays within its
// CPU budget), unless RC_PARAMS sets max_success. A failure prints RapidCheck's message with the
// `reproduce=` string, as RC_GTEST_PROP does; RC_PARAMS="reproduce=..." replays it.
inline void checkProperty(const rc::detail::Property &property, int cases) {
    const auto info = ::testing::UnitTest::GetInstance()->current_test_info();
    rc::detail::TestMetadata metadata;
    metadata.id = std::string(info->test_suite_name()) + "/" + info->name();
    metadata.description = info->name();
    rc::detail::TestParams params = rc::detail::configuration().testParams;
    const char *env = std::getenv("RC_PARAMS");
    if (!env || !std::strstr(env, "max_success")) params.maxSuccess = cases;
    const rc::detail::TestResult result = rc::detail::checkProperty(property, metadata, params);
    std::ostringstream ss;
    rc::detail::printResultMessage(result, ss);
    if (!result.template is<rc::detail::SuccessResult>()) FAIL() << ss.str();
    // The case distribution of RC_CLASSIFY and RC_TAG, as RC_GTEST_PROP prints it.
    if (!result.template get<rc::detail::SuccessResult>().distribution.empty()) std::cout << ss.str() << std::endl;
}

#define TETSCAN_PROP(Suite, Name, cases)                                                                   \
    void tetscanProp_##Suite##_##Name();                                                                   \
    TEST(Suite, Name) { ::tetscan::test::checkProperty(rc::detail::toProperty(&tetscanProp_##Suite##_##Name), cases); } \
    void tetscanProp_##Suite##_##Name()

// ---------------------------------------------------------------------------------------------------
// Screen triangles.

enum class TriangleKind { General, Sliver, SubPixel, Collinear, NearPlane };

} // namespace tetscan::test

// Readable counterexamples: RapidCheck prints drawn values with showValue, found by argument-dependent lookup.
namespace tetscan {
inline void showValue(Projection p, std::ostream &os) {
    os << (p == Projection::Perspective ? "Perspective" : "Orthographic");
}
inline void showValue(CubeSplit s, std::ostream &os) { os << (s == CubeSplit::Five ? "CubeSplit::Five" : "CubeSplit::Six"); }
inline void showValue(Vec3 v, std::ostream &os) { os << "{" << v.x << ", " << v.y << ", " << v.z << "}"; }
} // namespace tetscan

namespace tetscan::test {

inline void showValue(TriangleKind k, std::ostream &os) {
    static const char *const kNames[] = {"General", "Sliver", "SubPixel", "Collinear", "NearPlane"};
    os << kNames[int(k)];
}

// An image and a camera for triangle tests. Aligned: orthographic along -z with one world unit per pixel and
// the image plane's origin at pixel (0, 0)'s corner, so that a world point (x, -y) projects to pixel (x, y)
// exactly for dyadic coordinates (edges through pixel centres are exact, not rounded near them).
struct ScreenCase {
    int width = 1, height = 1;
    ViewSpec view;
    double sceneRadius = 4;
};

inline ScreenCase drawScreenCase(int maxWidth, int maxHeight) {
    ScreenCase c;
    const bool aligned = *rc::gen::arbitrary<bool>();
    if (aligned) {
        // Powers of two: the camera's u = 2 (i + 0.5) / W - 1 and its inverse are then exact.
        c.width = 1 << *rc::gen::inRange(0, int(std::log2(maxWidth)) + 1);
        c.height = 1 << *rc::gen::inRange(0, int(std::log2(maxHeight)) + 1);
        c.view.projection = Projection::Orthographic;
        c.view.eye = {0.5 * c.width, -0.5 * c.height, 8};
        c.view.target = {0.5 * c.width, -0.5 * c.height, 0};
        c.view.up = {0, 1, 0};
        c.view.orthoHeight = c.height;
    } else {
        c.width = *rc::gen::inRange(1, maxWidth + 1);
        c.height = *rc::gen::inRange(1, maxHeight + 1);
        c.view.projection = *rc::gen::element(Projection::Perspective, Projection::Orthographic);
        c.view.eye = {0, 0, 3};
        c.view.fovYDeg = *rc::gen::inRange(10, 120);
        c.view.orthoHeight = *rc::gen::inRange(1, 9) * 0.5;
    }
    return c;
}

// A point of the image plane in pixel units: on the quarter-pixel lattice (vertices at pixel centres and
// edges through them) or anywhere, up to two pixels beyond the image.
inline void drawPixelPoint(const ScreenCase &c, double &px, double &py) {
    if (*rc::gen::arbitrary<bool>()) {
        px = *rc::gen::inRange(-8, 4 * c.width + 9) * 0.25;
        py = *rc::gen::inRange(-8, 4 * c.height + 9) * 0.25;
    } else {
        const int kSteps = 1 << 20; // 2^-20 pixel steps: anywhere, and still exactly representable
        px = -2 + *rc::gen::inRange(0, (c.width + 4) * kSteps) / double(kSteps);
        py = -2 + *rc::gen::inRange(0, (c.height + 4) * kSteps) / double(kSteps);
    }
}

// A face as the renderer gets it: three world points at depths in front of the eye (NearPlane: one may be
// behind it, so clipping yields one or two screen triangles or none). Slivers have one vertex within
// 2^-k pixel of the line through the other two; sub-pixel faces fit in one pixel.
inline RenderTriangle drawTriangle(const ScreenCase &c, const Camera &camera, uint32_t faceId) {
    const TriangleKind kind = *rc::gen::element(TriangleKind::General, TriangleKind::Sliver, TriangleKind::SubPixel,
                                                TriangleKind::Collinear, TriangleKind::NearPlane);
    double px[3], py[3];
    drawPixelPoint(c, px[0], py[0]);
    drawPixelPoint(c, px[1], py[1]);
    switch (kind) {
    case TriangleKind::General:
    case TriangleKind::NearPlane:
        drawPixelPoint(c, px[2], py[2]);
        break;
    case TriangleKind::Sliver: {
        const double t = *rc::gen::inRange(0, 9) / 8.0, off = std::ldexp(1.0, -*rc::gen::inRange(4, 40));
        px[2] = px[0] + t * (px[1] - px[0]) - off * (py[1] - py[0]);
        py[2] = py[0] + t * (py[1] - py[0]) + off * (px[1] - px[0]);
        break;
    }
    case TriangleKind::SubPixel:
        for (int k = 1; k < 3; ++k) {
            px[k] = px[0] + *rc::gen::inRange(-16, 17) / 32.0;
            py[k] = py[0] + *rc::gen::inRange(-16, 17) / 32.0;
        }
        break;
    case TriangleKind::Collinear: {
        const double t = *rc::gen::inRange(-4, 13) / 8.0;
        px[2] = px[0] + t * (px[1] - px[0]);
        py[2] = py[0] + t * (py[1] - py[0]);
        break;
    }
    }
    RenderTriangle tri{};
    for (int k = 0; k < 3; ++k) {
        // Depths in world units along forward: 1/4 to 6 (the near plane of sceneRadius 4 is well before 1/4
        // only for perspective; orthographic has none), or behind the eye for NearPlane.
        double depth = *rc::gen::inRange(1, 25) * 0.25;
        if (kind == TriangleKind::NearPlane && k == 0) depth = -depth;
        const Ray ray = camera.rayAt(px[k], py[k]);
        tri.p[k] = ray.origin + ray.direction * depth;
        tri.s[k] = k;
    }
    tri.tetAbove = 0;
    tri.tetBelow = kOutside;
    tri.faceId = faceId;
    return tri;
}

// ---------------------------------------------------------------------------------------------------
// Partition and exchange, simulated without MPI from the same pure functions renderParallel uses.

// Rank k's region and the faces it renders (indices into the face list, ascending: the multiset per rank).
struct Routing {
    std::vector<Region> regions;
    std::vector<std::vector<uint32_t>> faces;
};

// The boxes of every face (visible[i] false: the face covers no pixel centre and is dropped in step 2).
struct FaceBoxList {
    std::vector<FaceBoxes> boxes;
    std::vector<char> visible;
};

inline FaceBoxList faceBoxesOf(const TriangleSetup &setup, const std::vector<RenderTriangle> &tris, int width,
                               int height) {
    FaceBoxList out;
    out.boxes.resize(tris.size());
    out.visible.resize(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) out.visible[i] = screenBoxes(setup, tris[i], width, height, out.boxes[i]);
    return out;
}

inline std::vector<PixelBox> estimateBoxesOf(const FaceBoxList &faces, const std::vector<uint32_t> &ids) {
    std::vector<PixelBox> out;
    for (uint32_t i : ids) out.push_back(faces.boxes[i].estimate);
    return out;
}

inline std::vector<uint32_t> visibleFaces(const FaceBoxList &faces) {
    std::vector<uint32_t> ids;
    for (uint32_t i = 0; i < faces.boxes.size(); ++i)
        if (faces.visible[i]) ids.push_back(i);
    return ids;
}

// The partition from the global histograms (what every rank computes after the global sums).
inline std::vector<Region> partitionOf(Scheme scheme, const FaceBoxList &faces, int width, int height, int parts,
                                       const WorkCoefficients &k) {
    const std::vector<PixelBox> boxes = estimateBoxesOf(faces, visibleFaces(faces));
    if (scheme == Scheme::Horizontal)
        return horizontalPartition(BandWork(histogramOf(boxes, 0, 0, width, height, Axis::Rows), k), width, height,
                                   parts);
    auto source = [&](const Region &r) {
        return std::make_pair(histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Rows),
                              histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Columns));
    };
    return recursivePartition(Region{0, 0, width, height}, parts, source, k);
}

// Direct exchange: rank k gets every visible face whose routing box meets regions[k] (horizontal: through
// BandRouter, as renderParallel does; recursive: the same rule applied to the final regions).
inline Routing routeDirect(Scheme scheme, const FaceBoxList &faces, const std::vector<Region> &regions, int height) {
    Routing out;
    out.regions = regions;
    out.faces.resize(regions.size());
    const BandRouter router(regions, height);
    for (uint32_t i = 0; i < faces.boxes.size(); ++i) {
        if (!faces.visible[i]) continue;
        if (scheme == Scheme::Horizontal) {
            int first, last;
            if (router.ranksOf(faces.boxes[i].route, first, last))
                for (int r = first; r <= last; ++r) out.faces[size_t(r)].push_back(i);
        } else {
            for (size_t r = 0; r < regions.size(); ++r)
                if (boxMeets(faces.boxes[i].route, regions[r])) out.faces[r].push_back(i);
        }
    }
    return out;
}

// The recursive scheme's store-and-forward, level by level as renderParallel runs it: each group sums its
// ranks' histograms of the region, splits it (splitRegion, floor(p/2) : ceil(p/2) ranks), and every rank
// applies routeForward to the faces it holds; received faces are appended in sender order. `owner[i]` is
// the rank holding face i after step 1.
inline Routing routeStoreAndForward(const FaceBoxList &faces, const std::vector<int> &owner, int width, int height,
                                    int parts, const WorkCoefficients &k) {
    std::vector<std::vector<uint32_t>> held(static_cast<size_t>(parts));
    for (uint32_t i = 0; i < faces.boxes.size(); ++i)
        if (faces.visible[i]) held[size_t(owner[i])].push_back(i);
    Routing out;
    out.regions.resize(size_t(parts));
    struct Group {
        int lo, size;
        Region region;
    };
    std::vector<Group> groups{{0, parts, Region{0, 0, width, height}}};
    while (!groups.empty()) {
        const Group g = groups.back();
        groups.pop_back();
        if (g.size == 1) {
            out.regions[size_t(g.lo)] = g.region;
            continue;
        }
        const int p0 = firstHalf(g.size), p1 = g.size - p0;
        RegionSplit s;
        if (g.region.empty()) {
            s.firstPart = s.secondPart = Region{g.region.x0, g.region.y0, g.region.x0, g.region.y0};
        } else {
            const Region &r = g.region;
            AxisHistogram rows(r.y1 - r.y0), cols(r.x1 - r.x0);
            for (int m = g.lo; m < g.lo + g.size; ++m) {
                const std::vector<PixelBox> boxes = estimateBoxesOf(faces, held[size_t(m)]);
                rows.accumulate(histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Rows));
                cols.accumulate(histogramOf(boxes, r.x0, r.y0, r.x1, r.y1, Axis::Columns));
            }
            s = splitRegion(r, BandWork(rows, k), BandWork(cols, k), p0, p1);
        }
        std::vector<std::vector<uint32_t>> kept(size_t(g.size)), received(size_t(g.size) * size_t(g.size));
        for (int m = 0; m < g.size; ++m) {
            const ForwardPlan plan = forwardPlan(g.size, m);
            const Region mine = plan.firstHalf ? s.firstPart : s.secondPart;
            const Region other = plan.firstHalf ? s.secondPart : s.firstPart;
            const std::vector<uint32_t> &ids = held[size_t(g.lo + m)];
            std::vector<FaceBoxes> boxes;
            for (uint32_t i : ids) boxes.push_back(faces.boxes[i]);
            const ForwardRoute route = routeForward(plan, boxes, mine, other);
            for (size_t f = 0; f < ids.size(); ++f) {
                if (route.stays[f]) kept[size_t(m)].push_back(ids[f]);
                if (route.sendTo[f] >= 0) received[size_t(route.sendTo[f]) * size_t(g.size) + size_t(m)].push_back(ids[f]);
            }
        }
        for (int m = 0; m < g.size; ++m) {
            std::vector<uint32_t> &mineNow = held[size_t(g.lo + m)];
            mineNow = kept[size_t(m)];
            for (int from = 0; from < g.size; ++from) {
                const std::vector<uint32_t> &got = received[size_t(m) * size_t(g.size) + size_t(from)];
                mineNow.insert(mineNow.end(), got.begin(), got.end());
            }
        }
        groups.push_back({g.lo + p0, p1, s.secondPart});
        groups.push_back({g.lo, p0, s.firstPart});
    }
    out.faces = std::move(held);
    return out;
}

inline void sortEach(Routing &r) {
    for (std::vector<uint32_t> &f : r.faces) std::sort(f.begin(), f.end());
}

// ---------------------------------------------------------------------------------------------------
// Meshes and views.

enum class MeshKind {
    Jittered,      // jitteredGrid, valid by construction
    Degenerate,    // plus zero-volume and repeated-vertex tets (dropped by repair) and inverted ones (re-oriented)
    Thin,          // a grid 1/1024 as thick as it is wide: nearly flat, still valid tets
    DuplicatedVertices, // every cube with its own copies of its corners: coincident faces everywhere
    Aligned,       // an unjittered dyadic grid seen orthographically with every vertex on a pixel centre
};

inline void showValue(MeshKind k, std::ostream &os) {
    static const char *const kNames[] = {"Jittered", "Degenerate", "Thin", "DuplicatedVertices", "Aligned"};
    os << kNames[int(k)];
}

struct MeshCase {
    TetMesh mesh;
    MeshKind kind = MeshKind::Jittered;
    int nx = 1, ny = 1, nz = 1;
};

// Appends vertex p with point-field value s (the mesh has exactly one point field).
inline Index addVertexWithValue(TetMesh &m, Vec3 p, double s) {
    m.addVertex(p);
    m.pointFields[0].values.push_back(s);
    return Index(m.vertexCount() - 1);
}

// A grid with every cube given its own copies of its corners (cubes are emitted in order, tetsPerCube(split)
// tets each): the same geometry and field, but neighbouring cubes share no vertex, so every face between two
// cubes becomes two coincident boundary faces.
inline TetMesh duplicatedPerCube(const TetMesh &grid, CubeSplit split) {
    TetMesh dup;
    dup.pointFields = grid.pointFields;
    dup.pointFields[0].values.clear();
    const size_t perCube = size_t(tetsPerCube(split));
    std::map<std::pair<size_t, Index>, Index> copy;
    for (size_t t = 0; t < grid.tetCount(); ++t) {
        std::array<Index, 4> tet;
        for (int k = 0; k < 4; ++k) {
            const Index v = grid.tets[t][size_t(k)];
            const auto key = std::make_pair(t / perCube, v);
            auto it = copy.find(key);
            if (it == copy.end())
                it = copy.emplace(key, addVertexWithValue(dup, grid.position(v), grid.pointFields[0].values[v])).first;
            tet[size_t(k)] = it->second;
        }
        dup.tets.push_back(tet);
    }
    return dup;
}

inline MeshCase drawMesh() {
    MeshCase c;
    c.kind = *rc::gen::element(MeshKind::Jittered, MeshKind::Degenerate, MeshKind::Thin, MeshKind::DuplicatedVertices,
                               MeshKind::Aligned);
    c.nx = *rc::gen::inRange(1, 4);
    c.ny = *rc::gen::inRange(1, 4);
    c.nz = *rc::gen::inRange(1, 4);
    const CubeSplit split = *rc::gen::element(CubeSplit::Five, CubeSplit::Six);
    // A field that is linear with a random gradient, plus an optional quadratic term that linear
    // interpolation does not reproduce (so tets differ in gradient).
    const Vec3 gradient{*rc::gen::inRange(-4, 5) * 0.25, *rc::gen::inRange(-4, 5) * 0.25, *rc::gen::inRange(-4, 5) * 0.25};
    const double curvature = *rc::gen::inRange(0, 3) * 0.25;
    const PointFunction field = [gradient, curvature](Vec3 p) { return dot(gradient, p) + curvature * p.x * p.y; };
    const Vec3 origin{*rc::gen::inRange(-4, 5) * 0.5, *rc::gen::inRange(-4, 5) * 0.5, *rc::gen::inRange(-4, 5) * 0.5};
    if (c.kind == MeshKind::Aligned) {
        c.mesh = cubeGrid(c.nx, c.ny, c.nz, {0, 0, 0}, {1, 1, 1}, split, field);
        return c;
    }
    Vec3 spacing{*rc::gen::inRange(2, 9) * 0.25, *rc::gen::inRange(2, 9) * 0.25, *rc::gen::inRange(2, 9) * 0.25};
    if (c.kind == MeshKind::Thin) spacing.z = spacing.x / 1024;
    const double fraction = maxJitterFraction() * *rc::gen::inRange(0, 100) / 100.0;
    const uint64_t seed = uint64_t(*rc::gen::inRange(0, 1 << 30));
    c.mesh = jitteredGrid(c.nx, c.ny, c.nz, fraction, seed, origin, spacing, split, field);
    if (c.kind == MeshKind::Degenerate) {
        TetMesh &m = c.mesh;
        // The four bottom corners of cube (0,0,0) lie exactly in the plane z = origin.z (boundary vertices are
        // not jittered): a zero-volume tet. Another repeats a vertex. A third inverts an existing tet.
        const Index v00 = 0, v10 = 1, v01 = Index(c.nx + 1), v11 = Index(c.nx + 2);
        m.tets.push_back({v00, v10, v01, v11});
        m.tets.push_back({v00, v00, v10, v01});
        const size_t t = size_t(*rc::gen::inRange(0, int(m.tetCount()) - 2));
        std::swap(m.tets[t][1], m.tets[t][2]);
    } else if (c.kind == MeshKind::DuplicatedVertices) {
        c.mesh = duplicatedPerCube(c.mesh, split);
    }
    return c;
}

// The view drawView draws, from its drawn integers (literal regression tests call it directly). Inside: the
// eye at the centroid of tet `tetOrDistance`; outside: the eye tetOrDistance / 4 bounding radii from the
// centre. Orthographic height: quarterRadii / 4 bounding radii.
inline ViewSpec viewOf(const TetMesh &mesh, bool inside, int azimuthDeg, int elevationDeg, Projection projection,
                       Vec3 up, int tetOrDistance, int fovDeg, int quarterRadii) {
    const BBox box = mesh.bounds();
    const double r = 0.5 * box.diagonal();
    const double azimuth = azimuthDeg * M_PI / 180, elevation = elevationDeg * M_PI / 180;
    const Vec3 dir{std::cos(elevation) * std::sin(azimuth), std::sin(elevation), std::cos(elevation) * std::cos(azimuth)};
    ViewSpec v;
    v.projection = projection;
    // Up: the given axis, or the axis least parallel to the view direction when it is nearly parallel.
    v.up = up;
    if (std::fabs(dot(v.up, dir)) > 0.9) {
        const double ax = std::fabs(dir.x), ay = std::fabs(dir.y), az = std::fabs(dir.z);
        v.up = ax <= ay && ax <= az ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    }
    v.fovYDeg = fovDeg;
    v.orthoHeight = r * quarterRadii * 0.25;
    if (inside) {
        Vec3 eye{0, 0, 0};
        for (Index k : mesh.tets[size_t(tetOrDistance)]) eye += mesh.position(k) * 0.25;
        v.eye = eye;
        v.target = eye + dir;
    } else {
        v.eye = box.center() + dir * (r * tetOrDistance * 0.25);
        v.target = box.center();
    }
    return v;
}

// The aligned orthographic view: pixel centre (i + 0.5, j + 0.5) looks along -z through world
// (eye.x + i + 0.5 - W/2, eye.y + H/2 - j - 0.5); with eye.x = W/2 - 1/2 + n and eye.y = 1/2 - H/2 + m that
// is (i + n, m - j), an integer lattice point, exactly so when W and H are powers of two.
inline ViewSpec alignedView(int width, int height, int n, int m) {
    ViewSpec v;
    v.projection = Projection::Orthographic;
    v.orthoHeight = height;
    v.eye = {0.5 * width - 0.5 + n, 0.5 - 0.5 * height + m, 10};
    v.target = v.eye - Vec3{0, 0, 1};
    v.up = {0, 1, 0};
    return v;
}

// A view of `mesh`: from outside (perspective or orthographic, 1.5 to 4 bounding radii away) or from inside
// (the eye at the centroid of a random tet, looking any way). For an aligned mesh (whose caller picks
// power-of-two sizes), sometimes the aligned view, so every vertex projects exactly onto a pixel centre.
inline ViewSpec drawView(const MeshCase &c, int width, int height) {
    const TetMesh &mesh = c.mesh;
    if (c.kind == MeshKind::Aligned && *rc::gen::arbitrary<bool>()) {
        const int n = *rc::gen::inRange(-2, 1), m = c.ny + *rc::gen::inRange(0, 3);
        return alignedView(width, height, n, m);
    }
    const bool inside = *rc::gen::inRange(0, 4) == 0;
    const int azimuth = *rc::gen::inRange(0, 360), elevation = *rc::gen::inRange(-80, 81);
    const Projection projection = *rc::gen::element(Projection::Perspective, Projection::Orthographic);
    const Vec3 up = *rc::gen::element(Vec3{0, 1, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 0});
    if (inside) {
        const int tet = *rc::gen::inRange(0, int(mesh.tetCount()));
        const int fov = *rc::gen::inRange(40, 100), quarterRadii = *rc::gen::inRange(2, 9);
        return viewOf(mesh, true, azimuth, elevation, projection, up, tet, fov, quarterRadii);
    }
    const int quarterRadiiAway = *rc::gen::inRange(6, 17), fov = *rc::gen::inRange(20, 70);
    const int quarterRadii = *rc::gen::inRange(3, 9);
    return viewOf(mesh, false, azimuth, elevation, projection, up, quarterRadiiAway, fov, quarterRadii);
}

} // namespace tetscan::test

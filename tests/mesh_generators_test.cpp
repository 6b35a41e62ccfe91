// Tests of the analytic mesh generators: counts, orientation, conformity and closed boundaries through the
// face table, the Blunt Fin split recipe, the U shape's gap, jitter bound, and the transform helpers.
#include "mesh/face_table.h"
#include "mesh/mesh_generators.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

using namespace tetscan;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double tetDet(const TetMesh &m, size_t t) {
    const auto &v = m.tets[t];
    return orientDeterminant(m.position(v[0]), m.position(v[1]), m.position(v[2]), m.position(v[3]));
}

double totalVolume(const TetMesh &m) {
    double sum = 0;
    for (size_t t = 0; t < m.tetCount(); ++t)
        sum += tetDet(m, t) / 6;
    return sum;
}

// What the face table says about a mesh's surface.
struct SurfaceReport {
    FaceTableDefects defects;
    size_t faces = 0, boundaryFaces = 0;
    size_t unmatchedDirectedEdges = 0; // boundary edges not used once in each direction (0: closed, oriented)
    double enclosedVolume = 0;         // divergence theorem over the outward boundary
    long long euler = 0;               // V - E + F - T
};

SurfaceReport inspectSurface(const TetMesh &m) {
    SurfaceReport r;
    FaceTable table = buildFaceTable(m, {}, &r.defects);
    r.faces = table.size();
    std::map<std::pair<Index, Index>, int> directed;
    for (size_t f = 0; f < table.size(); ++f) {
        if (!table.isBoundary(f)) continue;
        ++r.boundaryFaces;
        std::array<Index, 3> v = table.vertices[f];
        // The reference normal points towards tetAbove; make it point outwards.
        if (table.tetBelow[f] == kOutside) std::swap(v[1], v[2]);
        for (int e = 0; e < 3; ++e)
            ++directed[{v[size_t(e)], v[size_t((e + 1) % 3)]}];
        const Vec3 p0 = m.position(v[0]), p1 = m.position(v[1]), p2 = m.position(v[2]);
        r.enclosedVolume += dot(p0, cross(p1 - p0, p2 - p0)) / 6;
    }
    for (const auto &[edge, count] : directed) {
        auto reverse = directed.find({edge.second, edge.first});
        if (count != 1 || reverse == directed.end() || reverse->second != 1) ++r.unmatchedDirectedEdges;
    }
    std::set<std::pair<Index, Index>> edges;
    for (const auto &tet : m.tets)
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b)
                edges.insert({std::min(tet[size_t(a)], tet[size_t(b)]), std::max(tet[size_t(a)], tet[size_t(b)])});
    r.euler = (long long)m.vertexCount() - (long long)edges.size() + (long long)r.faces - (long long)m.tetCount();
    return r;
}

// Every tet's determinant is a whole multiple (1 or 2) of the cube volume up to rounding: the coordinates are
// exact grid values, the edge vectors carry one rounding each and det three products and two sums, so the
// relative error is below 16 eps (generous for 8 roundings).
void expectExactGridDeterminants(const TetMesh &m, double cubeVolume) {
    for (size_t t = 0; t < m.tetCount(); ++t) {
        const double ratio = tetDet(m, t) / cubeVolume;
        const double nearest = std::round(ratio);
        ASSERT_TRUE(nearest == 1 || nearest == 2) << "tet " << t << " det/cube = " << ratio;
        ASSERT_NEAR(ratio, nearest, 16 * kEps * nearest) << "tet " << t;
    }
}

// Whether p lies in the closed tet t (barycentric signs with a rounding allowance).
bool insideTet(const TetMesh &m, size_t t, Vec3 p) {
    const auto &v = m.tets[t];
    const Vec3 a = m.position(v[0]), b = m.position(v[1]), c = m.position(v[2]), d = m.position(v[3]);
    const double det = orientDeterminant(a, b, c, d);
    // Tolerance: one unit-sized relative rounding per determinant, about 1e-12 of the tet's own det.
    const double tol = 1e-12 * std::fabs(det);
    return orientDeterminant(p, b, c, d) >= -tol && orientDeterminant(a, p, c, d) >= -tol &&
           orientDeterminant(a, b, p, d) >= -tol && orientDeterminant(a, b, c, p) >= -tol;
}

bool insideMesh(const TetMesh &m, Vec3 p) {
    for (size_t t = 0; t < m.tetCount(); ++t)
        if (insideTet(m, t, p)) return true;
    return false;
}

// Parameters t > 0 where the ray o + t d crosses a boundary triangle (Moller-Trumbore, no edge handling:
// callers pick generic rays).
std::vector<double> boundaryCrossings(const TetMesh &m, Vec3 o, Vec3 d) {
    FaceTable table = buildFaceTable(m);
    std::vector<double> ts;
    for (size_t f = 0; f < table.size(); ++f) {
        if (!table.isBoundary(f)) continue;
        const Vec3 p0 = m.position(table.vertices[f][0]), p1 = m.position(table.vertices[f][1]),
                   p2 = m.position(table.vertices[f][2]);
        const Vec3 e1 = p1 - p0, e2 = p2 - p0, q = cross(d, e2);
        const double det = dot(e1, q);
        if (det == 0) continue;
        const Vec3 s = o - p0;
        const double u = dot(s, q) / det;
        const Vec3 r = cross(s, e1);
        const double v = dot(d, r) / det, t = dot(e2, r) / det;
        if (u >= 0 && v >= 0 && u + v <= 1 && t > 0) ts.push_back(t);
    }
    std::sort(ts.begin(), ts.end());
    return ts;
}

template <class F> std::string invalidArgumentMessage(F f) {
    try {
        f();
    } catch (const std::invalid_argument &e) {
        return e.what();
    }
    return "(no exception)";
}

} // namespace

TEST(MeshGenerators, SingleTetrahedronDefaultIsUnitCornerTet) {
    TetMesh m = singleTetrahedron();
    ASSERT_EQ(m.vertexCount(), 4u);
    ASSERT_EQ(m.tetCount(), 1u);
    EXPECT_DOUBLE_EQ(tetDet(m, 0), 1.0);
    ASSERT_EQ(m.pointFields.size(), 1u);
    EXPECT_EQ(m.pointFields[0].name, kDefaultFieldName);
    EXPECT_EQ(m.pointFields[0].values, (std::vector<double>{0, 1, 2, 3}));
}

TEST(MeshGenerators, SingleTetrahedronReordersNegativeCornersWithTheirValues) {
    TetMesh m = singleTetrahedron({Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 0, 0}, Vec3{0, 0, 1}}, {10, 20, 30, 40}, "f");
    EXPECT_GT(tetDet(m, 0), 0);
    // The value stays attached to its corner.
    for (Index v = 0; v < 4; ++v) {
        const Vec3 p = m.position(v);
        const double expected = p.y == 1 ? 20 : (p.x == 1 ? 30 : (p.z == 1 ? 40 : 10));
        EXPECT_EQ(m.pointFields[0].values[v], expected);
    }
}

TEST(MeshGenerators, SingleTetrahedronRejectsCoplanarCorners) {
    EXPECT_EQ(invalidArgumentMessage([] {
                  singleTetrahedron({Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 1, 0}});
              }),
              "tetrahedron corners are coplanar");
}

TEST(MeshGenerators, CubeGridCountsAndSurfaceForBothSplits) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        for (auto [nx, ny, nz] : {std::array<int, 3>{1, 1, 1}, {3, 2, 4}, {5, 1, 2}, {4, 4, 4}}) {
            SCOPED_TRACE(testing::Message()
                         << "split " << tetsPerCube(split) << " grid " << nx << "x" << ny << "x" << nz);
            const Vec3 spacing{0.5, 2.0, 1.25};
            TetMesh m = cubeGrid(nx, ny, nz, {-1, 3, 7}, spacing, split);
            const size_t cubes = size_t(nx * ny * nz);
            EXPECT_EQ(m.vertexCount(), size_t((nx + 1) * (ny + 1) * (nz + 1)));
            EXPECT_EQ(m.tetCount(), size_t(tetsPerCube(split)) * cubes);
            expectExactGridDeterminants(m, spacing.x * spacing.y * spacing.z);

            SurfaceReport s = inspectSurface(m);
            EXPECT_TRUE(s.defects.ok()) << s.defects.overSharedCount << " over-shared, " << s.defects.sameSideCount
                                        << " same-side";
            EXPECT_EQ(s.boundaryFaces, size_t(2 * (2 * nx * ny + 2 * ny * nz + 2 * nx * nz)));
            // Distinct quads of the grid, each cut into 2 triangles, plus the faces inside each cube:
            // (tets * 4 - 12) / 2 of them (4 for the 5-split, 6 for the 6-split).
            const size_t quads = size_t((nx + 1) * ny * nz + nx * (ny + 1) * nz + nx * ny * (nz + 1));
            EXPECT_EQ(s.faces, 2 * quads + cubes * size_t(tetsPerCube(split) * 4 - 12) / 2);
            EXPECT_EQ(s.unmatchedDirectedEdges, 0u);
            EXPECT_EQ(s.euler, 1); // a box is contractible
            const double boxVolume = nx * spacing.x * ny * spacing.y * nz * spacing.z;
            EXPECT_NEAR(totalVolume(m), boxVolume, 1e-12 * boxVolume);
            EXPECT_NEAR(s.enclosedVolume, boxVolume, 1e-12 * boxVolume * 100); // larger |p|: 100x the rounding
        }
    }
}

TEST(MeshGenerators, FiveSplitFollowsTheBluntFinRecipe) {
    // SOURCE.md: hex (0,0,0) is even: (c0,c1,c2,c4) first, central (c1,c2,c4,c7) last, both positive as
    // listed. Hex (1,0,0) is odd: (c1,c0,c3,c5) first and (c0,c3,c5,c6) last, both negative as listed, so
    // the recipe's fix swaps their 2nd and 3rd vertices.
    const int nx = 2, ny = 1, nz = 1;
    TetMesh m = cubeGrid(nx, ny, nz);
    auto id = [&](int i, int j, int k) { return Index(i + (nx + 1) * (j + (ny + 1) * k)); };
    EXPECT_EQ(m.tets[0], (std::array<Index, 4>{id(0, 0, 0), id(1, 0, 0), id(0, 1, 0), id(0, 0, 1)}));
    EXPECT_EQ(m.tets[4], (std::array<Index, 4>{id(1, 0, 0), id(0, 1, 0), id(0, 0, 1), id(1, 1, 1)}));
    EXPECT_EQ(m.tets[5], (std::array<Index, 4>{id(2, 0, 0), id(2, 1, 0), id(1, 0, 0), id(2, 0, 1)}));
    EXPECT_EQ(m.tets[9], (std::array<Index, 4>{id(1, 0, 0), id(2, 0, 1), id(2, 1, 0), id(1, 1, 1)}));
}

TEST(MeshGenerators, SixSplitSharesTheMainDiagonal) {
    TetMesh m = cubeGrid(1, 1, 1, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six);
    for (const auto &tet : m.tets) {
        EXPECT_NE(std::find(tet.begin(), tet.end(), Index(0)), tet.end());
        EXPECT_NE(std::find(tet.begin(), tet.end(), Index(7)), tet.end());
    }
}

TEST(MeshGenerators, LinearFieldIsSampledExactlyAndInterpolatesExactly) {
    const LinearFunction f{{0.25, -2.0, 4.0}, 1.5};
    TetMesh m = cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, CubeSplit::Five, f, "lin");
    const Field *field = m.findField("lin");
    ASSERT_NE(field, nullptr);
    for (Index v = 0; v < m.vertexCount(); ++v)
        EXPECT_EQ(field->values[v], f(m.position(v)));
    // Barycentric interpolation of vertex values at each tet's centroid gives f there (to rounding:
    // values up to ~20, four terms, 1e-13 absolute is ~100 ulps).
    for (size_t t = 0; t < m.tetCount(); ++t) {
        Vec3 c{};
        double s = 0;
        for (Index v : m.tets[t]) {
            c += m.position(v) * 0.25;
            s += field->values[v] * 0.25;
        }
        EXPECT_NEAR(s, f(c), 1e-13);
    }
}

TEST(MeshGenerators, HomogeneousSlabSpansTheBoxWithAConstantField) {
    const Vec3 lo{-1, 0.1, 2}, hi{3, 0.3, 2.7};
    TetMesh m = homogeneousSlab(lo, hi, 0.75, 3, "sigma");
    BBox b = m.bounds();
    EXPECT_EQ(b.lo.x, lo.x);
    EXPECT_EQ(b.lo.y, lo.y);
    EXPECT_EQ(b.lo.z, lo.z);
    EXPECT_EQ(b.hi.x, hi.x);
    EXPECT_EQ(b.hi.y, hi.y);
    EXPECT_EQ(b.hi.z, hi.z);
    EXPECT_EQ(m.tetCount(), 5u * 27u);
    for (double v : m.findField("sigma")->values)
        EXPECT_EQ(v, 0.75);
    const double volume = 4 * 0.2 * 0.7;
    EXPECT_NEAR(totalVolume(m), volume, 1e-12 * volume);
    SurfaceReport s = inspectSurface(m);
    EXPECT_TRUE(s.defects.ok());
    EXPECT_EQ(s.boundaryFaces, size_t(2 * 6 * 9));
    EXPECT_EQ(s.unmatchedDirectedEdges, 0u);
}

TEST(MeshGenerators, NonConvexUHasAGapThatARayLeavesAndReenters) {
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        const int n = 2;
        const Vec3 h{1.0, 0.5, 2.0};
        TetMesh m = nonConvexU(n, {0, 0, 0}, h, split);
        const size_t cubes = size_t(7 * n * n * n);
        EXPECT_EQ(m.tetCount(), cubes * size_t(tetsPerCube(split)));
        // Vertices of the full (3n+1)^2 (n+1) grid minus those strictly inside the notch's footprint
        // (i in (n, 2n), j in (n, 3n]): (n-1) * 2n columns of n+1 vertices.
        EXPECT_EQ(m.vertexCount(), size_t((3 * n + 1) * (3 * n + 1) * (n + 1) - (n - 1) * 2 * n * (n + 1)));

        SurfaceReport s = inspectSurface(m);
        EXPECT_TRUE(s.defects.ok());
        EXPECT_EQ(s.unmatchedDirectedEdges, 0u);
        EXPECT_EQ(s.euler, 1);
        // Exposed cube faces counted directly on the cube occupancy, 2 triangles each.
        auto present = [&](int i, int j, int k) {
            if (i < 0 || j < 0 || k < 0 || i >= 3 * n || j >= 3 * n || k >= n) return false;
            return !(i >= n && i < 2 * n && j >= n);
        };
        size_t exposed = 0;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < 3 * n; ++j)
                for (int i = 0; i < 3 * n; ++i)
                    if (present(i, j, k))
                        exposed += !present(i - 1, j, k) + !present(i + 1, j, k) + !present(i, j - 1, k) +
                                   !present(i, j + 1, k) + !present(i, j, k - 1) + !present(i, j, k + 1);
        EXPECT_EQ(s.boundaryFaces, 2 * exposed);
        const double volume = double(cubes) * h.x * h.y * h.z;
        EXPECT_NEAR(totalVolume(m), volume, 1e-12 * volume);

        // Non-convex: the notch centre lies between two mesh points but outside the mesh.
        const Vec3 leftArm{0.5 * n * h.x, 2.0 * n * h.y, 0.5 * n * h.z},
            rightArm{2.5 * n * h.x, 2.0 * n * h.y, 0.5 * n * h.z};
        EXPECT_TRUE(insideMesh(m, leftArm));
        EXPECT_TRUE(insideMesh(m, rightArm));
        EXPECT_FALSE(insideMesh(m, (leftArm + rightArm) * 0.5));
        // A generic ray along +x through the arms crosses the boundary 4 times: in, out, in, out.
        const Vec3 o{-1, 2.137 * h.y, 0.613 * h.z}, d{1, 0.0013, 0.0007};
        std::vector<double> ts = boundaryCrossings(m, o, d);
        ASSERT_EQ(ts.size(), 4u);
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(o.x + ts[size_t(c)] * d.x, c * n * h.x, 1e-12) << "crossing " << c;
    }
}

TEST(MeshGenerators, MaxJitterFractionSatisfiesItsDerivation) {
    const double f = maxJitterFraction();
    EXPECT_NEAR(f, 0.0302, 1e-4);
    // At the bound the Hadamard estimate equals the smallest unit-cube determinant, 1.
    EXPECT_NEAR(3 * std::sqrt(3.0) * (std::pow(1 + 2 * f, 3) - 1), 1.0, 1e-12);
}

TEST(MeshGenerators, JitteredGridStaysPositiveNearTheBound) {
    const double fraction = 0.99 * maxJitterFraction();
    const double bound = 3 * std::sqrt(3.0) * (std::pow(1 + 2 * fraction, 3) - 1);
    const Vec3 h{0.7, 1.1, 0.4};
    const double cube = h.x * h.y * h.z;
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        for (uint64_t seed = 1; seed <= 8; ++seed) {
            TetMesh m = jitteredGrid(5, 4, 3, fraction, seed, {2, -3, 1}, h, split);
            TetMesh grid = cubeGrid(5, 4, 3, {2, -3, 1}, h, split);
            double minRatio = std::numeric_limits<double>::infinity();
            for (size_t t = 0; t < m.tetCount(); ++t)
                minRatio = std::min(minRatio, tetDet(m, t) / cube);
            // The proven margin, less rounding (relative 1e-12 of a unit determinant).
            EXPECT_GE(minRatio, 1 - bound - 1e-12) << "seed " << seed;
            SurfaceReport s = inspectSurface(m);
            EXPECT_TRUE(s.defects.ok());
            EXPECT_EQ(s.boundaryFaces, size_t(2 * (2 * 20 + 2 * 12 + 2 * 15)));
            EXPECT_EQ(s.unmatchedDirectedEdges, 0u);
            size_t moved = 0;
            BBox box = grid.bounds();
            for (Index v = 0; v < m.vertexCount(); ++v) {
                const Vec3 p = m.position(v), q = grid.position(v);
                const bool onBoundary = q.x == box.lo.x || q.x == box.hi.x || q.y == box.lo.y || q.y == box.hi.y ||
                                        q.z == box.lo.z || q.z == box.hi.z;
                if (onBoundary) {
                    EXPECT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z) << "boundary vertex " << v << " moved";
                } else {
                    moved += (p.x != q.x || p.y != q.y || p.z != q.z) ? 1 : 0;
                    EXPECT_LE(std::fabs(p.x - q.x), fraction * h.x * (1 + 1e-12));
                    EXPECT_LE(std::fabs(p.y - q.y), fraction * h.y * (1 + 1e-12));
                    EXPECT_LE(std::fabs(p.z - q.z), fraction * h.z * (1 + 1e-12));
                }
            }
            EXPECT_EQ(moved, size_t(4 * 3 * 2)); // every interior vertex
        }
    }
}

TEST(MeshGenerators, JitteredGridIsDeterministicPerSeed) {
    TetMesh a = jitteredGrid(3, 3, 3, 0.02, 42), b = jitteredGrid(3, 3, 3, 0.02, 42),
            c = jitteredGrid(3, 3, 3, 0.02, 43);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    EXPECT_NE(a.x, c.x);
}

TEST(MeshGenerators, JitteredGridRejectsFractionAtTheBound) {
    const std::string message = invalidArgumentMessage([] { jitteredGrid(2, 2, 2, maxJitterFraction(), 1); });
    EXPECT_EQ(message.rfind("jitter fraction must be in [0, maxJitterFraction() = 0.030", 0), 0u) << message;
    EXPECT_NE(invalidArgumentMessage([] { jitteredGrid(2, 2, 2, -0.01, 1); }), "(no exception)");
}

TEST(MeshGenerators, BadGridParametersAreRejectedWithTheirName) {
    EXPECT_EQ(invalidArgumentMessage([] { cubeGrid(0, 1, 1); }), "cube counts nx, ny, nz must be >= 1");
    EXPECT_EQ(invalidArgumentMessage([] {
                  cubeGrid(1, 1, 1, {0, 0, 0}, {1, -1, 1});
              }),
              "spacing.y must be finite and > 0");
    EXPECT_EQ(invalidArgumentMessage([] {
                  cubeGrid(1, 1, 1, {0, 0, 0}, {1, 1, std::nan("")});
              }),
              "spacing.z must be finite and > 0");
    EXPECT_EQ(invalidArgumentMessage([] {
                  cubeGrid(2, 1, 1, {1e17, 0, 0}, {1, 1, 1});
              }),
              "spacing.x is too small for the origin: grid coordinates coincide");
    EXPECT_EQ(invalidArgumentMessage([] { cubeGrid(2, 1, 1, {std::nan(""), 0, 0}); }), "origin must be finite");
    EXPECT_EQ(invalidArgumentMessage([] { cubeGrid(70000, 70000, 1); }), "too many grid vertices for 32-bit indices");
    EXPECT_EQ(invalidArgumentMessage([] {
                  homogeneousSlab({0, 0, 0}, {1, 0, 1}, 1);
              }),
              "slab needs lo < hi on every axis");
    EXPECT_EQ(invalidArgumentMessage([] { nonConvexU(0); }), "nonConvexU size n must be in [1, 400]");
}

TEST(MeshGenerators, TranslatedAndScaledKeepTopologyFieldsAndOrientation) {
    TetMesh m = jitteredGrid(3, 2, 2, 0.02, 7);
    for (double offset : {1e3, 1e5, 1e7}) {
        TetMesh t = translated(m, {offset, -offset, 0.5 * offset});
        ASSERT_EQ(t.tets, m.tets);
        ASSERT_EQ(t.pointFields[0].values, m.pointFields[0].values);
        for (Index v = 0; v < m.vertexCount(); ++v)
            EXPECT_EQ(t.x[v], m.x[v] + offset);
        for (size_t i = 0; i < t.tetCount(); ++i)
            EXPECT_GT(tetDet(t, i), 0) << "offset " << offset;
    }
    for (double factor : {1e-6, 1e6}) {
        TetMesh s = scaled(m, factor);
        ASSERT_EQ(s.tets, m.tets);
        for (Index v = 0; v < m.vertexCount(); ++v)
            EXPECT_EQ(s.z[v], m.z[v] * factor);
        const double cube = factor * factor * factor;
        EXPECT_NEAR(totalVolume(s), totalVolume(m) * cube, 1e-12 * totalVolume(m) * cube);
    }
    EXPECT_EQ(invalidArgumentMessage([&] { scaled(m, -1); }), "scale factor must be finite and > 0");
    EXPECT_EQ(invalidArgumentMessage([&] { scaled(m, 1e308); }), "scaling produces a non-finite coordinate");
    EXPECT_EQ(invalidArgumentMessage([&] { translated(m, {INFINITY, 0, 0}); }), "offset must be finite");
}

TEST(MeshGenerators, PermutedRenumbersButKeepsGeometryFieldsAndOrientation) {
    TetMesh m = nonConvexU(1, {0, 0, 0}, {1, 1, 1}, CubeSplit::Six);
    Field cellField;
    cellField.name = "id";
    cellField.association = FieldAssociation::Cell;
    for (size_t t = 0; t < m.tetCount(); ++t)
        cellField.values.push_back(double(t));
    m.cellFields.push_back(cellField);

    TetMesh p = permuted(m, 12345);
    ASSERT_EQ(p.vertexCount(), m.vertexCount());
    ASSERT_EQ(p.tetCount(), m.tetCount());
    EXPECT_NE(p.x, m.x);
    EXPECT_NE(p.tets, m.tets);
    // Each vertex keeps its field value; each tet (as a set of positions) keeps its cell value and orientation.
    std::map<std::array<double, 3>, double> valueAt;
    for (Index v = 0; v < m.vertexCount(); ++v)
        valueAt[{m.x[v], m.y[v], m.z[v]}] = m.pointFields[0].values[v];
    for (Index v = 0; v < p.vertexCount(); ++v)
        EXPECT_EQ((valueAt[{p.x[v], p.y[v], p.z[v]}]), p.pointFields[0].values[v]);
    auto key = [](const TetMesh &mesh, size_t t) {
        std::array<std::array<double, 3>, 4> k;
        for (int c = 0; c < 4; ++c) {
            Vec3 q = mesh.position(mesh.tets[t][size_t(c)]);
            k[size_t(c)] = {q.x, q.y, q.z};
        }
        std::sort(k.begin(), k.end());
        return k;
    };
    std::map<std::array<std::array<double, 3>, 4>, double> cellAt;
    for (size_t t = 0; t < m.tetCount(); ++t)
        cellAt[key(m, t)] = m.cellFields[0].values[t];
    for (size_t t = 0; t < p.tetCount(); ++t) {
        auto it = cellAt.find(key(p, t));
        ASSERT_NE(it, cellAt.end()) << "tet " << t << " is not a tet of the original";
        EXPECT_EQ(it->second, p.cellFields[0].values[t]);
        EXPECT_GT(tetDet(p, t), 0);
    }
    SurfaceReport a = inspectSurface(m), b = inspectSurface(p);
    EXPECT_TRUE(b.defects.ok());
    EXPECT_EQ(a.faces, b.faces);
    EXPECT_EQ(a.boundaryFaces, b.boundaryFaces);
    // Same seed, same result.
    TetMesh again = permuted(m, 12345);
    EXPECT_EQ(again.tets, p.tets);
}

// The bundled default scene, data/default-scene.vtk (docs/default-scene.md; made by
// tools/generate_default_scene): it reads, every tet is positive, the face table has no defects, the
// boundary is closed and consistently oriented, the topology is a solid torus (a genuinely non-convex
// mesh: a ray through the hole leaves and re-enters), and the fields follow their documented formulas.
#include "mesh/face_table.h"
#include "mesh/mesh_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

using namespace tetscan;

namespace {

const std::string kScenePath = std::string(TETSCAN_SOURCE_DIR) + "/data/default-scene.vtk";

// The domain and fields of docs/default-scene.md, restated here so that the file is checked against the
// documentation rather than against the generator's own code.
constexpr double kRingRadius = 1.0, kTubeRadius = 0.45, kBiteRadius = 0.35;
const Vec3 kBiteCentre{1.0, 0.0, 0.45};

double domainFunction(Vec3 p) {
    const double rho = std::hypot(p.x, p.y);
    const double torus = std::hypot(rho - kRingRadius, p.z) - kTubeRadius;
    const double ball = length(p - kBiteCentre) - kBiteRadius;
    return std::max(torus, -ball);
}

double density(Vec3 p) {
    const double amplitude[3] = {1.0, 0.7, 0.4}, angleDeg[3] = {90, 210, 330};
    const double sigma = 0.3, pi = std::acos(-1.0);
    double sum = 0.05;
    for (int i = 0; i < 3; ++i) {
        const Vec3 c{std::cos(angleDeg[i] * pi / 180), std::sin(angleDeg[i] * pi / 180), 0};
        sum += amplitude[i] * std::exp(-dot(p - c, p - c) / (2 * sigma * sigma));
    }
    return sum;
}

class DefaultScene : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { mesh_ = new TetMesh(readMesh(kScenePath)); }
    static void TearDownTestSuite() {
        delete mesh_;
        mesh_ = nullptr;
    }
    static const TetMesh &mesh() { return *mesh_; }
    static TetMesh *mesh_;
};
TetMesh *DefaultScene::mesh_ = nullptr;

} // namespace

TEST_F(DefaultScene, CountsMatchTheDocumentation) {
    // docs/default-scene.md states these; regenerate the doc when the file changes.
    EXPECT_EQ(mesh().vertexCount(), 5804u);
    EXPECT_EQ(mesh().tetCount(), 26284u);
    EXPECT_EQ(mesh().source.format, "VTK legacy");
    EXPECT_EQ(mesh().source.encoding.rfind("BINARY", 0), 0u) << mesh().source.encoding;
}

TEST_F(DefaultScene, EveryTetIsPositive) {
    double volume = 0;
    for (size_t t = 0; t < mesh().tetCount(); ++t) {
        const auto &v = mesh().tets[t];
        const double det = orientDeterminant(mesh().position(v[0]), mesh().position(v[1]), mesh().position(v[2]),
                                             mesh().position(v[3]));
        ASSERT_GT(det, 0) << "tet " << t;
        volume += det / 6;
    }
    // Solid torus 2 pi^2 R r^2 = 3.997 less the bite (about 0.10), within the boundary's approximation error.
    EXPECT_NEAR(volume, 3.8956, 0.0005);
}

TEST_F(DefaultScene, FaceTableIsCleanAndTheBoundaryIsAClosedOrientedSolidTorus) {
    FaceTableDefects defects;
    FaceTable table = buildFaceTable(mesh(), {}, &defects);
    EXPECT_TRUE(defects.ok()) << defects.overSharedCount << " over-shared, " << defects.sameSideCount << " same-side";
    EXPECT_EQ(table.size(), 55401u);
    EXPECT_EQ(table.boundaryCount(), 5666u);

    // Outward-oriented boundary triangles use every boundary edge once in each direction: closed and oriented.
    std::map<std::pair<Index, Index>, int> directed;
    double enclosed = 0;
    std::set<Index> boundaryVertices;
    for (size_t f = 0; f < table.size(); ++f) {
        if (!table.isBoundary(f)) continue;
        std::array<Index, 3> v = table.vertices[f];
        if (table.tetBelow[f] == kOutside) std::swap(v[1], v[2]);
        for (int e = 0; e < 3; ++e) {
            ++directed[{v[size_t(e)], v[size_t((e + 1) % 3)]}];
            boundaryVertices.insert(v[size_t(e)]);
        }
        const Vec3 p0 = mesh().position(v[0]), p1 = mesh().position(v[1]), p2 = mesh().position(v[2]);
        enclosed += dot(p0, cross(p1 - p0, p2 - p0)) / 6;
    }
    size_t unmatched = 0;
    for (const auto &[edge, count] : directed) {
        auto reverse = directed.find({edge.second, edge.first});
        if (count != 1 || reverse == directed.end() || reverse->second != 1) ++unmatched;
    }
    EXPECT_EQ(unmatched, 0u);
    EXPECT_NEAR(enclosed, 3.8956, 0.0005);
    // Surface Euler characteristic V - E + F = 0: a torus (genus 1), so the hole is really there.
    const long long surfaceEuler =
        (long long)boundaryVertices.size() - (long long)directed.size() / 2 + (long long)table.boundaryCount();
    EXPECT_EQ(surfaceEuler, 0);
    // Solid Euler characteristic V - E + F - T = 0 as well (a solid torus retracts onto a circle).
    std::set<std::pair<Index, Index>> edges;
    for (const auto &tet : mesh().tets)
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b)
                edges.insert({std::min(tet[size_t(a)], tet[size_t(b)]), std::max(tet[size_t(a)], tet[size_t(b)])});
    EXPECT_EQ((long long)mesh().vertexCount() - (long long)edges.size() + (long long)table.size() -
                  (long long)mesh().tetCount(),
              0);
}

TEST_F(DefaultScene, ARayThroughTheHoleLeavesAndReenters) {
    // A generic ray along x through the middle of the ring crosses the boundary four times:
    // in near x = -1.45, out near -0.55, in near 0.55, out near 1.45 (the tube is |rho - 1| < 0.45).
    FaceTable table = buildFaceTable(mesh());
    const Vec3 o{-3, 0.0123, 0.0371}, d{1, 0.00031, -0.00017};
    std::vector<double> xs;
    for (size_t f = 0; f < table.size(); ++f) {
        if (!table.isBoundary(f)) continue;
        const Vec3 p0 = mesh().position(table.vertices[f][0]), p1 = mesh().position(table.vertices[f][1]),
                   p2 = mesh().position(table.vertices[f][2]);
        const Vec3 e1 = p1 - p0, e2 = p2 - p0, q = cross(d, e2);
        const double det = dot(e1, q);
        if (det == 0) continue;
        const Vec3 s = o - p0, r = cross(s, e1);
        const double u = dot(s, q) / det, v = dot(d, r) / det, t = dot(e2, r) / det;
        if (u >= 0 && v >= 0 && u + v <= 1 && t > 0) xs.push_back(o.x + t * d.x);
    }
    std::sort(xs.begin(), xs.end());
    ASSERT_EQ(xs.size(), 4u);
    // The boundary is within CGAL's facet_distance (0.005) of the true surface; 0.02 allows for the ray's tilt.
    const double expected[4] = {-1.45, -0.55, 0.55, 1.45};
    for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(std::fabs(xs[size_t(i)]), std::fabs(expected[i]), 0.02) << i;
}

TEST_F(DefaultScene, VerticesLieInTheDomainAndFieldsFollowTheirFormulas) {
    const Field *rho = mesh().findField("density");
    const Field *vel = mesh().findField("velocity");
    ASSERT_NE(rho, nullptr);
    ASSERT_NE(vel, nullptr);
    EXPECT_EQ(mesh().findField(""), rho); // density is the default field
    ASSERT_EQ(vel->components, 3);
    double maxOutside = -1;
    for (Index v = 0; v < mesh().vertexCount(); ++v) {
        const Vec3 p = mesh().position(v);
        maxOutside = std::max(maxOutside, domainFunction(p));
        // Written as float64; recomputing may differ by libm's last-bit rounding of exp/sin/cos, and the sum
        // of four terms below 1.1 keeps that within 1e-14.
        ASSERT_NEAR(rho->values[v], density(p), 1e-14) << "vertex " << v;
        // -y, x and 0.5 z are exact in floating point.
        ASSERT_EQ(vel->values[3 * v + 0], -p.y);
        ASSERT_EQ(vel->values[3 * v + 1], p.x);
        ASSERT_EQ(vel->values[3 * v + 2], 0.5 * p.z);
    }
    // Surface vertices are bisected onto f = 0 to 1e-6 of the bounding radius (relative_error_bound);
    // 1e-5 leaves room for the sliver perturbation's re-projection.
    EXPECT_LE(maxOutside, 1e-5);
}

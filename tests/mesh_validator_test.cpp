// Validator checks on small hand-built meshes (one per check) and on the real datasets.
#include "mesh/mesh_reader.h"
#include "mesh/validation/mesh_validator.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace tetscan {
namespace {

TetMesh meshOf(std::initializer_list<Vec3> points, std::initializer_list<std::array<Index, 4>> tets) {
    TetMesh m;
    for (Vec3 p : points) m.addVertex(p);
    m.tets = tets;
    return m;
}

const Vec3 kO{0, 0, 0}, kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1};

const Finding &finding(const ValidationReport &r, const std::string &check) {
    const Finding *f = r.find(check);
    if (!f) throw std::runtime_error("no finding " + check);
    return *f;
}

// Every finding other than `except` has count 0.
void expectOnlyFindings(const ValidationReport &r, std::initializer_list<std::string> except) {
    for (const Finding &f : r.findings) {
        bool listed = false;
        for (const std::string &e : except) listed = listed || e == f.check;
        if (!listed) {
            EXPECT_EQ(f.count, 0u) << f.check << ": " << f.description;
        }
    }
}

TEST(MeshValidator, SingleTetIsValidWithFourBoundaryFaces) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ}, {{0, 1, 2, 3}}));
    EXPECT_TRUE(r.valid());
    expectOnlyFindings(r, {});
    EXPECT_EQ(r.statistics.faces, 4u);
    EXPECT_EQ(r.statistics.boundaryFaces, 4u);
    EXPECT_EQ(r.statistics.components, 1u);
    EXPECT_NEAR(r.statistics.tetVolume, 1.0 / 6, 1e-15);
    EXPECT_NEAR(r.statistics.boundaryVolume, 1.0 / 6, 1e-15);
    EXPECT_EQ(r.find("volume_mismatch")->skipped, false);
    EXPECT_NE(r.toText().find("result: valid"), std::string::npos);
}

TEST(MeshValidator, CubeSplitInFiveIsValidWithUnitVolume) {
    TetMesh m;
    for (int b = 0; b < 8; ++b) m.addVertex({double(b & 1), double((b >> 1) & 1), double((b >> 2) & 1)});
    m.tets = {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}};
    const ValidationReport r = validateMesh(m);
    expectOnlyFindings(r, {"inverted_tetrahedra"});
    EXPECT_TRUE(r.valid());
    EXPECT_EQ(r.statistics.faces, 16u);
    EXPECT_EQ(r.statistics.boundaryFaces, 12u);
    EXPECT_NEAR(r.statistics.tetVolume, 1.0, 1e-14);
    EXPECT_NEAR(r.statistics.boundaryVolume, 1.0, 1e-14);
    EXPECT_LT(r.statistics.volumeTolerance, 1e-12);
}

TEST(MeshValidator, InvertedTetIsARepair) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ}, {{0, 2, 1, 3}}));
    const Finding &f = finding(r, "inverted_tetrahedra");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{0});
    EXPECT_TRUE(f.repairable);
    EXPECT_TRUE(r.valid());
    expectOnlyFindings(r, {"inverted_tetrahedra"});
}

TEST(MeshValidator, ZeroVolumeTetIsARepair) {
    // Tet 1 is flat: all four corners in z = 0, sharing the face (0, 1, 2) with tet 0.
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ, {1, 1, 0}}, {{0, 1, 2, 3}, {0, 1, 2, 4}}));
    const Finding &f = finding(r, "zero_volume_tetrahedra");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{1});
    EXPECT_TRUE(f.repairable);
    EXPECT_TRUE(r.valid());
    EXPECT_EQ(r.statistics.repairedTetrahedra, 1u);
    expectOnlyFindings(r, {"zero_volume_tetrahedra"});
}

TEST(MeshValidator, RepeatedVertexTetIsARepair) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ}, {{0, 1, 2, 3}, {0, 0, 1, 2}}));
    const Finding &f = finding(r, "repeated_vertex_tetrahedra");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{1});
    EXPECT_TRUE(r.valid());
    expectOnlyFindings(r, {"repeated_vertex_tetrahedra"});
}

TEST(MeshValidator, FaceSharedByThreeTetsIsInvalid) {
    const ValidationReport r = validateMesh(
        meshOf({kO, kX, kY, {0.2, 0.2, 1}, {0.2, 0.2, -1}, {0.3, 0.3, 2}}, {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}}));
    EXPECT_EQ(finding(r, "over_shared_faces").count, 1u);
    EXPECT_FALSE(r.valid());
    ASSERT_FALSE(r.problems().empty());
    EXPECT_NE(r.problems()[0].find("1 faces shared by more than two tetrahedra"), std::string::npos) << r.problems()[0];
}

TEST(MeshValidator, TwoTetsSharingOnlyAnEdgeAreNonManifoldWithAnOpenBoundary) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ, {0, -1, 0}, {0, 0, -1}}, {{0, 1, 2, 3}, {0, 1, 4, 5}}));
    const Finding &edges = finding(r, "non_manifold_edges");
    EXPECT_EQ(edges.count, 1u);
    EXPECT_EQ(edges.firstIds, (std::vector<uint64_t>{0, 1}));
    EXPECT_EQ(finding(r, "non_manifold_vertices").firstIds, (std::vector<uint64_t>{0, 1}));
    // The edge is used by four boundary faces, so the boundary is not a closed 2-manifold there.
    const Finding &open = finding(r, "open_boundary_edges");
    EXPECT_EQ(open.count, 1u);
    EXPECT_EQ(open.firstIds, (std::vector<uint64_t>{0, 1}));
    EXPECT_TRUE(finding(r, "volume_mismatch").skipped);
    EXPECT_EQ(finding(r, "connected_components").count, 2u);
    EXPECT_FALSE(r.valid());
}

TEST(MeshValidator, TwoTetsSharingOnlyAVertexAreNonManifold) {
    const ValidationReport r =
        validateMesh(meshOf({kO, kX, kY, kZ, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}}, {{0, 1, 2, 3}, {0, 4, 5, 6}}));
    const Finding &vertices = finding(r, "non_manifold_vertices");
    EXPECT_EQ(vertices.count, 1u);
    EXPECT_EQ(vertices.firstIds, std::vector<uint64_t>{0});
    EXPECT_EQ(finding(r, "non_manifold_edges").count, 0u);
    EXPECT_EQ(finding(r, "open_boundary_edges").count, 0u);
    EXPECT_FALSE(r.valid());
}

TEST(MeshValidator, CrossingTetsGiveABoundarySelfIntersection) {
    const Vec3 s{0.2, 0.2, 0.2};
    const ValidationReport r =
        validateMesh(meshOf({kO, kX, kY, kZ, kO + s, kX + s, kY + s, kZ + s}, {{0, 1, 2, 3}, {4, 5, 6, 7}}));
    const Finding &f = finding(r, "boundary_self_intersections");
    EXPECT_GT(f.count, 0u);
    EXPECT_EQ(f.firstIds.size() % 2, 0u);
    EXPECT_EQ(f.firstIds[0], 0u);
    EXPECT_EQ(f.firstIds[1], 1u);
    EXPECT_FALSE(r.valid());
    // Each tet's boundary is consistent on its own, so the volumes still agree: the crossing test is what
    // catches this overlap.
    EXPECT_EQ(finding(r, "volume_mismatch").count, 0u);
}

TEST(MeshValidator, TetInsideItsNeighbourGivesAVolumeMismatchWithAClosedBoundary) {
    // Tet 1 shares face (0, 1, 2) with tet 0 but lies on the same side, inside it.
    const ValidationReport r =
        validateMesh(meshOf({kO, kX, kY, kZ, {0.2, 0.2, 0.1}}, {{0, 1, 2, 3}, {0, 1, 2, 4}}));
    EXPECT_EQ(finding(r, "open_boundary_edges").count, 0u);
    EXPECT_EQ(finding(r, "boundary_self_intersections").count, 0u);
    const Finding &volume = finding(r, "volume_mismatch");
    EXPECT_FALSE(volume.skipped);
    EXPECT_EQ(volume.count, 1u);
    EXPECT_GT(std::fabs(r.statistics.tetVolume - r.statistics.boundaryVolume), 1e-3);
    EXPECT_EQ(finding(r, "overlapping_tetrahedra").count, 1u);
    EXPECT_FALSE(r.valid());
}

TEST(MeshValidator, DuplicateVerticesAlongACrackAreWarnings) {
    // Tet 1 sits below tet 0's face (0, 1, 2) but uses copies 4, 5, 6 of those vertices: a zero-thickness crack.
    const ValidationReport r =
        validateMesh(meshOf({kO, kX, kY, kZ, kO, kX, kY, {0.2, 0.2, -1}}, {{0, 1, 2, 3}, {4, 5, 6, 7}}));
    const Finding &dup = finding(r, "duplicate_vertices");
    EXPECT_EQ(dup.count, 3u);
    EXPECT_EQ(dup.firstIds, (std::vector<uint64_t>{4, 5, 6}));
    EXPECT_TRUE(dup.warning);
    EXPECT_GT(finding(r, "boundary_contacts").count, 0u);
    EXPECT_EQ(finding(r, "boundary_self_intersections").count, 0u);
    EXPECT_TRUE(r.valid());
}

TEST(MeshValidator, UnusedVertexIsARepair) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ, {5, 5, 5}}, {{0, 1, 2, 3}}));
    const Finding &f = finding(r, "unused_vertices");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{4});
    EXPECT_TRUE(r.valid());
}

TEST(MeshValidator, NaNCoordinateIsInvalidAndSkipsTheVolumeCheck) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, {0, nan, 1}}, {{0, 1, 2, 3}}));
    const Finding &f = finding(r, "nonfinite_coordinates");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{3});
    EXPECT_TRUE(finding(r, "volume_mismatch").skipped);
    EXPECT_FALSE(r.valid());
}

// The range of the renderer's exact predicates (tet_mesh.h): the validator and the render command agree.
TEST(MeshValidator, CoordinatesBeyondTheExactRangeAreInvalid) {
    const ValidationReport huge = validateMesh(meshOf({kO, kX, kY, {0, 2e90, 1}}, {{0, 1, 2, 3}}));
    const Finding &f = finding(huge, "coordinates_beyond_exact_range");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{3});
    EXPECT_FALSE(huge.valid());
    const Vec3 tiny[4] = {{0, 0, 0}, {1e-95, 0, 0}, {0, 1e-95, 0}, {0, 0, 1e-95}};
    const ValidationReport small = validateMesh(meshOf({tiny[0], tiny[1], tiny[2], tiny[3]}, {{0, 1, 2, 3}}));
    EXPECT_EQ(finding(small, "mesh_below_exact_size").count, 1u);
    EXPECT_FALSE(small.valid());
    // Just inside both limits: nothing to report.
    const ValidationReport inside = validateMesh(meshOf({kO, kX, kY, {0, 9e89, 1}}, {{0, 1, 2, 3}}));
    EXPECT_EQ(finding(inside, "coordinates_beyond_exact_range").count, 0u);
    EXPECT_EQ(finding(inside, "mesh_below_exact_size").count, 0u);
}

TEST(MeshValidator, NaNFieldValueIsInvalid) {
    TetMesh m = meshOf({kO, kX, kY, kZ}, {{0, 1, 2, 3}});
    Field field;
    field.name = "pressure";
    field.values = {1, 2, std::numeric_limits<double>::infinity(), 4};
    m.pointFields.push_back(field);
    const ValidationReport r = validateMesh(m);
    const Finding &f = finding(r, "nonfinite_field_values");
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(f.firstIds, std::vector<uint64_t>{2});
    EXPECT_NE(f.description.find("pressure"), std::string::npos);
    EXPECT_FALSE(r.valid());
}

TEST(MeshValidator, TwoSeparateTetsAreTwoComponents) {
    const Vec3 s{3, 0, 0};
    const ValidationReport r =
        validateMesh(meshOf({kO, kX, kY, kZ, kO + s, kX + s, kY + s, kZ + s}, {{0, 1, 2, 3}, {4, 5, 6, 7}}));
    const Finding &f = finding(r, "connected_components");
    EXPECT_EQ(f.count, 2u);
    EXPECT_EQ(f.firstIds, (std::vector<uint64_t>{0, 1}));
    EXPECT_EQ(r.statistics.components, 2u);
    EXPECT_TRUE(r.valid());
    expectOnlyFindings(r, {"connected_components"});
}

TEST(MeshValidator, JsonReportParsesAndCarriesTheFindings) {
    const ValidationReport r = validateMesh(meshOf({kO, kX, kY, kZ}, {{0, 2, 1, 3}}));
    const nlohmann::json j = nlohmann::json::parse(r.toJson());
    EXPECT_TRUE(j["valid"].get<bool>());
    EXPECT_EQ(j["statistics"]["tetrahedra"].get<int>(), 1);
    bool seen = false;
    for (const auto &f : j["findings"])
        if (f["check"] == "inverted_tetrahedra") {
            seen = true;
            EXPECT_EQ(f["status"], "repair");
            EXPECT_EQ(f["count"].get<int>(), 1);
            EXPECT_EQ(f["first_ids"], nlohmann::json::array({0}));
        }
    EXPECT_TRUE(seen);
}

// The real datasets (../shared/data/*/SOURCE.md facts).
TEST(MeshValidatorData, SpxHasTwelveThousandInvertedTetsAndIsValid) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const ValidationReport r = validateMesh(readMesh(test::sharedData("spx/SPX.OFF")));
    EXPECT_EQ(finding(r, "inverted_tetrahedra").count, 12924u);
    EXPECT_TRUE(r.valid()) << r.toText();
    EXPECT_EQ(r.statistics.faces, 27252u);
    EXPECT_EQ(r.statistics.boundaryFaces, 2760u);
    EXPECT_NEAR(r.statistics.tetVolume, 118.382, 5e-4);
}

TEST(MeshValidatorData, BluntFinHasSeventySevenZeroVolumeTetsAndIsValid) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const ValidationReport r = validateMesh(readMesh(test::sharedData("bluntfin/bluntfin_tets.vtk")));
    EXPECT_EQ(finding(r, "zero_volume_tetrahedra").count, 77u);
    EXPECT_EQ(finding(r, "duplicate_vertices").count, 39u);
    EXPECT_EQ(r.statistics.faces, 381548u);
    EXPECT_EQ(r.statistics.boundaryFaces, 13516u);
    EXPECT_EQ(r.statistics.repairedTetrahedra, 187318u);
    EXPECT_EQ(finding(r, "boundary_self_intersections").count, 0u);
    EXPECT_GT(finding(r, "boundary_contacts").count, 0u); // faces exposed by the dropped zero-volume tets
    EXPECT_NEAR(r.statistics.tetVolume, 931.163, 5e-4);
    EXPECT_TRUE(r.valid()) << r.toText();
}

TEST(MeshValidatorData, PostIsValid) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const ValidationReport r = validateMesh(readMesh(test::sharedData("vtkdata_post_small/post.vtk")));
    EXPECT_EQ(r.statistics.faces, 18490u);
    EXPECT_EQ(r.statistics.boundaryFaces, 1980u);
    EXPECT_NEAR(r.statistics.tetVolume, 27.7949, 5e-4);
    EXPECT_TRUE(r.valid()) << r.toText();
}

TEST(MeshValidatorData, CombIsValid) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const ValidationReport r = validateMesh(readMesh(test::sharedData("comb/comb_tets.vtk")));
    EXPECT_EQ(r.statistics.faces, 437888u);
    EXPECT_EQ(r.statistics.boundaryFaces, 15616u);
    EXPECT_NEAR(r.statistics.tetVolume, 1061.70, 5e-3);
    expectOnlyFindings(r, {});
    EXPECT_TRUE(r.valid()) << r.toText();
}

} // namespace
} // namespace tetscan

// The renderer's repairs (src/mesh/validation/mesh_repair.h).
#include "mesh/mesh_reader.h"
#include "mesh/validation/exact_geometry.h"
#include "mesh/validation/mesh_repair.h"
#include "mesh/validation/mesh_validator.h"
#include "test_support.h"

#include <gtest/gtest.h>

namespace tetscan {
namespace {

TEST(MeshRepair, ReorientsInvertedDropsDegenerateAndCarriesCellFields) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}, Vec3{1, 1, 0}, Vec3{7, 7, 7}})
        m.addVertex(p);
    // 0: inverted, 1: zero volume (z = 0 plane), 2: repeats a vertex, 3: positive.
    m.tets = {{0, 2, 1, 3}, {0, 1, 2, 4}, {0, 0, 1, 3}, {0, 1, 2, 3}};
    Field cell;
    cell.name = "id";
    cell.association = FieldAssociation::Cell;
    cell.components = 2;
    cell.values = {0, 10, 1, 11, 2, 12, 3, 13};
    m.cellFields.push_back(cell);

    const RepairReport report = repairForRendering(m);
    EXPECT_EQ(report.reoriented, 1u);
    EXPECT_EQ(report.firstReoriented, std::vector<uint64_t>{0});
    EXPECT_EQ(report.droppedZeroVolume, 1u);
    EXPECT_EQ(report.droppedRepeatedVertex, 1u);
    EXPECT_EQ(report.firstDropped, (std::vector<uint64_t>{1, 2}));
    EXPECT_EQ(report.unusedVertices, 2u); // 4 (only in the dropped flat tet) and 5
    EXPECT_TRUE(report.changed());
    ASSERT_EQ(m.tetCount(), 2u);
    EXPECT_EQ(m.tets[0], (std::array<Index, 4>{0, 1, 2, 3})); // vertices 1 and 2 swapped
    EXPECT_EQ(m.tets[1], (std::array<Index, 4>{0, 1, 2, 3}));
    EXPECT_EQ(m.cellFields[0].values, (std::vector<double>{0, 10, 3, 13}));
    for (const auto &t : m.tets)
        EXPECT_EQ(exactOrientation(m.position(t[0]), m.position(t[1]), m.position(t[2]), m.position(t[3])), 1);

    const std::vector<std::string> lines = report.messages();
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0], "re-oriented 1 inverted tetrahedra (first: 0)");
    EXPECT_EQ(lines[1], "dropped 1 zero-volume tetrahedra");
    EXPECT_EQ(lines[2], "dropped 1 tetrahedra that repeat a vertex (first dropped: 1, 2)");
    EXPECT_EQ(lines[3], "ignored 2 unused vertices");
}

TEST(MeshRepair, CleanMeshIsUnchanged) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) m.addVertex(p);
    m.tets = {{0, 1, 2, 3}};
    const RepairReport report = repairForRendering(m);
    EXPECT_FALSE(report.changed());
    EXPECT_TRUE(report.messages().empty());
    EXPECT_EQ(m.tets[0], (std::array<Index, 4>{0, 1, 2, 3}));
}

// An orientation too close to zero for plain double arithmetic: the exact predicate still decides.
TEST(MeshRepair, NearlyFlatTetIsKeptByTheExactPredicate) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.25, 0.25, 1e-300}}) m.addVertex(p);
    m.tets = {{0, 1, 2, 3}};
    const RepairReport report = repairForRendering(m);
    EXPECT_EQ(report.droppedZeroVolume, 0u);
    EXPECT_EQ(m.tetCount(), 1u);
}

TEST(MeshRepairData, SpxAndBluntFin) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh spx = readMesh(test::sharedData("spx/SPX.OFF"));
    const RepairReport r1 = repairForRendering(spx);
    EXPECT_EQ(r1.reoriented, 12924u);
    EXPECT_EQ(spx.tetCount(), 12936u);
    EXPECT_EQ(r1.messages()[0].rfind("re-oriented 12,924 inverted tetrahedra (first: 0, 1, 4,", 0), 0u);
    TetMesh fin = readMesh(test::sharedData("bluntfin/bluntfin_tets.vtk"));
    const RepairReport r2 = repairForRendering(fin);
    EXPECT_EQ(r2.droppedZeroVolume, 77u);
    EXPECT_EQ(r2.reoriented, 0u);
    EXPECT_EQ(r2.unusedVertices, 19u); // used only by the dropped zero-volume tets (docs/validate.md)
    EXPECT_EQ(fin.tetCount(), 187318u);
    // After the repairs the mesh validates with nothing left to repair.
    const ValidationReport after = validateMesh(fin);
    EXPECT_EQ(after.find("zero_volume_tetrahedra")->count, 0u);
    EXPECT_TRUE(after.valid());
}

} // namespace
} // namespace tetscan

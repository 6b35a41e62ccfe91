// `tetscan validate` and `tetscan info` through the executable: exit codes, stdout and stderr.
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace tetscan::test {
namespace {

std::string quoted(const std::string &path) { return "'" + path + "'"; }

TEST(CliValidate, ValidMeshExitsZero) {
    const std::string path = testData("validate/cube5.vtk");
    const CommandResult r = runTetscan("validate " + quoted(path));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("mesh: 8 vertices, 5 tetrahedra, 16 faces (12 boundary)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("result: valid\n"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
}

TEST(CliValidate, RepairsAreListedAndTheMeshStaysValid) {
    const CommandResult r = runTetscan("validate " + quoted(testData("validate/zero_volume.vtk")));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("repair   zero_volume_tetrahedra"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("first: 1\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("repair   unused_vertices"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("result: valid (2 kind(s) of repair applied by the renderer, 0 warning(s))"),
              std::string::npos)
        << r.out;
}

TEST(CliValidate, OverlappingCellsExitOneWithTheProblemsOnStderr) {
    const std::string path = testData("validate/overlap.vtk");
    const CommandResult r = runTetscan("validate " + quoted(path));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.out.find("result: INVALID (2 problem(s))"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("tetscan: " + path +
                         ": invalid mesh: 1 faces whose two tetrahedra lie on the same side, i.e. overlapping cells"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(": invalid mesh: 1 volume mismatch"), std::string::npos) << r.err;
}

TEST(CliValidate, JsonGoesToStdout) {
    const CommandResult r = runTetscan("validate --json " + quoted(testData("validate/overlap.vtk")));
    EXPECT_EQ(r.exitCode, 1);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_FALSE(j["valid"].get<bool>());
    EXPECT_EQ(j["statistics"]["faces"].get<int>(), 7);
    EXPECT_EQ(j["problems"].size(), 2u);
}

TEST(CliValidate, UnreadableMeshExitsTwoWithTheReadersMessage) {
    const std::string path = testData("validate/truncated.vtk");
    const CommandResult r = runTetscan("validate " + quoted(path));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("tetscan: " + path + ":line 5: ", 0), 0u) << r.err;
    const CommandResult missing = runTetscan("validate /nonexistent/mesh.vtk");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("/nonexistent/mesh.vtk"), std::string::npos) << missing.err;
}

TEST(CliValidate, MissingArgumentIsAUsageError) {
    const CommandResult r = runTetscan("validate");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("MESH is required"), std::string::npos) << r.err;
}

TEST(CliInfo, PrintsCountsBoundsFieldsAndFormat) {
    const std::string path = testData("validate/cube5.vtk");
    const CommandResult r = runTetscan("info " + quoted(path));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    for (const char *line : {"format: VTK legacy", "vertices: 8\n", "tetrahedra: 5\n", "input cells: 5\n",
                             "faces: 16\n", "boundary faces: 12\n", "bounds: x [0, 1], y [0, 1], z [0, 1]\n",
                             "fields: 3\n", "  temperature: point, 1 component, float, range [0, 7]\n",
                             "  velocity: point, 3 components, float, magnitude range [0, 5]\n",
                             "    component 0 range [0, 3]\n", "    component 1 range [0, 4]\n",
                             "    component 2 range [0, 2]\n", "  region: cell, 1 component, int, range [1, 3]\n"})
        EXPECT_NE(r.out.find(line), std::string::npos) << "missing: " << line << "\n" << r.out;
}

TEST(CliInfo, UnreadableMeshExitsOneWithTheReadersMessage) {
    const std::string path = testData("validate/truncated.vtk");
    const CommandResult r = runTetscan("info " + quoted(path));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("tetscan: " + path + ":line 5: ", 0), 0u) << r.err;
}

TEST(CliData, InfoAndValidateOnTheRealDatasets) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    const CommandResult spx = runTetscan("validate " + quoted(sharedData("spx/SPX.OFF")));
    EXPECT_EQ(spx.exitCode, 0) << spx.err;
    EXPECT_NE(spx.out.find("repair   inverted_tetrahedra                12,924"), std::string::npos) << spx.out;
    const CommandResult fin = runTetscan("validate " + quoted(sharedData("bluntfin/bluntfin_tets.vtk")));
    EXPECT_EQ(fin.exitCode, 0) << fin.err;
    EXPECT_NE(fin.out.find("mesh: 40,960 vertices, 187,395 tetrahedra, 381,548 faces (13,516 boundary)"),
              std::string::npos)
        << fin.out;
    EXPECT_NE(fin.out.find("repair   zero_volume_tetrahedra                 77"), std::string::npos) << fin.out;
    const CommandResult post = runTetscan("info " + quoted(sharedData("vtkdata_post_small/post.vtk")));
    EXPECT_EQ(post.exitCode, 0) << post.err;
    EXPECT_NE(post.out.find("faces: 18,490\nboundary faces: 1,980\n"), std::string::npos) << post.out;
    EXPECT_NE(post.out.find("  Pressure: point, 1 component, float, range [0.35536769, 1.64124048]\n"), std::string::npos) << post.out;
    const CommandResult comb = runTetscan("info " + quoted(sharedData("comb/comb_tets.vtk")));
    EXPECT_EQ(comb.exitCode, 0) << comb.err;
    EXPECT_NE(comb.out.find("faces: 437,888\n"), std::string::npos) << comb.out;
    EXPECT_NE(comb.out.find("vertices: 47,025\ntetrahedra: 215,040\n"), std::string::npos) << comb.out;
}

} // namespace
} // namespace tetscan::test

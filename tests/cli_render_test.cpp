// `tetscan render` end to end: images and statistics are written, and bad scene input gets a clear message
// and the documented exit code (SPEC section 2) with no output file left behind.
#include "io/image_io.h"
#include "mesh/mesh_generators.h"
#include "mesh/vtk_writer.h"
#include "test_support.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace tetscan {
namespace {

using test::runTetscan;

std::string gridMesh() {
    static const std::string path = [] {
        std::string p = test::tempDir() + "/grid.vtk";
        writeVtkLegacy(cubeGrid(3, 3, 3, {0, 0, 0}, {1, 1, 1}, CubeSplit::Five), p);
        return p;
    }();
    return path;
}

std::string q(const std::string &s) { return "'" + s + "'"; }

TEST(CliRender, WritesPngExrAndStatistics) {
    const std::string dir = test::tempDir();
    auto r = runTetscan("render " + q(gridMesh()) + " -o " + q(dir + "/a.exr") + " --size 40x30 --stats " +
                        q(dir + "/s.json"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("wrote"), std::string::npos);
    Image img = readImage(dir + "/a.exr");
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(img.height, 30);
    float maxAlpha = 0;
    for (size_t k = 3; k < img.rgba.size(); k += 4) maxAlpha = std::max(maxAlpha, img.rgba[k]);
    EXPECT_GT(maxAlpha, 0.05f); // the default transfer function shows the mesh
    std::ifstream in(dir + "/s.json");
    nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["ranks"], 1);
    EXPECT_EQ(j["width"], 40);
    EXPECT_EQ(j["tetrahedra"], 135);
    EXPECT_GT(j["per_rank"][0]["fragments"].get<uint64_t>(), 0u);
    EXPECT_EQ(j["per_rank"][0]["broken_chains"], 0);
    EXPECT_TRUE(j["phases_s"].contains("render"));
    r = runTetscan("render " + q(gridMesh()) + " -o " + q(dir + "/sub/a.png") + " --size 20x20 --quiet");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir + "/sub/a.png"));
    EXPECT_EQ(r.err, "");
}

struct BadCase {
    std::string view; // JSON, or empty
    std::string extra;
    int exitCode;
    std::string message;
};

TEST(CliRender, BadSceneInputIsRejectedWithMessageAndExitCode) {
    const BadCase cases[] = {
        {R"({"eye":[1,1,1],"target":[1,1,1],"up":[0,1,0]})", "", 1, "eye and target are the same point"},
        {R"({"eye":[0,0,5],"target":[0,0,0],"up":[0,0,1]})", "", 1, "up is parallel to the view direction"},
        {R"({"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0],"fov_y_deg":180})", "", 1, "fov_y_deg must lie in (0, 180)"},
        {R"({"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0],"fov_y_deg":0})", "", 1, "fov_y_deg must lie in (0, 180)"},
        {R"({"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0],"projection":"fisheye"})", "", 1, "\"projection\" must be"},
        {R"({"eye":[0,0],"target":[0,0,0]})", "", 1, "\"eye\" must be an array of 3 numbers"},
        {R"({"eye":[1e95,0,0],"target":[0,0,0],"up":[0,1,0]})", "", 2, "the eye has a coordinate beyond +-1e+90"},
        {"", "--size 0x10", 2, "--size 0x10 is outside"},
        {"", "--size 100000x100000", 2, "is outside 1x1 .. 65536x65536"},
        {"", "--size big", 2, "--size must look like 512x512"},
        {"", "--integrator simpson", 2, "unknown integrator"},
        {"", "--background 2,0,0", 2, "--background must be three numbers in [0,1]"},
        {"", "--field nosuch", 1, "no field named \"nosuch\""},
        {"", "--zoom -1", 2, "--zoom must be a positive number"},
        {"", "--scheme diagonal", 2, "--scheme must be horizontal or recursive"},
    };
    for (const BadCase &c : cases) {
        const std::string dir = test::tempDir();
        const bool sized = c.extra.find("--size") != std::string::npos;
        std::string args = "render " + q(gridMesh()) + " -o " + q(dir + "/out.png") + (sized ? " " : " --size 16x16 ") + c.extra;
        if (!c.view.empty()) args += " --view " + q(test::writeTempFile("view.json", c.view));
        const auto r = runTetscan(args);
        EXPECT_EQ(r.exitCode, c.exitCode) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected \"" << c.message << "\" in: " << r.err;
        EXPECT_FALSE(std::filesystem::exists(dir + "/out.png")) << args;
    }
}

TEST(CliRender, BadTransferFunctionsAreRejected) {
    const std::pair<std::string, std::string> cases[] = {
        {R"({"RGBPoints":[0,0,0,0, 1,1,1,1],"Points":[1,0.5,0.5,0, 0,0.2,0.5,0]})", "scalars are not sorted"},
        {R"({"RGBPoints":[0,0,0,0],"Points":[0,1.5,0.5,0]})", "opacity in [0, 1]"},
        {R"({"RGBPoints":[0,0,0,0]})", "missing \"Points\""},
        {R"({"RGBPoints":[0,0,0,0],"Points":[0,0.5,0.3,0]})", "midpoint/sharpness must be 0.5/0.0"},
        {R"({"RGBPoints":[0,0,0,0],"Points":[0,0.5,0.5,0],"unit_distance":0})", "unit_distance must be positive"},
        {R"({"RGBPoints":[0,0,0],"Points":[0,0.5,0.5,0]})", "not a multiple of 4"},
        {"{not json", "not valid JSON"},
    };
    for (const auto &c : cases) {
        const std::string dir = test::tempDir();
        const auto r = runTetscan("render " + q(gridMesh()) + " -o " + q(dir + "/out.png") + " --size 8x8 --tf " +
                                  q(test::writeTempFile("tf.json", c.first)));
        EXPECT_EQ(r.exitCode, 1) << c.first;
        EXPECT_NE(r.err.find(c.second), std::string::npos) << "expected \"" << c.second << "\" in: " << r.err;
        EXPECT_NE(r.err.find("tf.json"), std::string::npos) << r.err; // names the file
        EXPECT_FALSE(std::filesystem::exists(dir + "/out.png"));
    }
}

TEST(CliRender, NonFiniteFieldIsRejected) {
    TetMesh mesh = cubeGrid(1, 1, 1);
    mesh.pointFields[0].values[3] = std::nan("");
    const std::string path = test::tempDir() + "/nan.vtk";
    writeVtkLegacy(mesh, path);
    const auto r = runTetscan("render " + q(path) + " -o " + q(test::tempDir() + "/o.png") + " --size 8x8");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("not finite at vertex 3"), std::string::npos) << r.err;
}

// The exact coverage predicates have a stated range (render/frame_setup.cpp): beyond it a clean error, not a
// wrong image.
TEST(CliRender, CoordinatesBeyondTheExactPredicateRangeAreRejected) {
    {
        TetMesh mesh = cubeGrid(1, 1, 1);
        mesh.x[2] = 3e90;
        const std::string path = test::tempDir() + "/huge.vtk";
        writeVtkLegacy(mesh, path);
        const auto r = runTetscan("render " + q(path) + " -o " + q(test::tempDir() + "/o.png") + " --size 8x8");
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_NE(r.err.find("huge.vtk: vertex 2 has a coordinate beyond +-1e+90"), std::string::npos) << r.err;
    }
    {
        const TetMesh mesh = scaled(cubeGrid(1, 1, 1), 1e-95);
        const std::string path = test::tempDir() + "/tiny.vtk";
        writeVtkLegacy(mesh, path);
        const auto r = runTetscan("render " + q(path) + " -o " + q(test::tempDir() + "/o.png") + " --size 8x8");
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_NE(r.err.find("tiny.vtk: the mesh is 1.73e-95 across, below 1e-90"), std::string::npos) << r.err;
    }
    {
        // Just inside the range renders.
        const TetMesh mesh = scaled(cubeGrid(1, 1, 1), 1e89);
        const std::string path = test::tempDir() + "/large.vtk";
        writeVtkLegacy(mesh, path);
        const auto r = runTetscan("render " + q(path) + " -o " + q(test::tempDir() + "/o.png") + " --size 8x8");
        EXPECT_EQ(r.exitCode, 0) << r.err;
    }
}

TEST(CliRender, MissingMeshIsAnInputError) {
    const auto r = runTetscan("render /nonexistent/mesh.vtk -o " + q(test::tempDir() + "/o.png"));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("/nonexistent/mesh.vtk"), std::string::npos) << r.err;
}

} // namespace
} // namespace tetscan

// `tetscan diff` through the executable: messages and exit codes (0 pass, 1 fail, 2 unusable).
#include "io/image_io.h"
#include "test_support.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace tetscan {
namespace {

using test::runTetscan;

std::string writeConstant(const std::string &name, int w, int h, float v, int dx = -1, float dv = 0) {
    Image img(w, h);
    for (float &x : img.rgba) x = v;
    if (dx >= 0) img.pixel(dx, 0)[1] += dv;
    const std::string path = test::tempDir() + "/" + name;
    writeImage(img, path);
    return path;
}

std::string q(const std::string &s) { return "'" + s + "'"; }

TEST(CliDiff, IdenticalImagesPass) {
    const std::string a = writeConstant("a.exr", 16, 8, 0.25f), b = writeConstant("b.exr", 16, 8, 0.25f);
    const auto r = runTetscan("diff " + q(a) + " " + q(b));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("16x8, 4 channels"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("PSNR inf dB"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("PASS"), std::string::npos) << r.out;
}

TEST(CliDiff, DifferenceFailsAndNamesTheWorstPixel) {
    const std::string a = writeConstant("a.exr", 16, 8, 0.25f), b = writeConstant("b.exr", 16, 8, 0.25f, 5, 0.125f);
    const auto r = runTetscan("diff " + q(a) + " " + q(b));
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.out.find("max error 0.125 at pixel (5, 0) channel G"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 of 512 values"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("FAIL (more than 0% of values over 1e-06)"), std::string::npos) << r.out;
    // Tolerated by thresholds: pass.
    EXPECT_EQ(runTetscan("diff " + q(a) + " " + q(b) + " --fail 0.2").exitCode, 0);
    EXPECT_EQ(runTetscan("diff " + q(a) + " " + q(b) + " --failpercent 1").exitCode, 0);
    const auto hard = runTetscan("diff " + q(a) + " " + q(b) + " --failpercent 1 --hardfail 0.1");
    EXPECT_EQ(hard.exitCode, 1);
    EXPECT_NE(hard.out.find("max error over the hard limit 0.1"), std::string::npos) << hard.out;
}

TEST(CliDiff, JsonAndHeatMap) {
    const std::string a = writeConstant("a.exr", 16, 8, 0.25f), b = writeConstant("b.exr", 16, 8, 0.25f, 5, 0.125f);
    const std::string heat = test::tempDir() + "/heat.png";
    const auto r = runTetscan("diff " + q(a) + " " + q(b) + " --json --heatmap " + q(heat));
    EXPECT_EQ(r.exitCode, 1) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["pass"], false);
    EXPECT_EQ(j["max_pixel"], nlohmann::json::array({5, 0}));
    EXPECT_EQ(j["max_channel"], "G");
    EXPECT_DOUBLE_EQ(j["max_error"].get<double>(), 0.125);
    EXPECT_EQ(j["over_threshold"], 1);
    EXPECT_TRUE(j["thresholds"]["hardfail"].is_null());
    int channels = 0;
    const Image h = readImage(heat, &channels);
    EXPECT_GE(h.width, 16);
    EXPECT_GT(h.height, 8); // image plus legend
    EXPECT_FLOAT_EQ(h.pixel(5, 0)[0], 1.0f); // the worst pixel is white
}

TEST(CliDiff, SizeMismatchIsUnusable) {
    const std::string a = writeConstant("a.exr", 16, 8, 0.25f), b = writeConstant("b.exr", 8, 16, 0.25f);
    const auto r = runTetscan("diff " + q(a) + " " + q(b));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(r.err, "tetscan diff: size mismatch: " + a + " is 16x8, " + b + " is 8x16\n");
}

TEST(CliDiff, ChannelMismatchIsUnusable) {
    const std::string a = writeConstant("a.exr", 4, 4, 0.25f), b = writeConstant("b.png", 4, 4, 0.25f);
    const auto r = runTetscan("diff " + q(a) + " " + q(b));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(r.err, "tetscan diff: channel mismatch: " + a + " has 4 channels, " + b +
                         " has 3 (compare an EXR with an EXR, a PNG with a PNG)\n");
}

TEST(CliDiff, MissingFileAndBadArgumentsAreUnusable) {
    const std::string a = writeConstant("a.exr", 4, 4, 0.25f), missing = test::tempDir() + "/nope.exr";
    const auto r = runTetscan("diff " + q(a) + " " + q(missing));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(r.err, "tetscan diff: " + missing + ": no such image file\n");
    const auto neg = runTetscan("diff " + q(a) + " " + q(a) + " --fail -1");
    EXPECT_EQ(neg.exitCode, 2);
    EXPECT_NE(neg.err.find("thresholds must be"), std::string::npos) << neg.err;
    const auto heat = runTetscan("diff " + q(a) + " " + q(a) + " --heatmap out.exr");
    EXPECT_EQ(heat.exitCode, 2);
    EXPECT_EQ(heat.err, "tetscan diff: out.exr: the heat map is a .png\n");
    EXPECT_EQ(runTetscan("diff " + q(a)).exitCode, 2); // B missing: CLI11 usage error
}

} // namespace
} // namespace tetscan

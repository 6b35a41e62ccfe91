// The OpenImageIO module (src/io/image_codec.h): loaded only by commands that read or write an image, and
// found from an installed tree as from the build tree.
#include "io/image_io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

std::string q(const std::string &s) { return "'" + s + "'"; }

const std::string kDefaultScene = std::string(TETSCAN_SOURCE_DIR) + "/data/default-scene.vtk";

// LD_DEBUG=files makes the dynamic loader list on stderr every object it loads, linked or dlopen'ed.
TEST(ImageModule, IsLoadedOnlyByCommandsThatReadOrWriteImages) {
    const auto info = test::runCommand("LD_DEBUG=files " + q(TETSCAN_BIN) + " info " + q(test::testData("vtk/two_tets_ascii.vtk")));
    ASSERT_EQ(info.exitCode, 0) << info.err;
    EXPECT_EQ(info.err.find("libOpenImageIO"), std::string::npos) << "info loaded OpenImageIO";
    EXPECT_EQ(info.err.find("libtetscan_oiio"), std::string::npos);

    const std::string out = test::tempDir() + "/x.png";
    const auto render = test::runCommand("LD_DEBUG=files " + q(TETSCAN_BIN) + " render " + q(kDefaultScene) +
                                         " --size 16x12 --quiet -o " + q(out));
    ASSERT_EQ(render.exitCode, 0) << render.err.substr(render.err.size() > 2000 ? render.err.size() - 2000 : 0);
    EXPECT_NE(render.err.find("libtetscan_oiio.so"), std::string::npos);
    EXPECT_NE(render.err.find("libOpenImageIO"), std::string::npos);
    const Image image = readImage(out);
    EXPECT_EQ(image.width, 16);
    EXPECT_EQ(image.height, 12);
}

// `cmake --install` puts the module in lib/tetscan and gives tetscan a run path relative to its own folder,
// so the installed tree works wherever it is; without the module, writing an image fails with its name.
TEST(ImageModule, InstalledTetscanFindsItAndNamesItWhenMissing) {
    const std::string prefix = test::tempDir() + "/prefix";
    const auto install = test::runCommand("cmake --install " + q(TETSCAN_BUILD_DIR) + " --prefix " + q(prefix));
    ASSERT_EQ(install.exitCode, 0) << install.out << install.err;
    const std::string module = prefix + "/lib/tetscan/libtetscan_oiio.so";
    ASSERT_TRUE(fs::exists(module)) << install.out;
    // Moved away from the build tree: only the relative run path can find the module.
    const std::string moved = test::tempDir() + "/moved";
    fs::rename(prefix, moved);
    const std::string out = test::tempDir() + "/x.exr";
    const auto render = test::runCommand(q(moved + "/bin/tetscan") + " render " + q(kDefaultScene) + " --size 16x12 --quiet -o " + q(out));
    ASSERT_EQ(render.exitCode, 0) << render.err;
    EXPECT_EQ(readImage(out).width, 16);

    fs::remove(moved + "/lib/tetscan/libtetscan_oiio.so");
    const std::string missing = test::tempDir() + "/y.exr";
    const auto failed = test::runCommand(q(moved + "/bin/tetscan") + " render " + q(kDefaultScene) + " --size 16x12 --quiet -o " + q(missing));
    EXPECT_EQ(failed.exitCode, 1);
    EXPECT_NE(failed.err.find("tetscan: cannot load the image module libtetscan_oiio.so"), std::string::npos) << failed.err;
    EXPECT_FALSE(fs::exists(missing));
    // Commands that write no image still work.
    const auto info = test::runCommand(q(moved + "/bin/tetscan") + " info " + q(test::testData("vtk/two_tets_ascii.vtk")));
    EXPECT_EQ(info.exitCode, 0) << info.err;
}

} // namespace
} // namespace tetscan

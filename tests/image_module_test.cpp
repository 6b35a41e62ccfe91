// The OpenImageIO module (src/io/image_codec.h): loaded only by commands that read or write an image, and
// found from an installed tree as from the build tree.
#include "io/image_io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <dlfcn.h>
#include <filesystem>
#include <thread>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

std::string q(const std::string &s) { return "'" + s + "'"; }

const std::string kDefaultScene = std::string(TETSCAN_SOURCE_DIR) + "/data/default-scene.vtk";

// Whether the module is in this process (RTLD_NOLOAD: only looked up, never loaded here).
bool moduleLoaded() {
    void *handle = dlopen("libtetscan_oiio.so", RTLD_NOW | RTLD_NOLOAD);
    if (handle) dlclose(handle); // drops the reference the look-up took
    return handle != nullptr;
}

// First in the file (ctest also runs each test in a process of its own): nothing has loaded the module yet.
TEST(ImageModule, PreloadLoadsItOnItsOwnThreadAndImagesThenWork) {
    ASSERT_FALSE(moduleLoaded()) << "an earlier test of this process loaded the module";
    { const ImageModulePreload preload; } // joined here
    EXPECT_TRUE(moduleLoaded());
    Image image(3, 2);
    image.rgba[0] = 0.5f;
    image.rgba[3] = 1.0f;
    const std::string path = test::tempDir() + "/preloaded.exr";
    writeImage(image, path);
    const Image back = readImage(path);
    EXPECT_EQ(back.width, 3);
    EXPECT_EQ(back.rgba[0], 0.5f);
    // A second preload, the module already loaded, and one still running when an image call comes.
    { const ImageModulePreload again; }
    const ImageModulePreload running;
    EXPECT_EQ(readImage(path).height, 2);
}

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

    // With one thread on a machine of several cores the module is loaded while the scene is prepared and rendered
    // (ImageModulePreload); with every core rendering it is loaded to write: either way the same image.
    const std::string preloaded = test::tempDir() + "/x1.exr";
    const auto oneThread = test::runCommand(q(moved + "/bin/tetscan") + " render " + q(kDefaultScene) +
                                            " --size 16x12 --threads 1 --quiet -o " + q(preloaded));
    ASSERT_EQ(oneThread.exitCode, 0) << oneThread.err;
    const Image a = readImage(out), b = readImage(preloaded);
    EXPECT_EQ(a.rgba, b.rgba);

    // Without the module, writing fails with its name, preloaded or not.
    fs::remove(moved + "/lib/tetscan/libtetscan_oiio.so");
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    for (const std::string &threads : {std::string("1"), std::to_string(cores)}) {
        const std::string missing = test::tempDir() + "/y" + threads + ".exr";
        const auto failed = test::runCommand(q(moved + "/bin/tetscan") + " render " + q(kDefaultScene) +
                                             " --size 16x12 --quiet --threads " + threads + " -o " + q(missing));
        EXPECT_EQ(failed.exitCode, 1) << "--threads " << threads;
        EXPECT_NE(failed.err.find("tetscan: cannot load the image module libtetscan_oiio.so"), std::string::npos)
            << "--threads " << threads << ": " << failed.err;
        EXPECT_FALSE(fs::exists(missing));
    }
    // Commands that write no image still work.
    const auto info = test::runCommand(q(moved + "/bin/tetscan") + " info " + q(test::testData("vtk/two_tets_ascii.vtk")));
    EXPECT_EQ(info.exitCode, 0) << info.err;
}

} // namespace
} // namespace tetscan

// Image files: EXR round trip (float, premultiplied), PNG compositing and quantisation, atomic writes.
#include "core/error.h"
#include "io/image_io.h"
#include "test_support.h"

#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

Image gradient(int w, int h) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float *p = img.pixel(x, y);
            const float a = float(x) / float(w - 1);
            p[0] = 0.5f * a, p[1] = 0.25f * a, p[2] = float(y) / float(h - 1) * a, p[3] = a;
        }
    return img;
}

TEST(ImageIo, FormatFromExtension) {
    EXPECT_EQ(imageFormatFromPath("a/b.EXR"), ImageFormat::Exr);
    EXPECT_EQ(imageFormatFromPath("x.png"), ImageFormat::Png);
    try {
        imageFormatFromPath("out.jpg");
        FAIL() << "expected UsageError";
    } catch (const UsageError &e) {
        EXPECT_STREQ(e.what(), "out.jpg: unsupported image extension \".jpg\" (use .exr or .png)");
    }
}

TEST(ImageIo, ExrRoundTripIsExactFloatRgba) {
    const Image img = gradient(17, 9);
    const std::string path = test::tempDir() + "/g.exr";
    writeImage(img, path);
    int channels = 0;
    const Image back = readImage(path, &channels);
    EXPECT_EQ(channels, 4);
    ASSERT_EQ(back.width, 17);
    ASSERT_EQ(back.height, 9);
    EXPECT_EQ(back.rgba, img.rgba); // float written as float: bit for bit
}

TEST(ImageIo, PngIsCompositedOverTheBackgroundIn8Bits) {
    Image img(2, 1);
    float *p = img.pixel(0, 0);
    p[0] = 0.2f, p[1] = 0.0f, p[2] = 0.1f, p[3] = 0.5f; // premultiplied
    float *q = img.pixel(1, 0);
    q[0] = q[1] = q[2] = q[3] = 0; // transparent: shows the background
    const std::string path = test::tempDir() + "/c.png";
    writeImage(img, path, {1.0, 0.5, 0.0});
    int channels = 0;
    const Image back = readImage(path, &channels);
    EXPECT_EQ(channels, 3);
    // C + (1 - A) * bg = (0.7, 0.25, 0.1) -> round(255 v) / 255.
    EXPECT_FLOAT_EQ(back.pixel(0, 0)[0], 179 / 255.0f);
    EXPECT_FLOAT_EQ(back.pixel(0, 0)[1], 64 / 255.0f);
    EXPECT_FLOAT_EQ(back.pixel(0, 0)[2], 26 / 255.0f);
    EXPECT_FLOAT_EQ(back.pixel(0, 0)[3], 1.0f);
    EXPECT_FLOAT_EQ(back.pixel(1, 0)[0], 1.0f);
    EXPECT_FLOAT_EQ(back.pixel(1, 0)[1], 128 / 255.0f);
    EXPECT_FLOAT_EQ(back.pixel(1, 0)[2], 0.0f);
}

TEST(ImageIo, WriteLeavesNoTemporaryFileBehind) {
    const std::string dir = test::tempDir();
    writeImage(gradient(4, 4), dir + "/a.png");
    writeImage(gradient(4, 4), dir + "/a.png"); // replaces atomically
    int files = 0;
    for (const auto &e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename(), "a.png");
    }
    EXPECT_EQ(files, 1);
}

TEST(ImageIo, UnwritableFolderThrowsInputErrorAndLeavesNothing) {
    if (geteuid() == 0) {
        // root ignores directory permissions: use a folder that does not exist instead.
        const std::string path = test::tempDir() + "/missing/sub/out.exr";
        try {
            writeImage(gradient(4, 4), path);
            FAIL() << "expected InputError";
        } catch (const InputError &e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find("cannot write"), std::string::npos) << e.what();
        }
        EXPECT_FALSE(fs::exists(path));
        return;
    }
    const std::string dir = test::tempDir() + "/ro";
    fs::create_directories(dir);
    chmod(dir.c_str(), 0555);
    const std::string path = dir + "/out.png";
    EXPECT_THROW(writeImage(gradient(4, 4), path), InputError);
    EXPECT_TRUE(fs::is_empty(dir));
    chmod(dir.c_str(), 0755);
}

TEST(ImageIo, MissingAndCorruptFilesAreInputErrors) {
    const std::string missing = test::tempDir() + "/none.exr";
    try {
        readImage(missing);
        FAIL();
    } catch (const InputError &e) {
        EXPECT_EQ(std::string(e.what()), missing + ": no such image file");
    }
    const std::string bad = test::writeTempFile("bad.png", "this is not a png");
    try {
        readImage(bad);
        FAIL();
    } catch (const InputError &e) {
        EXPECT_EQ(e.file(), bad);
        EXPECT_NE(std::string(e.what()).find("not a readable image"), std::string::npos) << e.what();
    }
}

} // namespace
} // namespace tetscan

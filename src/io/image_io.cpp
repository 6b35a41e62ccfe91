// Image files through OpenImageIO 2.4, by way of the module that holds the project's only OpenImageIO
// code (image_codec.h).
#include "io/image_io.h"

#include "core/error.h"
#include "io/image_codec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace tetscan {

namespace fs = std::filesystem;

namespace {

// Larger images than this are refused before allocating (same limit as the renderer's --size: 65536
// per side and 2^31 pixels in all).
constexpr long long kMaxImageSide = 65536;
constexpr long long kMaxImagePixels = 1ll << 31;

std::string lowerExtension(const std::string &path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// A name next to the final one (same folder, so the rename stays on one file system), with the same
// extension so that the format is unambiguous; unique per process and call.
std::string temporaryNameFor(const std::string &path) {
    static std::mt19937_64 rng(std::random_device{}());
    const fs::path p(path);
    const std::string name = "." + p.filename().string() + ".tmp" + std::to_string(getpid()) + "-" +
                             std::to_string(rng() % 1000000000ull) + p.extension().string();
    return (p.parent_path() / name).string();
}

} // namespace

ImageModulePreload::ImageModulePreload()
    : loader_([] {
          try {
              imageCodec();
          } catch (...) {
              // Reported by the first image call, which loads it again (and fails the same way).
          }
      }) {}

ImageModulePreload::~ImageModulePreload() { loader_.join(); }

ImageFormat imageFormatFromPath(const std::string &path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") return ImageFormat::Exr;
    if (ext == ".png") return ImageFormat::Png;
    throw UsageError(path + ": unsupported image extension \"" + ext + "\" (use .exr or .png)");
}

void writeImage(const Image &image, const std::string &path, std::array<double, 3> background) {
    const ImageFormat format = imageFormatFromPath(path);
    if (image.width <= 0 || image.height <= 0 || image.rgba.size() != size_t(image.width) * size_t(image.height) * 4)
        throw InputError(path, "", "cannot write an empty or inconsistent image");

    std::vector<unsigned char> bytes;
    const void *pixels = nullptr;
    const bool exr = format == ImageFormat::Exr;
    if (exr) {
        pixels = image.rgba.data();
    } else {
        // Composite over the background, then quantise to 8 bits with rounding.
        bytes.resize(size_t(image.width) * size_t(image.height) * 3);
        for (size_t i = 0, n = size_t(image.width) * size_t(image.height); i < n; ++i) {
            const float *px = &image.rgba[i * 4];
            for (int c = 0; c < 3; ++c) {
                double v = double(px[c]) + (1.0 - double(px[3])) * background[size_t(c)];
                v = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
                bytes[i * 3 + size_t(c)] = (unsigned char)std::lround(v * 255.0);
            }
        }
        pixels = bytes.data();
    }

    const std::string temp = temporaryNameFor(path);
    std::string why;
    bool ok = imageCodec().write(temp, path, image.width, image.height, exr ? 4 : 3, exr, exr, pixels, why);
    if (ok) {
        std::error_code ec;
        fs::rename(temp, path, ec);
        if (ec) ok = false, why = ec.message();
    }
    if (!ok) {
        std::error_code ignore;
        fs::remove(temp, ignore);
        throw InputError(path, "", "cannot write: " + why);
    }
}

Image readImage(const std::string &path, int *channelsInFile) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(path, "", "no such image file");
    std::string why;
    std::unique_ptr<ImageFileReader> in = imageCodec().open(path, why);
    if (!in) throw InputError(path, "", "not a readable image" + (why.empty() ? std::string() : ": " + why));
    const long long w = in->width(), h = in->height(), nch = in->channels();
    if (w <= 0 || h <= 0 || nch <= 0 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels ||
        nch > 64)
        throw InputError(path, "", "image size " + std::to_string(w) + "x" + std::to_string(h) + " with " +
                                       std::to_string(nch) + " channels is outside the supported range");
    std::vector<float> raw(size_t(w * h * nch));
    if (!in->readFloats(raw.data(), why))
        throw InputError(path, "", "cannot read pixels" + (why.empty() ? std::string() : ": " + why));
    if (channelsInFile) *channelsInFile = int(nch);

    Image image(static_cast<int>(w), static_cast<int>(h));
    for (size_t i = 0, n = size_t(w * h); i < n; ++i) {
        const float *src = &raw[i * size_t(nch)];
        float *dst = &image.rgba[i * 4];
        if (nch == 1 || nch == 2) {
            dst[0] = dst[1] = dst[2] = src[0];
            dst[3] = nch == 2 ? src[1] : 1.0f;
        } else {
            dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
            dst[3] = nch >= 4 ? src[3] : 1.0f;
        }
    }
    return image;
}

} // namespace tetscan

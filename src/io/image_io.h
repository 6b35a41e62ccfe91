// Image files through OpenImageIO (in a module loaded on first use: image_codec.h).
//
// EXR: float RGBA, premultiplied, as rendered. PNG: 8-bit RGB composited over a background colour
// (C + (1 - A) * background), which is what a viewer shows. Writes are atomic: the image goes to a
// temporary file in the same folder and is renamed over the final name only when complete.
#pragma once

#include "core/image.h"

#include <array>
#include <string>
#include <thread>

namespace tetscan {

enum class ImageFormat { Exr, Png };

// From the extension (.exr, .png, case-insensitive); throws UsageError for anything else.
ImageFormat imageFormatFromPath(const std::string &path);

// Throws InputError (exit 1) if the file cannot be written; no partial file is left under `path`.
void writeImage(const Image &image, const std::string &path, std::array<double, 3> background = {0, 0, 0});

// Reads EXR or PNG as RGBA float. A PNG is read as stored (8-bit over its background, alpha 1 if it
// has none). Throws InputError if the file is missing or unreadable.
Image readImage(const std::string &path, int *channelsInFile = nullptr);

// Loads the image module (image_codec.h) on a thread of its own while the caller does other work, for a caller
// that will read or write an image later and leaves a core idle meanwhile: the load (about 0.3 s, most of a
// render's write phase; docs/performance.md, "Start-up") then runs on that core. The first image call waits for
// it if it is not done; a module that cannot be loaded is reported there, with the same message and exit code as
// without the preload. Joined on destruction. Worth it only with a spare core and no thread started meanwhile:
// the loader holds the dynamic linker's lock, and a thread started during the load waits for it to finish.
class ImageModulePreload {
  public:
    ImageModulePreload();
    ~ImageModulePreload();
    ImageModulePreload(const ImageModulePreload &) = delete;
    ImageModulePreload &operator=(const ImageModulePreload &) = delete;

  private:
    std::thread loader_;
};

} // namespace tetscan

// Image files through OpenImageIO (in a module loaded on first use: image_codec.h).
//
// EXR: float RGBA, premultiplied, as rendered. PNG: 8-bit RGB composited over a background colour
// (C + (1 - A) * background), which is what a viewer shows. Writes are atomic: the image goes to a
// temporary file in the same folder and is renamed over the final name only when complete.
#pragma once

#include "core/image.h"

#include <array>
#include <string>

namespace tetscan {

enum class ImageFormat { Exr, Png };

// From the extension (.exr, .png, case-insensitive); throws UsageError for anything else.
ImageFormat imageFormatFromPath(const std::string &path);

// Throws InputError (exit 1) if the file cannot be written; no partial file is left under `path`.
void writeImage(const Image &image, const std::string &path, std::array<double, 3> background = {0, 0, 0});

// Reads EXR or PNG as RGBA float. A PNG is read as stored (8-bit over its background, alpha 1 if it
// has none). Throws InputError if the file is missing or unreadable.
Image readImage(const std::string &path, int *channelsInFile = nullptr);

} // namespace tetscan

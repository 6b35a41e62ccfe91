// ImageCodec: the boundary between image_io.cpp and the OpenImageIO module (src/io/oiio/), which the
// tetscan executable loads with dlopen when it first reads or writes an image instead of linking it.
//
// Why a module: OpenImageIO 2.4 as Debian builds it pulls in about 260 shared libraries (OpenCV, FFmpeg,
// DCMTK, OpenVDB, ...), and the dynamic loader needs about 0.4 s to map and relocate them at every start of
// a process that links it, before main (measured: docs/performance.md, "Start-up"). Loaded on demand, a
// command that reads and writes no image (validate, info, every refusal of bad input, every MPI rank but
// the one that writes) does not pay it. Loading it on a second thread during a render was measured and
// rejected: the loader's mappings slowed the rendering thread by about as much as they overlapped.
//
// Only this header is shared: the module is built from it and OpenImageIO alone (no project library, so
// nothing in it is compiled twice), and the interface passes no exceptions, only results and messages.
#pragma once

#include <memory>
#include <string>

namespace tetscan {

// An image file opened for reading: its size, then its pixels as float.
class ImageFileReader {
  public:
    virtual ~ImageFileReader() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    virtual int channels() const = 0;
    // Reads every channel of every pixel, interleaved, converted to float; false with a message on failure.
    virtual bool readFloats(float *out, std::string &error) = 0;
};

class ImageCodec {
  public:
    virtual ~ImageCodec() = default;
    // Writes `channels` interleaved channels of width x height pixels (float when `asFloat`, else 8-bit) to
    // `path` in the format named by `formatPath`'s extension; with `associatedAlpha`, channel 3 is alpha and
    // the colour is premultiplied by it. False with a message on failure (a partial file may remain at `path`).
    virtual bool write(const std::string &path, const std::string &formatPath, int width, int height, int channels,
                       bool asFloat, bool associatedAlpha, const void *pixels, std::string &error) const = 0;
    // Opens `path` for reading; nullptr with a message if it is not a readable image.
    virtual std::unique_ptr<ImageFileReader> open(const std::string &path, std::string &error) const = 0;
};

// The module's file name (found through the executable's run path, like a linked library) and the
// extern "C" function it exports, which returns its codec (a static object of the module).
constexpr const char *kImageCodecModule = "libtetscan_oiio.so";
constexpr const char *kImageCodecEntryPoint = "tetscanImageCodec";
using ImageCodecEntryPoint = const ImageCodec *(*)();

// The codec, loading the module on first use (thread-safe). Throws Error (exit 1) naming the module if it
// cannot be loaded.
const ImageCodec &imageCodec();

} // namespace tetscan

// Loading the OpenImageIO module (image_codec.h): dlopen through the executable's run path, once.
#include "io/image_codec.h"

#include "core/error.h"

#include <dlfcn.h>

namespace tetscan {

namespace {

const ImageCodec *loadImageCodec() {
    // RTLD_NOW: a missing symbol fails here, with a message, rather than at first use.
    void *module = dlopen(kImageCodecModule, RTLD_NOW | RTLD_LOCAL);
    if (!module) {
        const char *why = dlerror();
        throw Error(kExitInvalidInput, std::string("cannot load the image module ") + kImageCodecModule + " (" +
                                           (why ? why : "unknown reason") +
                                           "): it is built and installed next to tetscan (docs/design.md)");
    }
    auto entry = reinterpret_cast<ImageCodecEntryPoint>(dlsym(module, kImageCodecEntryPoint));
    if (!entry) throw Error(kExitInvalidInput, std::string(kImageCodecModule) + " has no " + kImageCodecEntryPoint);
    return entry(); // the module stays loaded until the process ends
}

} // namespace

const ImageCodec &imageCodec() {
    // A function-local static: initialised once, thread-safe; a failed load throws here and is retried by
    // the next call (and fails again with the same message).
    static const ImageCodec &codec = *loadImageCodec();
    return codec;
}

} // namespace tetscan

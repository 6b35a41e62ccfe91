// The OpenImageIO module: ImageCodec (io/image_codec.h) on OpenImageIO 2.4. The only OpenImageIO code in
// the project; built as a module that the executable loads on demand (see image_codec.h for why).
#include "io/image_codec.h"

#include <OpenImageIO/imageio.h>

namespace tetscan {

namespace {

std::string errorOf(const std::string &ownError) {
    std::string e = ownError.empty() ? OIIO::geterror() : ownError;
    return e.empty() ? std::string("unknown OpenImageIO error") : e;
}

class OiioReader final : public ImageFileReader {
  public:
    explicit OiioReader(std::unique_ptr<OIIO::ImageInput> in) : in_(std::move(in)) {}
    int width() const override { return in_->spec().width; }
    int height() const override { return in_->spec().height; }
    int channels() const override { return in_->spec().nchannels; }
    bool readFloats(float *out, std::string &error) override {
        if (!in_->read_image(0, 0, 0, channels(), OIIO::TypeDesc::FLOAT, out)) {
            error = errorOf(in_->geterror());
            return false;
        }
        in_->close();
        return true;
    }

  private:
    std::unique_ptr<OIIO::ImageInput> in_;
};

class OiioCodec final : public ImageCodec {
  public:
    bool write(const std::string &path, const std::string &formatPath, int width, int height, int channels,
               bool asFloat, bool associatedAlpha, const void *pixels, std::string &error) const override {
        OIIO::ImageSpec spec(width, height, channels, asFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
        if (associatedAlpha) spec.alpha_channel = 3; // premultiplied (associated) alpha, as EXR defines it
        if (asFloat) spec.attribute("compression", "zip");
        auto out = OIIO::ImageOutput::create(formatPath);
        if (!out) {
            error = errorOf("");
            return false;
        }
        if (out->open(path, spec) && out->write_image(spec.format, pixels) && out->close()) return true;
        error = errorOf(out->geterror());
        return false;
    }

    std::unique_ptr<ImageFileReader> open(const std::string &path, std::string &error) const override {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            error = OIIO::geterror();
            return nullptr;
        }
        return std::make_unique<OiioReader>(std::move(in));
    }
};

} // namespace

} // namespace tetscan

extern "C" __attribute__((visibility("default"))) const tetscan::ImageCodec *tetscanImageCodec() {
    static const tetscan::OiioCodec codec;
    return &codec;
}

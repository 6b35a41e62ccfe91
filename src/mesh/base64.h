// Base64Decoder: streaming base64 decoding (RFC 4648 section 4) for VTK XML binary data.
//
// VTK encodes the header of a compressed array and its data as separate base64 runs, each with its own
// '=' padding, and some writers do the same for uncompressed arrays (vtkXMLWriter::WriteBinaryDataInternal).
// The decoder therefore accepts padding inside the stream (a padded quantum ends a run and the next
// quantum starts a new one), so the header and the data can be read back to back either way.
// White space between characters is skipped.
#pragma once

#include <cstddef>
#include <string_view>

namespace tetscan {

class Base64Decoder {
  public:
    // Decodes text[start, text.size()).
    Base64Decoder(std::string_view text, size_t start = 0) : text_(text), pos_(start) {}

    // Decodes up to `bytes` bytes into `out`; returns how many it wrote (fewer at the end of the text
    // or at an invalid character: then error() is true and errorOffset() says where).
    size_t decode(char *out, size_t bytes);

    bool error() const { return error_; }
    size_t errorOffset() const { return errorOffset_; }
    // Characters left, an upper bound of 3/4 of it on the bytes still decodable.
    size_t remainingChars() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }
    size_t position() const { return pos_; }

  private:
    // Decodes the next quantum into pending_; false at the end of the text or on an error.
    bool nextQuantum();

    std::string_view text_;
    size_t pos_ = 0;
    unsigned char pending_[3] = {0, 0, 0};
    size_t pendingBegin_ = 0, pendingEnd_ = 0;
    bool error_ = false;
    size_t errorOffset_ = 0;
};

} // namespace tetscan

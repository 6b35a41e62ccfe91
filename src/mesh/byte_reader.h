// ByteReader: bounds-checked reading of binary records (big- or little-endian) from a byte buffer.
// Every read checks the remaining size first, so a truncated file is an InputError with its offset.
#pragma once

#include "core/error.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace tetscan {

enum class Endian { Little, Big };

class ByteReader {
  public:
    ByteReader(std::string_view data, std::string file, size_t offset = 0)
        : data_(data), pos_(offset), file_(std::move(file)) {}

    // Throws unless `bytes` more bytes are available; `what` names the record for the message.
    void require(uint64_t bytes, const char *what) const {
        if (pos_ > data_.size() || bytes > data_.size() - pos_)
            fail("file is truncated: " + std::string(what) + " needs " + std::to_string(bytes) + " bytes, " +
                 std::to_string(pos_ <= data_.size() ? data_.size() - pos_ : 0) + " remain");
    }
    template <typename T> T read(Endian endian, const char *what) {
        require(sizeof(T), what);
        T v = peekAt<T>(pos_, endian);
        pos_ += sizeof(T);
        return v;
    }
    // Reads without bounds checks; call require() for the whole block first.
    template <typename T> T peekAt(size_t offset, Endian endian) const {
        unsigned char b[sizeof(T)];
        std::memcpy(b, data_.data() + offset, sizeof(T));
        if ((endian == Endian::Big) != hostIsBig())
            for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
        T v;
        std::memcpy(&v, b, sizeof(T));
        return v;
    }
    void skip(uint64_t bytes, const char *what) {
        require(bytes, what);
        pos_ += size_t(bytes);
    }

    [[noreturn]] void fail(const std::string &message) const { throw InputError(file_, byteWhere(pos_), message); }
    size_t offset() const { return pos_; }
    void seek(size_t offset) { pos_ = offset; }
    size_t remaining() const { return pos_ < data_.size() ? data_.size() - pos_ : 0; }
    std::string_view data() const { return data_; }
    const std::string &file() const { return file_; }

    static bool hostIsBig() {
        const uint16_t one = 1;
        unsigned char first;
        std::memcpy(&first, &one, 1);
        return first == 0;
    }

  private:
    std::string_view data_;
    size_t pos_ = 0;
    std::string file_;
};

} // namespace tetscan

#include "mesh/base64.h"

#include <array>
#include <cstring>

namespace tetscan {

namespace {

constexpr int kPad = 64, kSpace = 65, kInvalid = 66;

constexpr std::array<unsigned char, 256> makeTable() {
    std::array<unsigned char, 256> t{};
    for (auto &v : t) v = kInvalid;
    const char *alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(alphabet[i])] = static_cast<unsigned char>(i);
    t['='] = kPad;
    t[' '] = t['\t'] = t['\r'] = t['\n'] = kSpace;
    return t;
}
constexpr std::array<unsigned char, 256> kTable = makeTable();

} // namespace

bool Base64Decoder::nextQuantum() {
    unsigned char q[4];
    int n = 0, pads = 0;
    while (n < 4 && pos_ < text_.size()) {
        unsigned char c = kTable[static_cast<unsigned char>(text_[pos_])];
        if (c == kSpace) {
            ++pos_;
            continue;
        }
        if (c == kInvalid || (c != kPad && pads > 0) || (c == kPad && n < 2)) {
            error_ = true;
            errorOffset_ = pos_;
            return false;
        }
        if (c == kPad) ++pads;
        q[n++] = c == kPad ? 0 : c;
        ++pos_;
    }
    if (n < 2) return false; // the end of the text (a lone character carries no whole byte)
    for (int i = n; i < 4; ++i) q[i] = 0;
    const int bytes = (n < 4 ? n : 4 - pads) - 1; // 2 characters give 1 byte, 3 give 2, 4 give 3
    pending_[0] = static_cast<unsigned char>(q[0] << 2 | q[1] >> 4);
    pending_[1] = static_cast<unsigned char>(q[1] << 4 | q[2] >> 2);
    pending_[2] = static_cast<unsigned char>(q[2] << 6 | q[3]);
    pendingBegin_ = 0;
    pendingEnd_ = size_t(bytes);
    return true;
}

size_t Base64Decoder::decode(char *out, size_t bytes) {
    size_t written = 0;
    while (written < bytes) {
        if (pendingBegin_ < pendingEnd_) {
            out[written++] = char(pending_[pendingBegin_++]);
            continue;
        }
        // Fast path: whole quanta without white space or padding.
        while (bytes - written >= 3 && pos_ + 4 <= text_.size()) {
            unsigned a = kTable[static_cast<unsigned char>(text_[pos_])], b = kTable[static_cast<unsigned char>(text_[pos_ + 1])],
                     c = kTable[static_cast<unsigned char>(text_[pos_ + 2])], d = kTable[static_cast<unsigned char>(text_[pos_ + 3])];
            if ((a | b | c | d) >= 64) break;
            unsigned v = a << 18 | b << 12 | c << 6 | d;
            out[written] = char(v >> 16);
            out[written + 1] = char(v >> 8);
            out[written + 2] = char(v);
            written += 3;
            pos_ += 4;
        }
        if (written == bytes) break;
        if (!nextQuantum()) break;
    }
    return written;
}

} // namespace tetscan

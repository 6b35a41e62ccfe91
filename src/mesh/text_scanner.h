// TextScanner: fast whitespace-separated token reading for the ASCII mesh formats, without iostream's
// per-number overhead (std::from_chars). Tracks the line number for error messages, accepts CRLF line
// endings and skips a UTF-8 byte-order mark at the start.
#pragma once

#include "core/error.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace tetscan {

class TextScanner {
  public:
    TextScanner(std::string_view data, std::string file, size_t startOffset = 0)
        : data_(data), pos_(startOffset), file_(std::move(file)) {
        if (pos_ == 0 && data_.size() >= 3 && data_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
        for (size_t i = 0; i < pos_ && i < data_.size(); ++i) line_ += data_[i] == '\n';
    }

    // Scans data[startOffset, data.size()) when the caller already knows that startOffset is on
    // `startLine`: a part of a larger file (an XML element's text) without recounting the lines before it.
    TextScanner(std::string_view data, std::string file, size_t startOffset, long long startLine)
        : data_(data), pos_(startOffset), line_(startLine), file_(std::move(file)) {}

    // Skips spaces, tabs, CR and LF (and, if set, comments starting with `commentChar` up to the end of line).
    void skipSpace() {
        while (pos_ < data_.size()) {
            char c = data_[pos_];
            if (c == '\n') {
                ++line_;
                ++pos_;
            } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++pos_;
            } else if (commentChar_ && c == commentChar_) {
                while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
            } else {
                break;
            }
        }
    }
    bool atEnd() {
        skipSpace();
        return pos_ >= data_.size();
    }
    // The next token, or an empty view at the end of data.
    std::string_view token() {
        skipSpace();
        size_t start = pos_;
        while (pos_ < data_.size() && !isSpace(data_[pos_])) ++pos_;
        return data_.substr(start, pos_ - start);
    }
    std::string_view peekToken() {
        size_t savedPos = pos_;
        long long savedLine = line_;
        std::string_view t = token();
        pos_ = savedPos;
        line_ = savedLine;
        return t;
    }
    // The rest of the current line (without CR/LF), advancing past its end.
    std::string_view restOfLine() {
        size_t start = pos_;
        while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
        size_t end = pos_;
        if (end > start && data_[end - 1] == '\r') --end;
        if (pos_ < data_.size()) {
            ++pos_;
            ++line_;
        }
        return data_.substr(start, end - start);
    }

    // Line-oriented reading (formats with one record per line): skips spaces, tabs and CR (and a
    // comment) but not the line feed, and says whether another token follows on the current line.
    bool lineHasMore() {
        while (pos_ < data_.size()) {
            char c = data_[pos_];
            if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++pos_;
            } else if (commentChar_ && c == commentChar_) {
                while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
            } else {
                return c != '\n';
            }
        }
        return false;
    }
    // If the current line has no more tokens, moves past its end and returns true; else returns false
    // (the caller reports the extra token, with its own context, only then).
    bool finishLine() {
        if (lineHasMore()) return false;
        if (pos_ < data_.size()) {
            ++pos_;
            ++line_;
        }
        return true;
    }

    // `what` names the value for the message ("vertex count", "x of vertex 12").
    double readDouble(const char *what) {
        std::string_view t = token();
        if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
        double v = 0;
        const char *b = t.data(), *e = t.data() + t.size();
        if (*b == '+') ++b;
        auto r = std::from_chars(b, e, v);
        if (r.ec == std::errc::result_out_of_range) {
            // from_chars reports denormals/overflow as out of range; strtod gives the IEEE value (0 or inf).
            v = std::strtod(std::string(t).c_str(), nullptr);
        } else if (r.ec != std::errc() || r.ptr != e) {
            fail(std::string("expected a number for ") + what + ", got \"" + shorten(t) + "\"");
        }
        return v;
    }
    double readFiniteDouble(const char *what) {
        double v = readDouble(what);
        if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
        return v;
    }
    int64_t readInt(const char *what) {
        std::string_view t = token();
        if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
        int64_t v = 0;
        const char *b = t.data(), *e = t.data() + t.size();
        if (*b == '+') ++b;
        auto r = std::from_chars(b, e, v);
        if (r.ec == std::errc::result_out_of_range) fail(std::string(what) + " is out of range: " + shorten(t));
        if (r.ec != std::errc() || r.ptr != e)
            fail(std::string("expected an integer for ") + what + ", got \"" + shorten(t) + "\"");
        return v;
    }
    // A count in [0, max]: rejects negative and absurd values before anyone allocates for them.
    uint64_t readCount(const char *what, uint64_t max) {
        int64_t v = readInt(what);
        if (v < 0) fail(std::string(what) + " is negative: " + std::to_string(v));
        if (uint64_t(v) > max)
            fail(std::string(what) + " " + std::to_string(v) + " exceeds the limit " + std::to_string(max));
        return uint64_t(v);
    }

    [[noreturn]] void fail(const std::string &message) const { throw InputError(file_, lineWhere(line_), message); }

    void setCommentChar(char c) { commentChar_ = c; }
    long long line() const { return line_; }
    size_t offset() const { return pos_; }
    void seek(size_t offset) {
        for (size_t i = pos_; i < offset && i < data_.size(); ++i) line_ += data_[i] == '\n';
        pos_ = offset;
    }
    std::string_view data() const { return data_; }
    const std::string &file() const { return file_; }
    size_t remaining() const { return pos_ < data_.size() ? data_.size() - pos_ : 0; }

  private:
    static bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
    static std::string shorten(std::string_view t) {
        return t.size() > 40 ? std::string(t.substr(0, 40)) + "..." : std::string(t);
    }
    std::string_view data_;
    size_t pos_ = 0;
    long long line_ = 1;
    std::string file_;
    char commentChar_ = 0;
};

} // namespace tetscan

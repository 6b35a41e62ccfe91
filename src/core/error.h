// Error types. Readers and scene parsers throw InputError (exit code 1); argument problems throw
// UsageError (exit code 2). Both are caught in cli/ only. Messages follow pbrt's "file:where: what".
#pragma once

#include <stdexcept>
#include <string>

namespace tetscan {

// Exit codes of the tetscan executable (SPEC section 2).
constexpr int kExitSuccess = 0;
constexpr int kExitInvalidInput = 1;
constexpr int kExitUsage = 2;

class Error : public std::runtime_error {
  public:
    Error(int exitCode, const std::string &message) : std::runtime_error(message), exitCode_(exitCode) {}
    int exitCode() const { return exitCode_; }

  private:
    int exitCode_;
};

// Bad content in an input file: names the file and the position ("line 12", "byte 4096").
class InputError : public Error {
  public:
    InputError(const std::string &file, const std::string &where, const std::string &what)
        : Error(kExitInvalidInput, format(file, where, what)), file_(file), where_(where), what_(what) {}
    const std::string &file() const { return file_; }
    const std::string &where() const { return where_; }
    const std::string &detail() const { return what_; }

  private:
    static std::string format(const std::string &file, const std::string &where, const std::string &what) {
        std::string s = file;
        if (!where.empty()) s += ":" + where;
        return s + ": " + what;
    }
    std::string file_, where_, what_;
};

// Unusable command-line arguments (exit code 2).
class UsageError : public Error {
  public:
    explicit UsageError(const std::string &message) : Error(kExitUsage, message) {}
};

inline std::string lineWhere(long long line) { return "line " + std::to_string(line); }
inline std::string byteWhere(unsigned long long offset) { return "byte " + std::to_string(offset); }

} // namespace tetscan

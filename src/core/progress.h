// Progress reporting on stderr for long work: shown only when stderr is a terminal (SPEC section 2).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace tetscan {

class Progress {
  public:
    // `total` units of work labelled `label`; silent when stderr is not a terminal or `enabled` is false.
    Progress(std::string label, uint64_t total, bool enabled = true);
    ~Progress();
    // Thread-safe; redraws at most ten times a second.
    void advance(uint64_t units = 1);
    void finish();

  private:
    void draw(uint64_t done);
    std::string label_;
    uint64_t total_;
    bool active_;
    std::atomic<uint64_t> done_{0};
    std::atomic<int64_t> lastDrawMs_{0};
    std::chrono::steady_clock::time_point start_;
    bool finished_ = false;
};

} // namespace tetscan

#include "core/progress.h"

#include <cstdio>
#include <unistd.h>

namespace tetscan {

Progress::Progress(std::string label, uint64_t total, bool enabled)
    : label_(std::move(label)), total_(total), active_(enabled && isatty(STDERR_FILENO) && total > 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::advance(uint64_t units) {
    uint64_t done = done_.fetch_add(units) + units;
    if (!active_) return;
    int64_t nowMs =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start_).count();
    int64_t last = lastDrawMs_.load();
    if (nowMs - last >= 100 && lastDrawMs_.compare_exchange_strong(last, nowMs)) draw(done);
}

void Progress::draw(uint64_t done) {
    double pct = 100.0 * double(done) / double(total_);
    std::fprintf(stderr, "\r%s: %5.1f%%", label_.c_str(), pct > 100 ? 100.0 : pct);
    std::fflush(stderr);
}

void Progress::finish() {
    if (finished_) return;
    finished_ = true;
    if (active_) {
        draw(total_);
        std::fprintf(stderr, "\n");
    }
}

} // namespace tetscan

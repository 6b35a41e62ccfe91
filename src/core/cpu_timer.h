// Wall and thread-CPU clocks. With fewer cores than ranks, wall time measures the scheduler, so the
// per-rank render time is reported as thread CPU time as well (see docs/parallel.md).
#pragma once

#include <chrono>
#include <ctime>

namespace tetscan {

inline double wallSeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline double threadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

} // namespace tetscan

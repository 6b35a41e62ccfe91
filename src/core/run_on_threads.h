// runOnThreads: a fork-join of `threads` workers, the calling thread being the first, with the CPU time the
// others spent (stats count CPU time summed over a rank's threads). For the renderer's strips and set-up and
// the work estimate's bounds; short-lived threads, since a frame starts them a few times at most.
#pragma once

#include "core/cpu_timer.h"

#include <thread>
#include <vector>

namespace tetscan {

// Runs fn(w) for w = 0 .. threads - 1, w = 0 on the calling thread, and returns the CPU time of the others.
template <class F> double runOnThreads(int threads, F &&fn) {
    std::vector<double> cpu(size_t(threads), 0.0);
    auto worker = [&](int w) {
        const double c0 = threadCpuSeconds();
        fn(w);
        cpu[size_t(w)] = threadCpuSeconds() - c0;
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(worker, w);
    worker(0);
    for (std::thread &t : pool) t.join();
    double others = 0;
    for (int w = 1; w < threads; ++w) others += cpu[size_t(w)];
    return others;
}

} // namespace tetscan

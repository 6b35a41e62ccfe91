// bench_first_touch: what the first touch of fresh memory costs on this machine, as JSON on stdout: 4 KiB
// pages (malloc's large chunks, touched one page at a time) against memory advised for transparent huge
// pages (touched, and populated with MADV_POPULATE_WRITE where the kernel has it). The figures behind
// src/cli/large_allocations.cpp and core/huge_page_allocator.h (docs/performance.md, "Fresh pages").
//
// Usage: bench_first_touch [MB] [runs]   (default 256 MB, 3 runs of each)
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

constexpr size_t kPage = 4096, kHugePage = size_t(2) << 20;

// One fresh mapping of `bytes`, advised or not, touched or populated; the seconds it took.
double firstTouch(size_t bytes, bool huge, bool populate) {
    void *p = std::aligned_alloc(kHugePage, bytes);
    if (!p) return -1;
    volatile char *c = static_cast<char *>(p);
    const double t0 = seconds();
    if (huge) madvise(p, bytes, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
    if (populate) madvise(p, bytes, MADV_POPULATE_WRITE);
#else
    (void)populate;
#endif
    for (size_t o = 0; o < bytes; o += kPage) c[o] = 1;
    const double t = seconds() - t0;
    std::free(p);
    return t;
}

} // namespace

int main(int argc, char **argv) {
    const long mb = argc > 1 ? std::atol(argv[1]) : 256;
    const int runs = argc > 2 ? std::atoi(argv[2]) : 3;
    if (mb < 4 || runs < 1) {
        std::fprintf(stderr, "usage: bench_first_touch [MB >= 4] [runs >= 1]\n");
        return 2;
    }
    const size_t bytes = size_t(mb) << 20;
    struct Mode {
        const char *name;
        bool huge, populate;
    } modes[] = {{"4k_pages_touched", false, false}, {"huge_advised_touched", true, false}, {"huge_advised_populated", true, true}};
    std::printf("{\"megabytes\": %ld, \"runs\": %d", mb, runs);
    for (const Mode &m : modes) {
        std::vector<double> t;
        for (int r = 0; r < runs; ++r) t.push_back(firstTouch(bytes, m.huge, m.populate));
        std::sort(t.begin(), t.end());
        std::printf(", \"%s\": {\"best_s\": %.4f, \"median_s\": %.4f, \"best_gb_per_s\": %.2f, \"ms_per_mb_median\": %.3f}",
                    m.name, t.front(), t[t.size() / 2], double(bytes) / 1e9 / t.front(), t[t.size() / 2] * 1e3 / double(mb));
    }
    std::printf("}\n");
    return 0;
}

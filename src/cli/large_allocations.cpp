// The tetscan executable's replacement of the global operator new (a replaceable allocation function, C++17
// [new.delete]): allocations of 2 MiB and more are 2 MiB-aligned and advised for transparent huge pages.
//
// Why: on the virtual machines this renderer is developed and measured on, the first touch of fresh 4 KiB
// pages costs about 3.8 ms per MB (a fault and zeroing per page), of transparent huge pages 0.06 to 0.12 ms per
// MB (tools/bench_first_touch): reading, preparing and estimating a frame were mostly page faults of the mesh,
// the face table and the render triangles (docs/performance.md, "Fresh pages"). The kernel
// only gives huge pages to memory advised for them (the usual `madvise` mode of
// /sys/kernel/mm/transparent_hugepage/enabled), and malloc's large chunks are not. The advice is only a
// hint: where huge pages are unavailable or disabled the memory is ordinary, and nothing else changes.
//
// Only the executable links this file (the libraries and tests keep the default allocator). Every form of
// delete frees with free(), which accepts aligned_alloc's memory; the aligned (align_val_t) forms are left
// to the standard library, which pairs them the same way.
#include <cstdlib>
#include <malloc.h>
#include <new>
#include <sys/mman.h>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;

// Large blocks from the heap, and freed ones kept there for the next: glibc maps blocks above its threshold
// (at first 128 KiB, adapting upwards only after such a block is freed) as fresh memory and unmaps them on
// free, so each phase's arrays (the face table's working memory, the estimate's boxes, the renderer's pending
// faces and slots) came as new pages that the kernel zeroes on first touch: 13% of a Blunt Fin render phase's
// samples were that zeroing (perf). Up to 32 MiB (glibc's upper limit for the threshold on 64-bit) a block
// now comes from the heap, and up to kKeptFree of freed heap memory is kept for reuse; the mesh-sized arrays
// above 32 MiB are mapped as before. Only the executable sets this (the libraries and tests keep the defaults).
constexpr int kMmapThreshold = 32 << 20;
constexpr int kKeptFree = 512 << 20;
const bool kHeapTuned = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 && mallopt(M_TRIM_THRESHOLD, kKeptFree) == 1;

void *allocate(std::size_t bytes) noexcept {
    if (bytes >= kHugePage) {
        const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        if (rounded >= bytes) { // no overflow
            if (void *p = std::aligned_alloc(kHugePage, rounded)) {
                madvise(p, rounded, MADV_HUGEPAGE);
                return p;
            }
        }
    }
    return std::malloc(bytes == 0 ? 1 : bytes);
}

// The standard's loop: call the new-handler until the allocation succeeds or there is none.
void *allocateOrThrow(std::size_t bytes) {
    for (;;) {
        if (void *p = allocate(bytes)) return p;
        std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
}

void *allocateOrNull(std::size_t bytes) noexcept {
    try {
        return allocateOrThrow(bytes);
    } catch (...) {
        return nullptr;
    }
}

} // namespace

void *operator new(std::size_t bytes) { return allocateOrThrow(bytes); }
void *operator new[](std::size_t bytes) { return allocateOrThrow(bytes); }
void *operator new(std::size_t bytes, const std::nothrow_t &) noexcept { return allocateOrNull(bytes); }
void *operator new[](std::size_t bytes, const std::nothrow_t &) noexcept { return allocateOrNull(bytes); }
void operator delete(void *p) noexcept { std::free(p); }
void operator delete[](void *p) noexcept { std::free(p); }
void operator delete(void *p, std::size_t) noexcept { std::free(p); }
void operator delete[](void *p, std::size_t) noexcept { std::free(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { std::free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { std::free(p); }

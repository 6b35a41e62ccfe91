// HugePageAllocator: a std::allocator for large per-frame arrays (screen triangles, span pools) that asks
// the kernel for transparent huge pages. First-touch page faults of a 70 MB array cost ~0.2 s in a VM
// with 4 KiB pages; with 2 MiB pages there are 512 times fewer. Small allocations use plain new.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <sys/mman.h>
#include <vector>

namespace tetscan {

// Asks for transparent huge pages on [p, p + bytes) (page-aligned), then faults the range in with one call:
// where the kernel cannot give huge pages (fragmented memory), tens of thousands of separate first-touch
// faults cost ~0.2 s per 100 MB in a VM, one populate call a fraction of that. Both are advisory: kernels
// without them (MADV_POPULATE_WRITE is Linux 5.14) leave the pages to be faulted on first touch.
inline void adviseAndPopulate(void *p, size_t bytes) {
    madvise(p, bytes, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
    madvise(p, bytes, MADV_POPULATE_WRITE);
#endif
}

template <typename T> struct HugePageAllocator {
    using value_type = T;
    static constexpr size_t kHugePage = size_t(2) << 20;
    HugePageAllocator() = default;
    template <typename U> HugePageAllocator(const HugePageAllocator<U> &) {}

    T *allocate(size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes < kHugePage) return static_cast<T *>(::operator new(bytes));
        const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void *p = std::aligned_alloc(kHugePage, rounded);
        if (!p) throw std::bad_alloc();
        adviseAndPopulate(p, rounded);
        return static_cast<T *>(p);
    }
    void deallocate(T *p, size_t n) {
        if (n * sizeof(T) < kHugePage) ::operator delete(p);
        else std::free(p);
    }
    template <typename U> bool operator==(const HugePageAllocator<U> &) const { return true; }
    template <typename U> bool operator!=(const HugePageAllocator<U> &) const { return false; }
};

// The same request for a plain std::vector's storage, for arrays that cross interfaces as std::vector:
// call it after reserve() and before the elements are first written (the pages are not faulted in yet).
// Covers the whole pages inside the buffer; advisory, and a no-op for small buffers.
template <typename T> void adviseHugePages(const std::vector<T> &v) {
    constexpr uintptr_t kPage = 4096;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kPage - 1) & ~(kPage - 1);
    const uintptr_t end = (reinterpret_cast<uintptr_t>(v.data()) + v.capacity() * sizeof(T)) & ~(kPage - 1);
    if (end >= begin + HugePageAllocator<T>::kHugePage) adviseAndPopulate(reinterpret_cast<void *>(begin), end - begin);
}

} // namespace tetscan

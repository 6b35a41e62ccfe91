// The tetscan executable's operator new (src/cli/large_allocations.cpp, linked into this test): large
// allocations are 2 MiB-aligned and advised for transparent huge pages, small ones are plain; every form
// keeps the standard's contract (bad_alloc, nothrow, new-handler).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr uintptr_t kHugePage = uintptr_t(2) << 20;

// The flags ("VmFlags: rd wr mr ... hg") of the mapping of /proc/self/smaps that holds p.
std::string vmFlagsOf(const void *p) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    const uintptr_t at = reinterpret_cast<uintptr_t>(p);
    while (std::getline(smaps, line)) {
        unsigned long lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = at >= lo && at < hi;
            continue;
        }
        if (inside && line.rfind("VmFlags:", 0) == 0) return line;
    }
    return "";
}

bool advisedHuge(const void *p) { return (vmFlagsOf(p) + " ").find(" hg ") != std::string::npos; }

TEST(LargeAllocations, LargeArraysAreAlignedAndAdvisedForHugePages) {
    // A kernel without transparent huge pages refuses the advice (the allocation is still aligned and usable).
    const bool kernelHasThp = std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled").good();
    if (!kernelHasThp) std::printf("[ note ] this kernel has no transparent huge pages: only alignment is checked\n");
    for (size_t mb : {2, 3, 64}) {
        std::vector<char> v(mb << 20);
        EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % kHugePage, 0u) << mb << " MB";
        if (kernelHasThp) {
            EXPECT_TRUE(advisedHuge(v.data())) << mb << " MB: " << vmFlagsOf(v.data());
        }
        v.back() = 1; // usable to its end
    }
    char *array = new char[5u << 20];
    if (kernelHasThp) {
        EXPECT_TRUE(advisedHuge(array)) << vmFlagsOf(array);
    }
    delete[] array;
}

TEST(LargeAllocations, SmallAllocationsAreNotAdvised) {
    std::vector<char> small(64 << 10);
    EXPECT_FALSE(advisedHuge(small.data())) << vmFlagsOf(small.data());
}

TEST(LargeAllocations, ImpossibleSizesThrowOrReturnNull) {
    volatile size_t absurd = SIZE_MAX / 2, nearMax = SIZE_MAX - 16; // volatile: sizes known only at run time
    EXPECT_THROW((void)::operator new(absurd), std::bad_alloc);
    EXPECT_EQ(::operator new(absurd, std::nothrow), nullptr);
    EXPECT_EQ(::operator new[](nearMax, std::nothrow), nullptr); // rounding up to 2 MiB would overflow
}

int handlerCalls = 0;
void failingHandler() {
    ++handlerCalls;
    std::set_new_handler(nullptr); // the second attempt then throws
}

TEST(LargeAllocations, TheNewHandlerIsCalledBeforeThrowing) {
    handlerCalls = 0;
    std::set_new_handler(failingHandler);
    volatile size_t absurd = SIZE_MAX / 2;
    EXPECT_THROW((void)::operator new(absurd), std::bad_alloc);
    EXPECT_EQ(handlerCalls, 1);
}

} // namespace

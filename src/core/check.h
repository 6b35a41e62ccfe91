// Invariant checks. TETSCAN_CHECK stays on in release builds (cheap checks only);
// TETSCAN_DCHECK is for hot loops and compiles away unless NDEBUG is unset.
#pragma once

#include <cstdio>
#include <cstdlib>

#define TETSCAN_CHECK(cond)                                                                            \
    do {                                                                                               \
        if (!(cond)) {                                                                                 \
            std::fprintf(stderr, "%s:%d: internal check failed: %s\n", __FILE__, __LINE__, #cond);     \
            std::abort();                                                                              \
        }                                                                                              \
    } while (0)

#ifdef NDEBUG
#define TETSCAN_DCHECK(cond) ((void)0)
#else
#define TETSCAN_DCHECK(cond) TETSCAN_CHECK(cond)
#endif

/* Large host buffers (large_alloc.h). */
#define _DEFAULT_SOURCE /* madvise */
#include "core/large_alloc.h"

#include <stdint.h>
#include <stdlib.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#define CP_HUGE_PAGE ((size_t)2 << 20)
#define CP_LARGE_ALLOC_MIN ((size_t)32 << 20)

void *cp_large_alloc(size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= CP_LARGE_ALLOC_MIN && bytes <= SIZE_MAX - CP_HUGE_PAGE) {
        const size_t rounded = (bytes + CP_HUGE_PAGE - 1) / CP_HUGE_PAGE * CP_HUGE_PAGE;
        void *p = aligned_alloc(CP_HUGE_PAGE, rounded);
        /* Advice only: where the kernel has no huge pages the memory is as malloc's. */
        if (p)
            (void)madvise(p, rounded, MADV_HUGEPAGE);
        return p;
    }
#endif
    return malloc(bytes ? bytes : 1);
}

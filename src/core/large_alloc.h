/* Internal: host buffers of many megabytes that the library fills right after allocating
 * them (the host copy of resident points). */
#ifndef CAMPROJ_CORE_LARGE_ALLOC_H
#define CAMPROJ_CORE_LARGE_ALLOC_H

#include <stddef.h>

/* `bytes` of memory, freed with free(); NULL when out of memory. From 32 MiB up it is
 * aligned to 2 MiB and offered the kernel's transparent huge pages (madvise, on Linux),
 * which the first touch then faults in 512 times less often. */
void *cp_large_alloc(size_t bytes);

#endif

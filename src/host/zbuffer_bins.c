/* The host z-buffer's bins (zbuffer_bins.h). */
#include "host/zbuffer_bins.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/error.h"

/* Bins at most, so that the lists stay a small table for images of any height. */
#define CP_ZBIN_MAX_BINS ((size_t)1024)
/* A band's z-buffer bytes when the L2 cache's size is unknown. */
#define CP_ZBIN_DEFAULT_BAND ((size_t)256 << 10)
/* Records a flush gathers: enough that each band's lines are reused many times before it
 * leaves the cache, few enough that the lists stay a bounded fraction of the z-buffer. */
#define CP_ZBIN_MIN_WINDOW ((size_t)1 << 18)
#define CP_ZBIN_MAX_WINDOW ((size_t)1 << 22)
#define CP_ZBIN_FIRST_CAPACITY ((size_t)256)
/* Records ahead whose pixel a flush prefetches. */
#define CP_ZBIN_PREFETCH 16

/* The band's bytes: a quarter of the L2 cache, where the system says its size, so that
 * the records streaming through and the other thread of a core keep the rest (a quarter
 * and a half of a 1 MiB L2 measured alike at 10M points into 1080p, an eighth 10%
 * slower). */
static size_t band_bytes(void)
{
    long l2 = -1;
#ifdef _SC_LEVEL2_CACHE_SIZE
    l2 = sysconf(_SC_LEVEL2_CACHE_SIZE);
#endif
    if (l2 <= 0)
        return CP_ZBIN_DEFAULT_BAND;
    size_t quarter = (size_t)l2 / 4;
    if (quarter < ((size_t)64 << 10))
        quarter = (size_t)64 << 10;
    if (quarter > ((size_t)4 << 20))
        quarter = (size_t)4 << 20;
    return quarter;
}

camproj_status cp_zbuffer_bins_init(cp_zbuffer_bins *b, const cp_zbuffer *zb, size_t threads)
{
    memset(b, 0, sizeof *b);
    b->zb = zb;
    b->threads = threads ? threads : 1;
    b->compact = zb->keys == NULL && zb->radius == 0;
    const size_t bytes_per_pixel = (zb->keys ? 8u : 4u) + (zb->hits ? 4u : 0u);
    const size_t width = zb->width ? zb->width : 1, height = zb->height ? zb->height : 1;

    /* The tallest power-of-two band that fits the cache, then no more bins than the cap
     * and at least four a thread where the image allows (the bands are shared out
     * dynamically), and never more than 2^32 pixels a band (records hold 32-bit offsets). */
    const size_t budget = band_bytes();
    unsigned log2 = 0;
    while (log2 < 31 && ((size_t)2 << log2) * width * bytes_per_pixel <= budget)
        log2++;
    while (log2 > 0 && (height >> log2) < 4 * b->threads)
        log2--;
    while (log2 < 31 && (height >> log2) + 1 > CP_ZBIN_MAX_BINS)
        log2++;
    while (log2 > 0 && ((size_t)1 << log2) * width > UINT32_MAX)
        log2--;
    b->rows_log2 = log2;
    b->bins = ((height - 1) >> log2) + 1;

    /* About four records a cache line of the z-buffer. */
    size_t window = width * height * bytes_per_pixel / 16;
    if (window < CP_ZBIN_MIN_WINDOW)
        window = CP_ZBIN_MIN_WINDOW;
    if (window > CP_ZBIN_MAX_WINDOW)
        window = CP_ZBIN_MAX_WINDOW;
    b->window = window;

    /* 8 lists are 192 bytes, three cache lines. */
    b->lists_per_thread = (b->bins + 7) / 8 * 8;
    const size_t lists = b->threads * b->lists_per_thread;
    b->lists = aligned_alloc(64, lists * sizeof *b->lists);
    if (b->lists)
        memset(b->lists, 0, lists * sizeof *b->lists);
    b->out_of_memory = calloc(b->threads, sizeof *b->out_of_memory);
    if (!b->lists || !b->out_of_memory) {
        cp_zbuffer_bins_free(b);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot allocate %zu z-buffer bins",
                        b->threads * b->bins);
    }
    return CAMPROJ_OK;
}

void cp_zbuffer_bins_free(cp_zbuffer_bins *b)
{
    if (b->lists)
        for (size_t i = 0; i < b->threads * b->lists_per_thread; i++)
            free(b->lists[i].data);
    free(b->lists);
    free(b->out_of_memory);
    memset(b, 0, sizeof *b);
}

bool cp_zbin_list_grow(cp_zbuffer_bins *b, size_t thread, cp_zbin_list *list)
{
    const size_t record = b->compact ? sizeof(cp_zbin_point) : sizeof(cp_zbin_span);
    size_t capacity = list->capacity ? 2 * list->capacity : CP_ZBIN_FIRST_CAPACITY;
    unsigned char *grown = capacity <= SIZE_MAX / record ? realloc(list->data, capacity * record)
                                                         : NULL;
    if (!grown) {
        b->out_of_memory[thread] = true;
        return false;
    }
    list->data = grown;
    list->capacity = capacity;
    return true;
}

/* One band's records from every thread's list, into its rows. */
static void apply_band(const cp_zbuffer_bins *b, size_t bin)
{
    const cp_zbuffer *zb = b->zb;
    const size_t base = (bin << b->rows_log2) * zb->width;
    uint32_t *hits = zb->hits ? zb->hits + base : NULL;
    for (size_t t = 0; t < b->threads; t++) {
        const cp_zbin_list *l = b->lists + t * b->lists_per_thread + bin;
        if (b->compact) {
            const cp_zbin_point *p = (const cp_zbin_point *)(const void *)l->data;
            uint32_t *depths = zb->depths + base;
            for (size_t k = 0; k < l->count; k++) {
                /* A band's lines come from the last-level cache the first time a flush
                 * meets them: prefetching the pixel of a later record overlaps those
                 * misses. */
                if (k + CP_ZBIN_PREFETCH < l->count)
                    __builtin_prefetch(depths + p[k + CP_ZBIN_PREFETCH].at, 1);
                uint32_t at = p[k].at, bits = p[k].bits;
                if (bits < depths[at])
                    depths[at] = bits;
                if (hits)
                    hits[at]++;
            }
            continue;
        }
        const cp_zbin_span *s = (const cp_zbin_span *)(const void *)l->data;
        for (size_t k = 0; k < l->count; k++) {
            if (k + CP_ZBIN_PREFETCH < l->count) {
                const size_t later = s[k + CP_ZBIN_PREFETCH].at;
                if (zb->keys)
                    __builtin_prefetch(zb->keys + base + later, 1);
                else
                    __builtin_prefetch(zb->depths + base + later, 1);
            }
            const size_t at = s[k].at, end = at + s[k].span;
            const uint64_t key = s[k].key;
            if (zb->keys) {
                uint64_t *keys = zb->keys + base;
                for (size_t x = at; x < end; x++)
                    if (key < keys[x])
                        keys[x] = key;
            } else {
                uint32_t *depths = zb->depths + base, bits = cp_zbuffer_narrow(key);
                for (size_t x = at; x < end; x++)
                    if (bits < depths[x])
                        depths[x] = bits;
            }
            if (hits)
                for (size_t x = at; x < end; x++)
                    hits[x]++;
        }
    }
}

camproj_status cp_zbuffer_bins_flush(cp_zbuffer_bins *b, size_t threads)
{
    const int team = b->pending >= 8192 && threads > 1 ? (int)threads : 1;
    const long bins = (long)b->bins;
#pragma omp parallel for num_threads(team) schedule(dynamic, 1)
    for (long bin = 0; bin < bins; bin++)
        apply_band(b, (size_t)bin);

    bool dropped = false;
    for (size_t t = 0; t < b->threads; t++) {
        dropped |= b->out_of_memory[t];
        b->out_of_memory[t] = false;
        for (size_t i = 0; i < b->bins; i++) {
            cp_zbin_list *l = b->lists + t * b->lists_per_thread + i;
            /* A list this flush did not use gives its memory back: a cloud in scan order
             * moves across the bands, and the lists it left would otherwise keep their
             * peak size each. */
            if (l->count == 0 && l->capacity > 0) {
                free(l->data);
                l->data = NULL;
                l->capacity = 0;
            }
            l->count = 0;
        }
    }
    b->pending = 0;
    if (dropped)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "out of memory for the z-buffer's bins");
    return CAMPROJ_OK;
}

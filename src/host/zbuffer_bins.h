/* Internal: the host z-buffer's writer. Points do not write their pixels as they come:
 * each becomes a small record in the bin of its band of rows, a band small enough to stay
 * in a core's L2 cache. A flush then hands each band to one thread, which applies the
 * band's records with its pixels in cache. Writing each point's random pixel directly
 * costs a cache miss into a z-buffer of several MB a point; binned, a band's lines are
 * loaded once a flush (docs/architecture.md, "Depth images"). */
#ifndef CAMPROJ_HOST_ZBUFFER_BINS_H
#define CAMPROJ_HOST_ZBUFFER_BINS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/status.h"
#include "core/zbuffer.h"

/* A point of the narrow z-buffer (no index image) with radius 0: its pixel's offset in
 * its band and its depth order bits. */
typedef struct cp_zbin_point {
    uint32_t at, bits;
} cp_zbin_point;

/* Every other case: a key over `span` pixels of one row, from offset `at` in the band (a
 * footprint of radius r is 2 r + 1 of these, one a row). */
typedef struct cp_zbin_span {
    uint64_t key;
    uint32_t at, span;
} cp_zbin_span;

typedef struct cp_zbin_list {
    unsigned char *data;
    size_t count, capacity; /* records */
} cp_zbin_list;

typedef struct cp_zbuffer_bins {
    const cp_zbuffer *zb;
    unsigned rows_log2; /* a band is 1 << rows_log2 rows */
    size_t bins;
    size_t lists_per_thread; /* bins, rounded up so that no two threads' lists share a
                                cache line (each append writes its list's count) */
    bool compact;       /* records are cp_zbin_point, else cp_zbin_span */
    size_t threads;
    size_t window;      /* records gathered before a flush */
    size_t pending;     /* records gathered since the last flush */
    cp_zbin_list *lists; /* threads x lists_per_thread, thread-major, 64-byte aligned */
    bool *out_of_memory; /* one a thread */
} cp_zbuffer_bins;

/* Bins for `zb` (which must outlive them), filled by up to `threads` threads at once. */
camproj_status cp_zbuffer_bins_init(cp_zbuffer_bins *b, const cp_zbuffer *zb, size_t threads);
void cp_zbuffer_bins_free(cp_zbuffer_bins *b);

/* A list's growth, out of line: false when memory ran out (then the thread's flag is set
 * and the record is dropped; cp_zbuffer_bins_flush reports it). */
bool cp_zbin_list_grow(cp_zbuffer_bins *b, size_t thread, cp_zbin_list *list);

/* A thread's appends of compact records (depth only, one pixel a point), with the bins'
 * geometry copied out: a caller's loop keeps it in registers, where the fields of `bins`
 * would be reloaded after every store through a list's data. */
typedef struct cp_zbin_compact {
    cp_zbuffer_bins *bins;
    size_t thread;
    cp_zbin_list *lists; /* the thread's */
    unsigned rows_log2;
    size_t row_mask, width;
} cp_zbin_compact;

static inline cp_zbin_compact cp_zbin_compact_of(cp_zbuffer_bins *b, size_t thread)
{
    const cp_zbin_compact c = {b,           thread, b->lists + thread * b->lists_per_thread,
                               b->rows_log2, ((size_t)1 << b->rows_log2) - 1, b->zb->width};
    return c;
}

/* Pixel (x, y) takes `bits` (cp_zbuffer_narrow's); false when the list could not grow (the
 * record is dropped, and the flush reports it). */
static inline __attribute__((always_inline)) bool
cp_zbin_compact_add(const cp_zbin_compact *c, size_t x, size_t y, uint32_t bits)
{
    cp_zbin_list *l = c->lists + (y >> c->rows_log2);
    if (l->count == l->capacity && !cp_zbin_list_grow(c->bins, c->thread, l))
        return false;
    cp_zbin_point *p = (cp_zbin_point *)(void *)l->data + l->count++;
    p->at = (uint32_t)((y & c->row_mask) * c->width + x);
    p->bits = bits;
    return true;
}

/* Thread `thread` adds a point that writes `key` over the clipped footprint [x0, x1) x
 * [y0, y1) (non-empty); returns the records it added. */
static inline size_t cp_zbuffer_bins_add(cp_zbuffer_bins *b, size_t thread, int64_t x0,
                                         int64_t x1, int64_t y0, int64_t y1, uint64_t key)
{
    const size_t width = b->zb->width, mask = ((size_t)1 << b->rows_log2) - 1;
    cp_zbin_list *lists = b->lists + thread * b->lists_per_thread;
    if (b->compact) {
        const cp_zbin_compact c = cp_zbin_compact_of(b, thread);
        return cp_zbin_compact_add(&c, (size_t)x0, (size_t)y0, cp_zbuffer_narrow(key)) ? 1 : 0;
    }
    for (int64_t y = y0; y < y1; y++) {
        cp_zbin_list *l = lists + ((size_t)y >> b->rows_log2);
        if (l->count == l->capacity && !cp_zbin_list_grow(b, thread, l))
            return (size_t)(y - y0);
        cp_zbin_span *s = (cp_zbin_span *)(void *)l->data + l->count++;
        s->key = key;
        s->at = (uint32_t)(((size_t)y & mask) * width + (size_t)x0);
        s->span = (uint32_t)(x1 - x0);
    }
    return (size_t)(y1 - y0);
}

/* Records a point adds at most: the rows of its footprint. */
static inline size_t cp_zbuffer_bins_per_point(const cp_zbuffer_bins *b)
{
    return (size_t)(2 * b->zb->radius + 1);
}

/* Applies every record gathered to the z-buffer, bands in parallel on `threads` threads,
 * and empties the bins; OUT_OF_MEMORY when a record was dropped since the last flush. */
camproj_status cp_zbuffer_bins_flush(cp_zbuffer_bins *b, size_t threads);

#endif

/* Internal: the context object. */
#ifndef CAMPROJ_API_CONTEXT_INTERNAL_H
#define CAMPROJ_API_CONTEXT_INTERNAL_H

#include <stdatomic.h>
#include <stddef.h>

#include "backend.h"
#include "camproj/context.h"

struct camproj_context {
    /* Objects that refer to the context (resident points, undistorters) and are not yet
     * destroyed: camproj_context_destroy() refuses to free the context under them. */
    atomic_size_t dependents;
    camproj_context_options params;
    camproj_backend backend; /* the one in use, never AUTO */
    const cp_backend_ops *ops;
    void *backend_data;
    /* The host team of every backend (never 0): the CPU backend's loops, and on Vulkan the
     * work that stays on the host (z-buffer resolve, colours, visibility, Jacobians). */
    unsigned num_threads;
    camproj_device_type device_type;
    char device_name[256];
};

/* The OpenMP team a host loop over `n` items runs with: the context's host threads once
 * n reaches `parallel_min` (below it waking a team costs more than it saves), else 1.
 * Never 0, which OpenMP's num_threads() does not allow. */
static inline int cp_host_team(const camproj_context *ctx, size_t n, size_t parallel_min)
{
    return n >= parallel_min && ctx->num_threads > 1 ? (int)ctx->num_threads : 1;
}

/* Counts an object that refers to `ctx` from its creation to its destruction. */
void cp_context_retain(camproj_context *ctx);
void cp_context_release(camproj_context *ctx);

/* Records the device time of this thread's last bulk call (camproj_last_kernel_time_ns). */
void cp_set_last_kernel_time(uint64_t ns);

/* Sends a formatted message to the context's log callback, if its level passes. */
void cp_log(const camproj_context *ctx, camproj_log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Logs this thread's last error message, prefixed with the entry point's name, as an
 * error on `ctx` (if any), and returns `status`. */
camproj_status cp_report(const camproj_context *ctx, const char *function, camproj_status status);

#endif

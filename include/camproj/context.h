/**
 * @file camproj/context.h
 * @brief The context: which backend runs bulk operations, with how many threads, and where
 *        messages go.
 *
 * Bulk operations (points.h) take a context. The context chooses a backend:
 * - ::CAMPROJ_BACKEND_CPU: the double-precision reference path, multi-threaded with OpenMP.
 *   Results do not depend on the thread count (every point is computed independently).
 * - ::CAMPROJ_BACKEND_VULKAN: GPU compute shaders. In builds without the Vulkan backend,
 *   asking for it fails with ::CAMPROJ_ERROR_UNSUPPORTED.
 * - ::CAMPROJ_BACKEND_AUTO: the best available backend (the CPU in this build).
 *
 * Ownership: camproj_context_create() allocates; camproj_context_destroy() frees
 * (destroying NULL is a no-op). The context keeps the log callback and its user pointer,
 * which must stay valid for the context's lifetime.
 *
 * Thread-safety: a context is immutable after creation, and may be used by several threads
 * at once. The log callback may then be called from several threads at once.
 */
#ifndef CAMPROJ_CONTEXT_H
#define CAMPROJ_CONTEXT_H

#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum camproj_backend {
    CAMPROJ_BACKEND_AUTO = 0,
    CAMPROJ_BACKEND_CPU = 1,
    CAMPROJ_BACKEND_VULKAN = 2,
} camproj_backend;

typedef enum camproj_log_level {
    CAMPROJ_LOG_NONE = 0,
    CAMPROJ_LOG_ERROR = 1,
    CAMPROJ_LOG_WARN = 2,
    CAMPROJ_LOG_INFO = 3,
    CAMPROJ_LOG_DEBUG = 4,
} camproj_log_level;

/** Receives one message (a NUL-terminated line without a trailing newline). */
typedef void (*camproj_log_callback)(void *user_data, camproj_log_level level, const char *message);

typedef struct camproj_context_params {
    camproj_backend backend;
    /** Threads of the CPU backend; 0 means one per processor. At most 1024. */
    unsigned num_threads;
    /** Optional; NULL for no logging. Error messages are also available from
     *  camproj_last_error_message() regardless. */
    camproj_log_callback log_callback;
    void *log_user_data;
    /** Messages above this level are not sent. Default: ::CAMPROJ_LOG_WARN. */
    camproj_log_level log_level;
} camproj_context_params;

typedef struct camproj_context camproj_context;

/** Default parameters: AUTO backend, one thread per processor, no log callback. */
CAMPROJ_API camproj_context_params camproj_context_params_default(void);

/**
 * Creates a context. `params` may be NULL for the defaults. On failure `*out` is set to
 * NULL and the status says why (INVALID_ARGUMENT for bad parameters, UNSUPPORTED for a
 * backend not compiled in, OUT_OF_MEMORY).
 */
CAMPROJ_API camproj_status camproj_context_create(const camproj_context_params *params,
                                                  camproj_context **out);

/** Destroys a context; NULL is a no-op. No call may be using it concurrently. */
CAMPROJ_API void camproj_context_destroy(camproj_context *ctx);

/** The backend the context actually uses (never AUTO). */
CAMPROJ_API camproj_backend camproj_context_backend(const camproj_context *ctx);

/** A readable name of the device doing the work ("cpu (2 threads)", a GPU's name...).
 *  Owned by the context. */
CAMPROJ_API const char *camproj_context_device_name(const camproj_context *ctx);

/** Threads the CPU backend uses. */
CAMPROJ_API unsigned camproj_context_num_threads(const camproj_context *ctx);

/** "auto", "cpu", "vulkan"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_backend_name(camproj_backend backend);

#ifdef __cplusplus
}
#endif

#endif

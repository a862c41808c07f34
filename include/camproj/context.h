/**
 * @file camproj/context.h
 * @brief The context: which backend runs bulk operations, with how many threads, and where
 *        messages go.
 *
 * Bulk operations (points.h) take a context. The context chooses a backend:
 * - ::CAMPROJ_BACKEND_CPU: the double-precision reference path, multi-threaded with OpenMP.
 *   Results do not depend on the thread count (every point is computed independently).
 * - ::CAMPROJ_BACKEND_VULKAN: Vulkan compute shaders, in single precision (see
 *   docs/architecture.md, "Precision of the Vulkan backend"). A camera whose parameters float32
 *   cannot compute with (scales outside [1e-18, 1e18], other parameters above 1e18) is refused
 *   by every call with ::CAMPROJ_ERROR_UNSUPPORTED naming the parameter; the CPU backend takes
 *   any finite camera. The context creates its own instance
 * and device, or adopts the caller's (camproj/vulkan.h). In builds without the Vulkan backend it
 * fails with
 *   ::CAMPROJ_ERROR_UNSUPPORTED; without a loader, driver or usable device with
 *   ::CAMPROJ_ERROR_NO_DEVICE.
 * - ::CAMPROJ_BACKEND_AUTO: Vulkan when the chosen device is a real GPU (discrete,
 *   integrated or virtual); the CPU backend when the only Vulkan devices are CPU
 *   implementations such as lavapipe, or when Vulkan is not available at all.
 *
 * The Vulkan loader is opened at run time (libvulkan.so.1, or the file the environment
 * variable CAMPROJ_VULKAN_LOADER names), so camproj runs without one. Once opened it stays
 * loaded until the process ends.
 *
 * Pipeline cache (Vulkan): the compiled kernels are kept in a file per device and driver, in
 * the folder CAMPROJ_PIPELINE_CACHE names ("0" or "off": no file), else
 * $XDG_CACHE_HOME/camproj, else ~/.cache/camproj; a context reads it when it is made and
 * writes it when it made new kernels. A missing, corrupt or foreign file only costs the
 * compilation. A cache passed with an imported device (camproj_vulkan_import) is used
 * instead and never written. (lavapipe keeps nothing in a pipeline cache, so there the file
 * saves no time; see docs/decisions/0013-lavapipe-kernel-costs.md.)
 *
 * Device choice (Vulkan): the most capable device is taken (discrete GPU, then integrated,
 * then virtual, then CPU), unless `vulkan_device` or the environment variable
 * CAMPROJ_VULKAN_DEVICE names one: a decimal index in the loader's enumeration order, or
 * a case-insensitive part of the device name. The environment variable wins.
 *
 * Ownership: camproj_context_create() allocates; camproj_context_destroy() frees
 * (destroying NULL is a no-op). The context keeps the log callback and its user pointer,
 * which must stay valid for the context's lifetime. `vulkan_device` and `vulkan_import`
 * are read during camproj_context_create() only.
 *
 * Thread-safety: a context is immutable after creation, and may be used by several threads
 * at once: the Vulkan backend serialises its queue submissions internally and gives each
 * concurrent call its own command buffers and staging memory. The log callback may be
 * called from several threads at once (also from driver threads, for validation messages,
 * and from the Vulkan context's kernel warm-up thread, see vulkan_compile_on_create).
 */
#ifndef CAMPROJ_CONTEXT_H
#define CAMPROJ_CONTEXT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum camproj_backend {
    CAMPROJ_BACKEND_AUTO = 0,
    CAMPROJ_BACKEND_CPU = 1,
    CAMPROJ_BACKEND_VULKAN = 2,
} camproj_backend;

/** Severity of a message, most severe first. DEFAULT is only a setting
 *  (camproj_context_options::log_level): it stands for WARN, so that a zero-initialised
 *  params struct is the default one. */
typedef enum camproj_log_level {
    CAMPROJ_LOG_DEFAULT = 0,
    CAMPROJ_LOG_NONE = 1,
    CAMPROJ_LOG_ERROR = 2,
    CAMPROJ_LOG_WARN = 3,
    CAMPROJ_LOG_INFO = 4,
    CAMPROJ_LOG_DEBUG = 5,
} camproj_log_level;

/** Receives one message (a NUL-terminated line without a trailing newline). */
typedef void (*camproj_log_callback)(void *user_data, camproj_log_level level, const char *message);

struct camproj_vulkan_import;

typedef struct camproj_context_options {
    camproj_backend backend;
    /** Threads of the host work: every loop of the CPU backend, and on Vulkan what stays
     *  on the host (the z-buffer resolve, colours, visibility, Jacobians); 0 means one per
     *  processor. At most 1024. */
    unsigned num_threads;
    /** Optional; NULL for no logging. Error messages are also available from
     *  camproj_last_error_message() regardless. */
    camproj_log_callback log_callback;
    void *log_user_data;
    /** Messages less severe than this are not sent. ::CAMPROJ_LOG_DEFAULT (0) means
     *  ::CAMPROJ_LOG_WARN; ::CAMPROJ_LOG_NONE sends nothing. */
    camproj_log_level log_level;
    /** Vulkan device to use: NULL to choose automatically, a decimal index, or part of
     *  the device name (see above). Ignored when importing a device. */
    const char *vulkan_device;
    /** True: enable VK_LAYER_KHRONOS_validation (if installed) and route its messages
     *  to the log callback. The environment variable CAMPROJ_VULKAN_VALIDATION=1 does the
     *  same. Ignored when importing an instance. */
    bool vulkan_validation;
    /** False (the default): camproj_context_create() returns once the device is ready and
     *  the common kernels compile on a thread of the context's own, so that a context is
     *  made in tens of milliseconds; a call that needs a kernel before it is ready compiles
     *  that one itself, and a driver that cannot build a kernel makes the calls that need it
     *  fail. True: creation compiles them first (on lavapipe, 200 ms more) and fails if
     *  the driver cannot build them. Either way compiled kernels go to the pipeline cache
     *  (camproj/vulkan.h). */
    bool vulkan_compile_on_create;
    /** Optional: adopt the caller's Vulkan objects instead of creating them (see
     *  camproj/vulkan.h). Read during camproj_context_create() only. */
    const struct camproj_vulkan_import *vulkan_import;
} camproj_context_options;

typedef struct camproj_context camproj_context;

/** Default parameters: AUTO backend, one thread per processor, no log callback, warnings
 *  and errors logged. The same as a zero-initialised struct (every options and params
 *  struct of camproj follows that rule, docs/architecture.md "API rules"). */
CAMPROJ_API camproj_context_options camproj_context_options_default(void);

/**
 * Creates a context. `params` may be NULL for the defaults. On failure `*out` is set to
 * NULL and the status says why (INVALID_ARGUMENT for bad parameters, UNSUPPORTED for a
 * backend not compiled in, OUT_OF_MEMORY).
 */
CAMPROJ_API camproj_status camproj_context_create(const camproj_context_options *params,
                                                  camproj_context **out);

/** Destroys a context; NULL is a no-op. No call may be using it concurrently, and every
 *  object made on it (resident points, undistorters) must have been destroyed first:
 *  destroying a context under a live one prints which rule was broken to stderr (and to
 *  the log callback) and calls abort(), instead of leaving that object to use freed
 *  memory later. */
CAMPROJ_API void camproj_context_destroy(camproj_context *ctx);

/** The backend the context actually uses: CPU or VULKAN, never AUTO for a context.
 *  NULL gives ::CAMPROJ_BACKEND_AUTO, the one value that names no backend. */
CAMPROJ_API camproj_backend camproj_context_backend(const camproj_context *ctx);

/** A readable name of the device doing the work ("cpu (2 threads)", a GPU's name...).
 *  Owned by the context. "" for NULL. */
CAMPROJ_API const char *camproj_context_device_name(const camproj_context *ctx);

/** Threads the context's host work uses (camproj_context_options.num_threads, or one per
 *  processor), on every backend; 0 for NULL. */
CAMPROJ_API unsigned camproj_context_num_threads(const camproj_context *ctx);

typedef enum camproj_device_type {
    CAMPROJ_DEVICE_HOST = 0, /**< the CPU backend */
    CAMPROJ_DEVICE_DISCRETE_GPU = 1,
    CAMPROJ_DEVICE_INTEGRATED_GPU = 2,
    CAMPROJ_DEVICE_VIRTUAL_GPU = 3,
    CAMPROJ_DEVICE_VULKAN_CPU = 4, /**< a CPU implementation of Vulkan (lavapipe) */
    CAMPROJ_DEVICE_OTHER = 5,
} camproj_device_type;

/** "host", "discrete_gpu", "integrated_gpu", "virtual_gpu", "vulkan_cpu", "other";
 *  "unknown" for another value. Never NULL; static storage. */
CAMPROJ_API const char *camproj_device_type_name(camproj_device_type type);
/** The type a name of camproj_device_type_name() names; false (and *out untouched) for
 *  any other string or NULL. */
CAMPROJ_API bool camproj_device_type_parse(const char *name, camproj_device_type *out);

/** What a context runs on. Strings are owned by the context. */
typedef struct camproj_context_info {
    camproj_backend backend; /**< never AUTO */
    camproj_device_type device_type;
    const char *device_name;
    unsigned num_threads; /**< host threads, on every backend (see the params) */
    /** CPU backend: the instruction set its vectorised loops run with, "baseline" (SSE2 on
     *  x86-64), "sse4.2" (x86-64-v2), "avx2" (x86-64-v3) or "avx512" (x86-64-v4): the widest
     *  this CPU has, unless the environment variable CAMPROJ_CPU_SIMD ("baseline", "sse4.2"
     *  or "avx2") asks for a lower one (read on every call). NULL for Vulkan. A static
     *  string. */
    const char *cpu_simd;
    /* Vulkan only (zero for the CPU backend): */
    uint32_t vulkan_api_version; /**< the device's VK_MAKE_API_VERSION */
    uint32_t vendor_id;
    uint32_t device_id;
    uint32_t subgroup_size;
    uint64_t max_storage_buffer_range; /**< bytes; larger arrays are streamed in chunks */
    bool host_memory_import;            /**< VK_EXT_external_memory_host is used */
    /** Depth images in one pass with 64-bit atomics (shaderBufferInt64Atomics, enabled
     *  when the device has it; never for an adopted device), else two 32-bit passes. */
    int depth_atomics_64;
    bool validation_enabled;            /**< the validation layer is active */
    bool imported;                      /**< the device was adopted from the caller */
    uint64_t validation_errors;        /**< validation error messages received so far */
} camproj_context_info;

/** A Vulkan device as camproj_list_devices() found it. */
typedef struct camproj_device_desc {
    char name[256];
    camproj_device_type type;
    uint32_t vulkan_api_version; /**< VK_MAKE_API_VERSION */
    uint32_t vendor_id;
    uint32_t device_id;
    bool usable;               /**< camproj can run on it */
    char unusable_reason[96]; /**< why not, when `usable` is 0 */
    uint32_t subgroup_size;
    uint32_t max_workgroup_invocations;
    uint32_t max_workgroup_count_x;
    uint32_t max_image_dimension_2d;
    uint64_t max_storage_buffer_range; /**< bytes */
    uint64_t max_memory_allocation;    /**< bytes (maxMemoryAllocationSize) */
    uint64_t device_local_bytes;       /**< the largest device-local heap, bytes */
} camproj_device_desc;

/**
 * Lists the Vulkan devices the loader reports, in its order (the index is what
 * camproj_context_options::vulkan_device takes), without creating a context. Fills up to
 * `capacity` entries of `out` (may be NULL when `capacity` is 0) and sets `*count` to the
 * number of devices. NO_DEVICE when there is no Vulkan loader or driver, UNSUPPORTED in a
 * build without the Vulkan backend. Thread-safety: safe.
 */
CAMPROJ_API camproj_status camproj_list_devices(camproj_device_desc *out, size_t capacity,
                                                size_t *count);

/** Fills `info`. INVALID_ARGUMENT if either pointer is NULL. */
CAMPROJ_API camproj_status camproj_context_get_info(const camproj_context *ctx,
                                                    camproj_context_info *info);

/** "auto", "cpu", "vulkan"; "unknown" otherwise. Never NULL. */
CAMPROJ_API const char *camproj_backend_name(camproj_backend backend);
/** The backend "auto", "cpu" or "vulkan" names; false (and *out untouched) otherwise. */
CAMPROJ_API bool camproj_backend_parse(const char *name, camproj_backend *out);

#ifdef __cplusplus
}
#endif

#endif

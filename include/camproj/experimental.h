/**
 * @file camproj/experimental.h
 * @brief Benchmark hooks outside the stable API: they may change or go in any release,
 *        minor ones included.
 *
 * Not included by camproj/camproj.h. Define CAMPROJ_EXPERIMENTAL before including this
 * header to say that you accept that (the tools' benchmarks do).
 *
 * Thread-safety: safe; the values are kept per thread.
 */
#ifndef CAMPROJ_EXPERIMENTAL_H
#define CAMPROJ_EXPERIMENTAL_H

#ifndef CAMPROJ_EXPERIMENTAL
#error "camproj/experimental.h is not stable API: define CAMPROJ_EXPERIMENTAL to use it"
#endif

#include <stdint.h>

#include "camproj/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Device time spent in compute kernels by this thread's last successful bulk call on a
 * Vulkan context, in nanoseconds, from GPU timestamps (0 if the call ran on the CPU or
 * the queue has no timestamps). Transfers done by the host are not included; for
 * benchmarks ("kernel-only" throughput).
 */
CAMPROJ_API uint64_t camproj_last_kernel_time_ns(void);

#ifdef __cplusplus
}
#endif

#endif

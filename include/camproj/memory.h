/**
 * @file camproj/memory.h
 * @brief Memory that camproj allocates and hands to the caller.
 *
 * Ownership: a buffer a camproj function returns through a `char **` or `void **` output
 * (camproj_calibration_write_memory(), camproj_rig_write_memory()) belongs to the caller,
 * who frees it with camproj_free(), never with the C library's free(): the library may use
 * another allocator or C runtime than the caller (a DLL on Windows).
 * Thread-safety: safe.
 */
#ifndef CAMPROJ_MEMORY_H
#define CAMPROJ_MEMORY_H

#include "camproj/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Frees a buffer camproj returned; NULL is a no-op. */
CAMPROJ_API void camproj_free(void *data);

#ifdef __cplusplus
}
#endif

#endif

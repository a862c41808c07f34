/* Internal: recording why a call failed. */
#ifndef CAMPROJ_CORE_ERROR_H
#define CAMPROJ_CORE_ERROR_H

#include <stdarg.h>
#include <stddef.h>

#include "camproj/status.h"

/* Records `fmt` as this thread's last error message and returns `status`, so that
 * validation code can write `return cp_error(CAMPROJ_ERROR_..., "...", ...);`. */
camproj_status cp_error(camproj_status status, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* As cp_error() with a va_list, for helpers that prefix the message (file and line). */
camproj_status cp_verror(camproj_status status, const char *fmt, va_list args)
    __attribute__((format(printf, 2, 0)));

/* The thread's message belongs to the most recent public call that failed (status.h).
 * Code that recovers from an internal failure (a fallback) must not leave that failure's
 * text behind: it saves the message before the attempt and restores it after recovering. */
typedef struct cp_error_saved {
    char text[512];
} cp_error_saved;
void cp_error_save(cp_error_saved *saved);
void cp_error_restore(const cp_error_saved *saved);

#define CP_TRY(expr)                                                                               \
    do {                                                                                           \
        camproj_status cp_try_status_ = (expr);                                                    \
        if (cp_try_status_ != CAMPROJ_OK)                                                          \
            return cp_try_status_;                                                                 \
    } while (0)

#define CP_CHECK_NOT_NULL(ptr, name)                                                               \
    do {                                                                                           \
        if ((ptr) == NULL)                                                                         \
            return cp_error(CAMPROJ_ERROR_INVALID_ARGUMENT, "%s is NULL", name);                   \
    } while (0)

#endif

#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Per thread, so that concurrent calls never read each other's messages. */
static _Thread_local char last_message[512];

camproj_status cp_error(camproj_status status, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    vsnprintf(last_message, sizeof last_message, fmt, args);
    va_end(args);
    return status;
}

camproj_status cp_verror(camproj_status status, const char *fmt, va_list args)
{
    vsnprintf(last_message, sizeof last_message, fmt, args);
    return status;
}

_Static_assert(sizeof(((cp_error_saved *)0)->text) == sizeof last_message,
               "a saved message holds the whole message");

void cp_error_save(cp_error_saved *saved)
{
    memcpy(saved->text, last_message, sizeof last_message);
}

void cp_error_restore(const cp_error_saved *saved)
{
    memcpy(last_message, saved->text, sizeof last_message);
}

const char *camproj_last_error_message(void)
{
    return last_message;
}

#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>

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

void cp_error_clear(void)
{
    last_message[0] = '\0';
}

const char *camproj_last_error_message(void)
{
    return last_message;
}

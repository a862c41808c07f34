/* Internal: what every file reader and writer of src/io shares: whole files read with a
 * size bound, and numbers in the "C" locale of the calling thread only. */
#ifndef CAMPROJ_IO_FILE_H
#define CAMPROJ_IO_FILE_H

#include <locale.h>
#include <stddef.h>

#include "camproj/status.h"

/* The whole file into a malloc'd buffer (the caller frees it); IO or OUT_OF_MEMORY
 * errors name `path`. A file beyond `limit` bytes stops being read at limit + 1 bytes, so
 * that the caller can refuse it by its size without reading it to the end. */
camproj_status cp_read_file(const char *path, size_t limit, char **data, size_t *size);

/* `size` bytes to `path`, replacing it; IO errors name it. */
camproj_status cp_write_file(const char *path, const char *data, size_t size);

/* Numbers are read and written in the "C" locale of this thread only: a host application
 * that set a locale with a decimal comma keeps it, and other threads are not disturbed. */
typedef struct cp_c_locale {
    locale_t c, previous;
} cp_c_locale;

/* 0 when the locale cannot be made (out of memory). */
int cp_c_locale_enter(cp_c_locale *l);
void cp_c_locale_leave(cp_c_locale *l);

#endif

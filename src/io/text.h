/* Internal: a growing text buffer for the calibration writers, and the number format
 * that reads back to the same double. */
#ifndef CAMPROJ_IO_TEXT_H
#define CAMPROJ_IO_TEXT_H

#include <stddef.h>

#include "camproj/status.h"

typedef struct cp_text {
    char *data;
    size_t size, cap;
    int failed; /* an allocation failed: every later append is a no-op */
} cp_text;

void cp_text_printf(cp_text *text, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The fewest significant digits that strtod() reads back to `value` exactly, with a
 * decimal point or exponent so that YAML and JSON readers see a real, not an integer. */
void cp_text_number(cp_text *text, double value);
/* `value` as a double-quoted string, escaped for both YAML and JSON. */
void cp_text_quoted(cp_text *text, const char *value);
/* Hands the NUL-terminated buffer to the caller, or frees it and reports OUT_OF_MEMORY. */
camproj_status cp_text_finish(cp_text *text, char **data, size_t *size);
void cp_text_discard(cp_text *text);

/* One document's writer: `object` (a calibration, a rig) in `format` into `text`. */
typedef camproj_status (*cp_text_writer)(const void *object, int format, cp_text *text);

/* Runs `writer` in this thread's C locale and hands its NUL-terminated text to the caller
 * (*data, *size; nothing on failure). */
camproj_status cp_text_render(cp_text_writer writer, const void *object, int format,
                              char **data, size_t *size);

/* cp_text_render, then the text into the file at `path` (replacing it). */
camproj_status cp_text_render_file(cp_text_writer writer, const void *object, int format,
                                   const char *path);

#endif

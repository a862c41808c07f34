/* Internal: the blank-separated columns of COLMAP's text files (cameras.txt, images.txt):
 * the next column of a line, and its value as a finite double or a bounded unsigned
 * integer. Numbers are parsed in the calling thread's locale: callers enter the C locale
 * (io/file.h) first. */
#ifndef CAMPROJ_IO_COLUMNS_H
#define CAMPROJ_IO_COLUMNS_H

#include <stddef.h>
#include <stdint.h>

/* A space, a tab or a carriage return (a Windows line end). */
int cp_is_blank(char c);

/* The next line of [*pos, end), moving *pos past it: *start is its first byte that is no
 * blank, *eol its end (its '\n', or `end`). 0 when no line is left. */
int cp_next_line(const char **pos, const char *end, const char **start, const char **eol);

/* Whether the line [start, eol) of cp_next_line() is empty or a '#' comment. */
int cp_is_comment(const char *start, const char *eol);

/* The next column of [*pos, end) into `out` (`cap` bytes with its NUL), moving *pos past
 * it: 1 if there is one that fits; 0 at the line's end, or when the column has `cap`
 * bytes or more (then *too_long is set). */
int cp_next_column(const char **pos, const char *end, char *out, size_t cap, int *too_long);

/* The whole of `column` as a finite double / an unsigned integer up to `max`: 1, or 0
 * with *out untouched. */
int cp_parse_finite(const char *column, double *out);
int cp_parse_uint32(const char *column, uint32_t max, uint32_t *out);

#endif

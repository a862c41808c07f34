/* The columns of COLMAP's text files (io/columns.h). */
#include "io/columns.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int cp_is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

int cp_next_line(const char **pos, const char *end, const char **start, const char **eol)
{
    const char *p = *pos;
    if (p >= end)
        return 0;
    const char *e = memchr(p, '\n', (size_t)(end - p));
    if (!e)
        e = end;
    while (p < e && cp_is_blank(*p))
        p++;
    *start = p;
    *eol = e;
    *pos = e < end ? e + 1 : end;
    return 1;
}

int cp_is_comment(const char *start, const char *eol)
{
    return start == eol || *start == '#';
}

int cp_next_column(const char **pos, const char *end, char *out, size_t cap, int *too_long)
{
    const char *p = *pos;
    while (p < end && cp_is_blank(*p))
        p++;
    const char *start = p;
    while (p < end && !cp_is_blank(*p))
        p++;
    *pos = p;
    size_t length = (size_t)(p - start);
    *too_long = length >= cap;
    if (length == 0 || *too_long)
        return 0;
    memcpy(out, start, length);
    out[length] = '\0';
    return 1;
}

int cp_parse_finite(const char *column, double *out)
{
    char *end = NULL;
    errno = 0;
    double value = strtod(column, &end);
    if (end == column || *end != '\0' || errno == ERANGE || !isfinite(value))
        return 0;
    *out = value;
    return 1;
}

int cp_parse_uint32(const char *column, uint32_t max, uint32_t *out)
{
    char *end = NULL;
    errno = 0;
    unsigned long long value = strtoull(column, &end, 10);
    if (end == column || *end != '\0' || errno == ERANGE || column[0] == '-' || value > max)
        return 0;
    *out = (uint32_t)value;
    return 1;
}

/* Text output of the calibration writers (see text.h). */
#define _POSIX_C_SOURCE 200809L /* locale_t (io/file.h) */
#include "io/text.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"
#include "io/file.h"

static int reserve(cp_text *text, size_t extra)
{
    if (text->failed)
        return 0;
    if (text->size + extra + 1 <= text->cap)
        return 1;
    size_t cap = text->cap ? text->cap : 1024;
    while (cap < text->size + extra + 1)
        cap *= 2;
    char *data = realloc(text->data, cap);
    if (!data) {
        text->failed = 1;
        return 0;
    }
    text->data = data;
    text->cap = cap;
    return 1;
}

void cp_text_printf(cp_text *text, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    int n = vsnprintf(NULL, 0, fmt, args);
    va_end(args);
    if (n < 0 || !reserve(text, (size_t)n))
        return;
    va_start(args, fmt);
    vsnprintf(text->data + text->size, (size_t)n + 1, fmt, args);
    va_end(args);
    text->size += (size_t)n;
}

void cp_text_number(cp_text *text, double value)
{
    char digits[40];
    if (fabs(value) < 1e15 && value == (double)(long long)value) { /* integral: "500.0" */
        cp_text_printf(text, "%.1f", value);
        return;
    }
    for (int precision = 1; precision <= 17; precision++) {
        snprintf(digits, sizeof digits, "%.*g", precision, value);
        if (strtod(digits, NULL) == value)
            break;
    }
    if (!strpbrk(digits, ".eEn")) /* "inf"/"nan" cannot occur: writers validate first */
        strcat(digits, ".0");
    cp_text_printf(text, "%s", digits);
}

void cp_text_quoted(cp_text *text, const char *value)
{
    cp_text_printf(text, "\"");
    for (const unsigned char *c = (const unsigned char *)value; *c; c++) {
        if (*c == '"' || *c == '\\')
            cp_text_printf(text, "\\%c", *c);
        else if (*c < 0x20 || *c == 0x7f)
            cp_text_printf(text, "\\u%04x", *c);
        /* YAML reads U+0085 (and every C1 control is non-printable to it) and U+2028,
         * U+2029 as line breaks inside quotes, folding them to a space: escaped, they read
         * back as themselves in YAML and in JSON. */
        else if (c[0] == 0xc2 && c[1] >= 0x80 && c[1] <= 0x9f)
            cp_text_printf(text, "\\u%04x", c[1]), c++;
        else if (c[0] == 0xe2 && c[1] == 0x80 && (c[2] == 0xa8 || c[2] == 0xa9))
            cp_text_printf(text, "\\u%04x", 0x2000 + (c[2] - 0x80)), c += 2;
        else
            cp_text_printf(text, "%c", *c);
    }
    cp_text_printf(text, "\"");
}

camproj_status cp_text_finish(cp_text *text, char **data, size_t *size)
{
    if (!reserve(text, 0)) {
        cp_text_discard(text);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "out of memory writing a calibration");
    }
    text->data[text->size] = '\0';
    *data = text->data;
    *size = text->size;
    text->data = NULL;
    text->size = text->cap = 0;
    return CAMPROJ_OK;
}

void cp_text_discard(cp_text *text)
{
    free(text->data);
    text->data = NULL;
    text->size = text->cap = 0;
}

camproj_status cp_text_render(cp_text_writer writer, const void *object, int format,
                              char **data, size_t *size)
{
    cp_c_locale locale;
    if (!cp_c_locale_enter(&locale))
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "cannot create the C locale");
    cp_text text = {0};
    camproj_status status = writer(object, format, &text);
    cp_c_locale_leave(&locale);
    if (status != CAMPROJ_OK) {
        cp_text_discard(&text);
        return status;
    }
    return cp_text_finish(&text, data, size);
}

camproj_status cp_text_render_file(cp_text_writer writer, const void *object, int format,
                                   const char *path)
{
    char *data = NULL;
    size_t size = 0;
    CP_TRY(cp_text_render(writer, object, format, &data, &size));
    camproj_status status = cp_write_file(path, data, size);
    free(data);
    return status;
}

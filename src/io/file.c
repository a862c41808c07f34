#define _POSIX_C_SOURCE 200809L /* newlocale / uselocale */
#include "io/file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/error.h"

camproj_status cp_read_file(const char *path, size_t limit, char **out, size_t *out_size)
{
    *out = NULL;
    *out_size = 0;
    FILE *file = fopen(path, "rb");
    if (!file)
        return cp_error(CAMPROJ_ERROR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, size = 0;
    char *data = malloc(cap);
    camproj_status status = CAMPROJ_OK;
    while (data) {
        size_t got = fread(data + size, 1, cap - size, file);
        size += got;
        if (got == 0 || size > limit)
            break;
        if (size == cap) {
            char *bigger = realloc(data, 2 * cap);
            if (!bigger) {
                free(data);
                data = NULL;
                break;
            }
            data = bigger;
            cap *= 2;
        }
    }
    if (!data)
        status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory reading the file", path);
    else if (ferror(file))
        status = cp_error(CAMPROJ_ERROR_IO, "%s: read error: %s", path, strerror(errno));
    fclose(file);
    if (status != CAMPROJ_OK) {
        free(data);
        return status;
    }
    *out = data;
    *out_size = size;
    return CAMPROJ_OK;
}

camproj_status cp_write_file(const char *path, const char *data, size_t size)
{
    FILE *file = fopen(path, "wb");
    if (!file)
        return cp_error(CAMPROJ_ERROR_IO, "%s: cannot create: %s", path, strerror(errno));
    int ok = fwrite(data, 1, size, file) == size;
    ok = fclose(file) == 0 && ok;
    if (!ok)
        return cp_error(CAMPROJ_ERROR_IO, "%s: write error: %s", path, strerror(errno));
    return CAMPROJ_OK;
}

int cp_c_locale_enter(cp_c_locale *l)
{
    l->c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    if (l->c == (locale_t)0)
        return 0;
    l->previous = uselocale(l->c);
    return 1;
}

void cp_c_locale_leave(cp_c_locale *l)
{
    uselocale(l->previous);
    freelocale(l->c);
}

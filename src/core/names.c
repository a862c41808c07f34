/* The names of the enumerations (names.h): one name and one parse function each,
 * generated from their lists. */
#include "core/names.h"

#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "camproj/camera.h"
#include "camproj/color_accumulator.h"
#include "camproj/context.h"
#include "camproj/depth.h"
#include "camproj/maps.h"
#include "camproj/remap.h"
#include "camproj/undistorter.h"

#define CP_NAME_CASE(value, name)                                                                  \
    case value: return name;
#define CP_PARSE_ROW(value, name) {name, (int)(value)},

#define CP_NAME_FUNCTIONS(list, type, prefix)                                                      \
    const char *camproj_##prefix##_name(type value)                                                \
    {                                                                                              \
        switch (value) { list(CP_NAME_CASE) }                                                      \
        return "unknown";                                                                          \
    }                                                                                              \
    bool camproj_##prefix##_parse(const char *name, type *out)                                     \
    {                                                                                              \
        static const struct {                                                                      \
            const char *name;                                                                      \
            int value;                                                                             \
        } rows[] = {list(CP_PARSE_ROW)};                                                           \
        if (!name || !out)                                                                         \
            return false;                                                                          \
        for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)                                  \
            if (strcmp(rows[i].name, name) == 0) {                                                 \
                *out = (type)rows[i].value;                                                        \
                return true;                                                                       \
            }                                                                                      \
        return false;                                                                              \
    }

CP_NAMED_ENUMS(CP_NAME_FUNCTIONS)

/* The calibration file formats (formats.h): names, parses, and the lenses each holds. */
#include "io/formats.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "core/error.h"

#define CP_PASTE_(a, b) a##b
#define CP_PASTE(a, b) CP_PASTE_(a, b)

/* A list's name function, and the format a file name's extension says (yml and yaml are
 * one), for camproj_calibration_format and camproj_rig_format alike. */
#define CP_FORMAT_NAME_CASE(id, bit, what, name, extension)                                        \
    case CP_PASTE(PREFIX, id): return name;
#define CP_FORMAT_FUNCTIONS(LIST, type, prefix, PREFIX_)                                           \
    const char *camproj_##prefix##_name(type format)                                               \
    {                                                                                              \
        switch (format) {                                                                          \
        case PREFIX_##AUTO: return "auto";                                                         \
            LIST(CP_FORMAT_NAME_CASE)                                                              \
        }                                                                                          \
        return "unknown";                                                                          \
    }                                                                                              \
    static type prefix##_of_extension(const char *ext)                                             \
    {                                                                                              \
        LIST(CP_FORMAT_EXTENSION_IF)                                                               \
        return PREFIX_##AUTO;                                                                      \
    }
#define CP_FORMAT_EXTENSION_IF(id, bit, what, name, extension)                                     \
    if (same_extension(ext, extension))                                                            \
        return CP_PASTE(PREFIX, id);

/* yml and yaml are one extension. */
static bool same_extension(const char *ext, const char *wanted)
{
    if (!wanted)
        return false;
    const bool yaml = strcmp(ext, "yml") == 0 || strcmp(ext, "yaml") == 0;
    const bool wanted_yaml = strcmp(wanted, "yml") == 0 || strcmp(wanted, "yaml") == 0;
    return yaml ? wanted_yaml : strcmp(ext, wanted) == 0;
}

#define PREFIX CAMPROJ_CALIBRATION_
CP_FORMAT_FUNCTIONS(CP_CALIBRATION_FORMATS, camproj_calibration_format, calibration_format,
                    CAMPROJ_CALIBRATION_)
#undef PREFIX
#define PREFIX CAMPROJ_RIG_
CP_FORMAT_FUNCTIONS(CP_RIG_FORMATS, camproj_rig_format, rig_format, CAMPROJ_RIG_)
#undef PREFIX

/* The extension of `path` (after the last dot of its last component), or "". */
static const char *extension_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(slash ? slash : path, '.');
    return dot ? dot + 1 : "";
}

camproj_calibration_format camproj_calibration_format_from_path(const char *path)
{
    return path ? calibration_format_of_extension(extension_of(path)) : CAMPROJ_CALIBRATION_AUTO;
}

camproj_rig_format cp_rig_format_from_path(const char *path)
{
    return path ? rig_format_of_extension(extension_of(path)) : CAMPROJ_RIG_AUTO;
}

bool camproj_calibration_format_parse(const char *name, camproj_calibration_format *out)
{
    static const struct {
        const char *name;
        camproj_calibration_format format;
    } names[] = {
        {"auto", CAMPROJ_CALIBRATION_AUTO},
#define CP_FORMAT_PARSE_ROW(id, bit, what, name, extension) {name, CAMPROJ_CALIBRATION_##id},
        CP_CALIBRATION_FORMATS(CP_FORMAT_PARSE_ROW)
#undef CP_FORMAT_PARSE_ROW
        /* Shorter spellings, kept for the tool's users. */
        {"yaml", CAMPROJ_CALIBRATION_OPENCV_YAML},
        {"yml", CAMPROJ_CALIBRATION_OPENCV_YAML},
        {"opencv", CAMPROJ_CALIBRATION_OPENCV_YAML},
        {"json", CAMPROJ_CALIBRATION_OPENCV_JSON},
        {"txt", CAMPROJ_CALIBRATION_COLMAP_TEXT},
    };
    if (!name || !out)
        return false;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(names[i].name, name) == 0) {
            *out = names[i].format;
            return true;
        }
    return false;
}

bool camproj_rig_format_parse(const char *name, camproj_rig_format *out)
{
    if (!name || !out)
        return false;
    if (strcmp(name, "auto") == 0) {
        *out = CAMPROJ_RIG_AUTO;
        return true;
    }
#define CP_RIG_PARSE(id, bit, what, text, extension)                                               \
    if (strcmp(name, text) == 0) {                                                                 \
        *out = CAMPROJ_RIG_##id;                                                                   \
        return true;                                                                               \
    }
    CP_RIG_FORMATS(CP_RIG_PARSE)
#undef CP_RIG_PARSE
    return false;
}

/* The display name of a format bit. */
static const char *format_what(unsigned format)
{
#define CP_FORMAT_WHAT(id, bit, what, name, extension)                                             \
    if (format == (bit))                                                                           \
        return what;
    CP_CALIBRATION_FORMATS(CP_FORMAT_WHAT)
    CP_RIG_FORMATS(CP_FORMAT_WHAT)
#undef CP_FORMAT_WHAT
    return "the format";
}

camproj_status cp_format_check_lens(unsigned format, const char *what,
                                    camproj_distortion_model model)
{
    unsigned holds = 0;
    switch (model) {
#define CP_LENS_FORMATS_CASE(id, name, count, kind, formats)                                       \
    case CAMPROJ_DISTORTION_##id: holds = (formats); break;
        CP_LENS_MODELS(CP_LENS_FORMATS_CASE)
#undef CP_LENS_FORMATS_CASE
    }
    if (holds & format)
        return CAMPROJ_OK;
    char list[256] = "";
    size_t used = 0;
#define CP_LENS_LIST(id, name, count, kind, formats)                                               \
    if (((formats)&format) && used < sizeof list)                                                  \
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", used ? ", " : "", name);
    CP_LENS_MODELS(CP_LENS_LIST)
#undef CP_LENS_LIST
    return cp_error(CAMPROJ_ERROR_UNSUPPORTED, "%s%s%s has no camera for the lens %s (it holds %s)",
                    what ? what : "", what ? ": " : "", format_what(format),
                    camproj_distortion_model_name(model), list);
}

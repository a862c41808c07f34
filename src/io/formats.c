/* The calibration file formats (formats.h): names, parses, and the lenses each holds. */
#include "io/formats.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "core/error.h"

const char *camproj_calibration_format_name(camproj_calibration_format format)
{
    switch (format) {
    case CAMPROJ_CALIBRATION_AUTO: return "auto";
#define CP_FORMAT_NAME_CASE(id, bit, what, name, extension)                                        \
    case CAMPROJ_CALIBRATION_##id: return name;
        CP_CALIBRATION_FORMATS(CP_FORMAT_NAME_CASE)
#undef CP_FORMAT_NAME_CASE
    }
    return "unknown";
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

const char *camproj_rig_format_name(camproj_rig_format format)
{
    switch (format) {
    case CAMPROJ_RIG_AUTO: return "auto";
#define CP_RIG_NAME_CASE(id, bit, what, name, extension)                                           \
    case CAMPROJ_RIG_##id: return name;
        CP_RIG_FORMATS(CP_RIG_NAME_CASE)
#undef CP_RIG_NAME_CASE
    }
    return "unknown";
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

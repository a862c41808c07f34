/* The environment variables of the library (settings.h). */
#include "core/settings.h"

#include <stdlib.h>
#include <string.h>

typedef enum { USER, TEST } setting_kind;

static const struct {
    const char *variable;
    setting_kind kind;
} settings[CP_SETTING_COUNT] = {
#define CP_SETTING_ROW(id, variable, kind, values) [CP_SETTING_##id] = {variable, kind},
    CP_SETTINGS(CP_SETTING_ROW)
#undef CP_SETTING_ROW
};

static const char *read_variable(cp_setting_id id)
{
    const char *v = getenv(settings[id].variable);
    return v && *v ? v : NULL;
}

const char *cp_setting(cp_setting_id id)
{
    if ((unsigned)id >= CP_SETTING_COUNT || settings[id].kind != USER)
        return NULL;
    return read_variable(id);
}

bool cp_setting_on(cp_setting_id id)
{
    const char *v = cp_setting(id);
    return v && strcmp(v, "0") != 0;
}

#ifdef CAMPROJ_TEST_HOOKS
const char *cp_test_hook(cp_setting_id id)
{
    if ((unsigned)id >= CP_SETTING_COUNT || settings[id].kind != TEST)
        return NULL;
    return read_variable(id);
}
#endif

#include "camproj/version.h"

#define CP_STR2(x) #x
#define CP_STR(x)  CP_STR2(x)

unsigned camproj_version(void)
{
    return CAMPROJ_VERSION_NUMBER;
}

const char *camproj_version_string(void)
{
    return CP_STR(CAMPROJ_VERSION_MAJOR) "." CP_STR(CAMPROJ_VERSION_MINOR) "." CP_STR(
        CAMPROJ_VERSION_PATCH);
}

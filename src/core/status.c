#include "camproj/status.h"

const char *camproj_status_string(camproj_status status)
{
    switch (status) {
    case CAMPROJ_OK: return "success";
    case CAMPROJ_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case CAMPROJ_ERROR_SIZE_OVERFLOW: return "size overflow";
    case CAMPROJ_ERROR_BUFFER_OVERLAP: return "overlapping buffers";
    case CAMPROJ_ERROR_SINGULAR: return "singular matrix";
    case CAMPROJ_ERROR_AT_INFINITY: return "point at infinity";
    case CAMPROJ_ERROR_UNSUPPORTED: return "unsupported";
    case CAMPROJ_ERROR_OUT_OF_MEMORY: return "out of memory";
    case CAMPROJ_ERROR_DEVICE_OUT_OF_MEMORY: return "out of device memory";
    case CAMPROJ_ERROR_DEVICE: return "device error";
    case CAMPROJ_ERROR_DEVICE_LOST: return "device lost";
    case CAMPROJ_ERROR_NO_DEVICE: return "no usable device";
    case CAMPROJ_ERROR_IO: return "file input/output error";
    case CAMPROJ_ERROR_PARSE: return "malformed file";
    }
    return "unknown status";
}

const char *camproj_point_status_name(camproj_point_status status)
{
    switch (status) {
#define CP_STATUS_NAME_CASE(NAME, name, value)                                                     \
    case CAMPROJ_POINT_##NAME: return #name;
        CAMPROJ_POINT_STATUS_LIST(CP_STATUS_NAME_CASE)
#undef CP_STATUS_NAME_CASE
    }
    return "unknown";
}

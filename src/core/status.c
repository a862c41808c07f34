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
    case CAMPROJ_POINT_OK: return "ok";
    case CAMPROJ_POINT_BEHIND_CAMERA: return "behind";
    case CAMPROJ_POINT_NONFINITE: return "nonfinite";
    case CAMPROJ_POINT_OUT_OF_DOMAIN: return "out_of_domain";
    case CAMPROJ_POINT_NOT_CONVERGED: return "not_converged";
    case CAMPROJ_POINT_OUTSIDE_IMAGE: return "out_of_image";
    }
    return "unknown";
}

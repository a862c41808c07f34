// What every camproj kernel declares alike: the workgroup width and the camera kind as
// specialization constants, the push constants (of type CP_PUSH_CONSTANTS, which the
// including file defines: cp_dispatch or cp_remap_dispatch, camproj_gpu.h), the Params
// block and the call's camera. Include after camproj_model.h and camproj_gpu.h.

layout(local_size_x_id = CP_SPEC_LOCAL_SIZE_X) in;
layout(constant_id = CP_SPEC_MODEL) const uint CP_CAMERA_MODEL = 0u;
layout(constant_id = CP_SPEC_LENS) const uint CP_CAMERA_LENS = 0u;
layout(constant_id = CP_SPEC_CAMERA_FLAGS) const uint CP_CAMERA_FLAGS = 0u;

layout(push_constant) uniform Dispatch { CP_PUSH_CONSTANTS pc; };

layout(std430, set = 0, binding = CP_BINDING_PARAMS) readonly buffer Params {
    cp_camera camera;
    cp_rectify rectify;
} params;

// The call's camera, with its kind from the pipeline's constants (the host guarantees they
// equal the buffer's fields), so that the compiler removes the other models' branches.
cp_camera cp_load_camera()
{
    cp_camera c = params.camera;
    c.model = CP_CAMERA_MODEL;
    c.lens = CP_CAMERA_LENS;
    c.flags = CP_CAMERA_FLAGS;
    return c;
}

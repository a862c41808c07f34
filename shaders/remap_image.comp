// Remap with the source tile in a sampled image, read with texelFetch (the alternative the
// docs/architecture.md's "Remap on Vulkan" compares): the default for 4-channel pixels, and for all
// with CAMPROJ_VULKAN_REMAP=image.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require

#define CP_REMAP_FROM_IMAGE 1
#include "remap_body.glsl"

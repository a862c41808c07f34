// Remap with the source tile in a storage buffer: the default for 1 and 3 channels, and for
// all with CAMPROJ_VULKAN_REMAP=buffer (docs/architecture.md "Remap on Vulkan").
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_8bit_storage : require

#include "remap_body.glsl"

// Device memory bandwidth of a Vulkan device, measured (Vulkan has no query for it): the
// median time of a device-local to device-local vkCmdCopyBuffer, by GPU timestamps; each
// byte copied is read once and written once.
#pragma once

#include <camproj/vulkan.h>

// GB/s (1e9 bytes per second, read + write), or a negative value if it cannot be measured.
double measure_copy_bandwidth(const camproj_vulkan_handles &h, size_t bytes);

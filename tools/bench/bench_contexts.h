// Context creation times (bench_contexts.cpp), measured before and printed after the
// projection benchmark's header.
#pragma once

#include <camproj/camproj.h>

#include "harness.h"

// Milliseconds; -1 where not measured.
struct ContextTimes {
    double create_cpu = -1, create_vk = -1, create_cold = -1, first_result = -1,
           create_compiled = -1;
};

// Times creation with `params` (a CPU context's) and, with want_vulkan, the Vulkan backend's;
// *gpu is the Vulkan context the benchmarks then use, or nullptr (with a note) where none
// can be made. A first projection uses `cam`.
ContextTimes time_context_creation(const camproj_context_options &params,
                                   const camproj_camera &cam, bool want_vulkan,
                                   const Report &report, camproj_context **gpu);

// The figures: a note line, and result lines where the Vulkan timings exist.
void report_context_creation(const ContextTimes &t, bool have_gpu, const Report &report);

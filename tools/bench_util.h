// Helpers shared by the benchmark programs: medians of timed runs, and failing loudly.
#pragma once

#include <camproj/camproj.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

// Median wall time of `repeats` runs of `fn`, after one warm-up run that pages in buffers
// and wakes thread pools.
inline double median_ms(int repeats, const std::function<void()> &fn)
{
    std::vector<double> ms;
    fn();
    for (int i = 0; i < repeats; i++) {
        auto t0 = std::chrono::steady_clock::now();
        fn();
        auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

// A benchmark that measured a failed call would report nonsense: stop with the reason.
inline void check(camproj_status s, const char *what)
{
    if (s != CAMPROJ_OK) {
        std::fprintf(stderr, "%s: %s (%s)\n", what, camproj_status_string(s),
                     camproj_last_error_message());
        std::exit(1);
    }
}

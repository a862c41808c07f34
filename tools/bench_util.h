// Helpers shared by the benchmark programs: medians of timed runs, and failing loudly.
#pragma once

#include <camproj/camproj.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <string>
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

// A result line's comment: printf of up to four numbers.
inline std::string fmt(const char *f, double a, double b = 0, double c = 0, double d = 0)
{
    char text[160];
    std::snprintf(text, sizeof text, f, a, b, c, d);
    return text;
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

// Where a benchmark's figures go. As a table on standard output, or with `json` one JSON
// object per line (case, implementation, threads, median_ms, throughput, unit, comment)
// on standard output and every other line of the table on standard error, so that the
// output can be piped into a tool as it is.
struct Report {
    bool json = false;
    unsigned threads = 1;

    void note(const char *fmt, ...) const __attribute__((format(printf, 2, 3)))
    {
        va_list args;
        va_start(args, fmt);
        std::vfprintf(json ? stderr : stdout, fmt, args);
        va_end(args);
    }

    // One timed implementation of a case: `throughput` items per second in `unit`.
    void result(const std::string &bench_case, const std::string &impl, double ms,
                double throughput, const char *unit, const std::string &comment = "") const
    {
        if (!json) {
            std::printf("  %-46s %9.2f ms %9.1f %-7s %s\n", impl.c_str(), ms, throughput, unit,
                        comment.c_str());
            return;
        }
        std::printf("{\"case\": \"%s\", \"implementation\": \"%s\", \"threads\": %u, "
                    "\"median_ms\": %.6g, \"throughput\": %.6g, \"unit\": \"%s\", "
                    "\"comment\": \"%s\"}\n",
                    bench_case.c_str(), impl.c_str(), threads, ms, throughput, unit,
                    comment.c_str());
        std::fflush(stdout);
    }
};

// The benchmarks' CPU context of `threads` threads and, with `want_vulkan`, a Vulkan one
// (nullptr, with a note, where none can be made; `gpu` may be NULL when not wanted). Sets
// LP_NUM_THREADS (unless the user did) so that lavapipe's compute threads match: it is read
// when the device is made. The caller destroys both.
inline void bench_contexts(unsigned threads, bool want_vulkan, const Report &report,
                           camproj_context **cpu, camproj_context **gpu)
{
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);
    camproj_context_options params = camproj_context_options_default();
    params.backend = CAMPROJ_BACKEND_CPU;
    params.num_threads = threads;
    check(camproj_context_create(&params, cpu), "cpu context");
    if (!gpu)
        return;
    *gpu = nullptr;
    if (want_vulkan) {
        params.backend = CAMPROJ_BACKEND_VULKAN;
        if (camproj_context_create(&params, gpu) != CAMPROJ_OK)
            report.note("no Vulkan context: %s\n", camproj_last_error_message());
    }
}

// The benchmarks `camproj bench` runs; each parses its own options (argv[0] is its name)
// and returns an exit status.
int bench_projection(int argc, char **argv, Report &report);
// Every lens model's projection and maps, Mei's against cv::omnidir (bench_wide_angle.cpp).
int bench_models(int argc, char **argv, Report &report);
// Clouds against images (bench_clouds.cpp), run by bench_projection.
void bench_color_sampling(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
                          const void *points, size_t n, bool use_float, int repeats,
                          const Report &report);
void bench_depth_to_cloud(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
                          int repeats, const Report &report);
void bench_rig(camproj_context *cpu, camproj_context *gpu, const camproj_camera &cam,
               const void *points, size_t n, bool use_float, int repeats, const Report &report);
int bench_undistortion(int argc, char **argv, Report &report);

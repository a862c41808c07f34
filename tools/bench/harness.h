// The harness every benchmark of `camproj bench` shares: its options, medians of timed
// runs, failing loudly, the report (a table or JSON lines) and the contexts it times.
#pragma once

#include <camproj/camproj.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <string>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

// The options of one benchmark. Every benchmark takes --threads T (default: all
// processors), --repeats R (timed runs per figure, default 7) and --no-vulkan; the ones in
// `takes` also --points N (TAKES_POINTS) or N[,N...] (TAKES_POINT_LIST), --float32 and
// --size WxH. The fields hold the defaults when parsing starts.
enum BenchTakes : unsigned { TAKES_POINTS = 1, TAKES_POINT_LIST = 2, TAKES_FLOAT32 = 4, TAKES_SIZE = 8 };
struct BenchOptions {
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    int repeats = 7;
    bool want_vulkan = true;
    bool use_float = false;
    std::vector<size_t> points;
    std::vector<std::pair<int, int>> sizes;
};

// Parses argv[1..] (argv[0] is the benchmark's name) into `o`; false after a message on
// standard error, for an unknown option, a malformed value or a count below 1.
inline bool parse_bench_options(int argc, char **argv, unsigned takes, BenchOptions &o)
{
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--threads" && has_value) {
            o.threads = static_cast<unsigned>(std::atoi(argv[++i]));
        } else if (a == "--repeats" && has_value) {
            o.repeats = std::atoi(argv[++i]);
        } else if (a == "--no-vulkan") {
            o.want_vulkan = false;
        } else if (a == "--float32" && (takes & TAKES_FLOAT32)) {
            o.use_float = true;
        } else if (a == "--points" && has_value && (takes & (TAKES_POINTS | TAKES_POINT_LIST))) {
            o.points.clear();
            const std::string list = argv[++i];
            for (size_t pos = 0; pos <= list.size();) {
                size_t end = list.find(',', pos);
                if (end == std::string::npos)
                    end = list.size();
                o.points.push_back(std::strtoull(list.substr(pos, end - pos).c_str(), nullptr, 10));
                pos = end + 1;
            }
            if (!(takes & TAKES_POINT_LIST) && o.points.size() != 1) {
                std::fprintf(stderr, "--points: one count, got %s\n", list.c_str());
                return false;
            }
        } else if (a == "--size" && has_value && (takes & TAKES_SIZE)) {
            int w = 0, h = 0;
            if (std::sscanf(argv[++i], "%dx%d", &w, &h) != 2 || w < 1 || h < 1) {
                std::fprintf(stderr, "--size: expected WxH, got %s\n", argv[i]);
                return false;
            }
            o.sizes = {{w, h}};
        } else {
            std::fprintf(stderr, "usage: camproj bench %s [--threads T] [--repeats R] [--no-vulkan]%s%s%s "
                                 "[--json]\n",
                         argv[0],
                         (takes & TAKES_POINT_LIST) ? " [--points N[,N...]]"
                         : (takes & TAKES_POINTS)   ? " [--points N]"
                                                    : "",
                         (takes & TAKES_FLOAT32) ? " [--float32]" : "",
                         (takes & TAKES_SIZE) ? " [--size WxH]" : "");
            return false;
        }
    }
    if (o.threads < 1 || o.repeats < 1 ||
        std::find(o.points.begin(), o.points.end(), size_t{0}) != o.points.end()) {
        std::fprintf(stderr, "threads, repeats and point counts must be >= 1\n");
        return false;
    }
    return true;
}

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
// Colour from 100 views, each seeing about 5% of the cloud (bench_views.cpp).
void bench_color_views(camproj_context *cpu, int repeats, const Report &report);
int bench_undistortion(int argc, char **argv, Report &report);

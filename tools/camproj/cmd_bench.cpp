// camproj bench: the library's benchmarks against OpenCV, in the same run and thread count.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "../bench/harness.h"
#include "cli.h"
#include "commands.h"

namespace
{

const char *kUsage =
    "usage: camproj bench [projection|undistortion|models|all] [--json] [--quick] [OPTIONS...]\n\n"
    "Times camproj against OpenCV in one process with the same thread count and prints medians\n"
    "and ratios: projection (camproj_project_points vs cv::projectPoints, 1M and 10M points),\n"
    "undistortion (maps vs cv::initUndistortRectifyMap, remap vs cv::remap, the\n"
    "undistorter vs cv::undistort, 1080p and 4K) and models (every lens model's projection of\n"
    "1M points and 1080p map against Kannala-Brandt's, Mei's against cv::omnidir). Without a\n"
    "name, all three.\n\n"
    "  --json          one JSON object per result line on standard output: case,\n"
    "                  implementation, threads, median_ms, throughput, unit, comment\n"
    "  --quick         small inputs and 3 repeats (a smoke run, not a measurement)\n"
    "  --threads T     threads for camproj and OpenCV (default: all processors)\n"
    "  --repeats R     timed runs per figure, after one warm-up (default 7)\n"
    "  --no-vulkan     CPU only\n"
    "  projection only: --points N[,N...], --float32; models only: --points N\n"
    "  undistortion only: --size WxH\n";

} // namespace

int cmd_bench(int argc, char **argv)
{
    std::string which = "all";
    int first = 0;
    if (argc > 0 && argv[0][0] != '-') {
        which = argv[0];
        first = 1;
    }
    if (which != "all" && which != "projection" && which != "undistortion" && which != "models")
        throw cli::UsageError("expected projection, undistortion, models or all, got \"" + which +
                              "\"");
    Report report;
    bool quick = false;
    std::vector<std::string> common; // options every benchmark takes
    std::vector<std::string> own;    // options of one benchmark
    for (int i = first; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return cli::kExitOk;
        } else if (a == "--json") {
            report.json = true;
        } else if (a == "--quick") {
            quick = true;
        } else if (a == "--no-vulkan") {
            common.push_back(a);
        } else if (a == "--threads" || a == "--repeats" || a == "--points" || a == "--size") {
            if (i + 1 >= argc)
                throw cli::UsageError(a + " needs a value");
            bool mine = a == "--points" || a == "--size";
            if (mine && which == "all")
                throw cli::UsageError(
                    a + " belongs to one benchmark: name it (projection, undistortion or models)");
            (mine ? own : common).push_back(a);
            (mine ? own : common).push_back(argv[++i]);
        } else if (a == "--float32") {
            if (which != "projection")
                throw cli::UsageError("--float32 belongs to `camproj bench projection`");
            own.push_back(a);
        } else {
            throw cli::UsageError("unknown option " + a + " (see --help)");
        }
    }
    auto run = [&](const char *name, int (*bench)(int, char **, Report &),
                   std::vector<std::string> extra) {
        std::vector<std::string> words = {name};
        if (quick) {
            words.insert(words.end(), {"--repeats", "3"});
            words.insert(words.end(), extra.begin(), extra.end());
        }
        words.insert(words.end(), common.begin(), common.end());
        if (which != "all")
            words.insert(words.end(), own.begin(), own.end());
        std::vector<char *> args;
        for (std::string &w : words)
            args.push_back(&w[0]);
        args.push_back(nullptr);
        int status = bench(int(words.size()), args.data(), report);
        if (status == 2)
            throw cli::UsageError("bad options for the " + std::string(name) + " benchmark");
        return status;
    };
    int status = 0;
    if (which == "all" || which == "projection")
        status |= run("projection", bench_projection, {"--points", "100000"});
    if (which == "all" || which == "undistortion")
        status |= run("undistortion", bench_undistortion, {"--size", "640x480"});
    if (which == "all" || which == "models")
        status |= run("models", bench_models, {"--points", "100000"});
    return status ? cli::kExitFailed : cli::kExitOk;
}

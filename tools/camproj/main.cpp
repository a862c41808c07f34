// camproj: the command-line tool. Exit status 0 on success, 1 when an operation fails,
// 2 on bad usage; every message names the file and the problem.
#include <camproj/camproj.h>

#include <cstdio>
#include <cstring>
#include <exception>

#include "cli.h"
#include "commands.h"

namespace
{

struct Command {
    const char *name;
    int (*run)(int, char **);
    const char *summary;
};

const Command kCommands[] = {
    {"info", cmd_info, "version, backends, Vulkan devices and their limits"},
    {"undistort", cmd_undistort, "undistort images with a calibration file"},
    {"project", cmd_project, "project 3D points (PLY, CSV, the calibration board) to pixels"},
    {"colorize", cmd_colorize, "colour a point cloud from a photograph, occlusion-aware"},
    {"cloud", cmd_cloud, "turn a depth image back into a point cloud through the lens"},
    {"convert", cmd_convert, "convert between calibration file formats"},
    {"inspect", cmd_inspect, "draw what a calibration means: lens, undistortion, views"},
    {"bench", cmd_bench, "benchmark projection, maps and remap against OpenCV"},
};

void usage(std::FILE *out)
{
    std::fprintf(out, "usage: camproj COMMAND [OPTIONS...]\n"
                      "       camproj COMMAND --help\n"
                      "       camproj --version\n\ncommands:\n");
    for (const Command &c : kCommands)
        std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    std::fprintf(out,
                 "\nCalibration files: OpenCV YAML / JSON (.yml, .yaml, .json), ROS camera_info "
                 "YAML, COLMAP cameras.txt.\nExit status: 0 success, 1 failed operation, 2 bad "
                 "usage.\n");
}

} // namespace

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return cli::kExitUsage;
    }
    const char *name = argv[1];
    if (!std::strcmp(name, "--help") || !std::strcmp(name, "-h") || !std::strcmp(name, "help")) {
        usage(stdout);
        return cli::kExitOk;
    }
    if (!std::strcmp(name, "--version")) {
        std::printf("camproj %s\n", camproj_version_string());
        return cli::kExitOk;
    }
    for (const Command &c : kCommands) {
        if (std::strcmp(name, c.name) != 0)
            continue;
        try {
            return c.run(argc - 2, argv + 2);
        } catch (const cli::UsageError &e) {
            std::fprintf(stderr, "camproj %s: %s\n", c.name, e.what());
            return cli::kExitUsage;
        } catch (const cli::Failure &e) {
            std::fprintf(stderr, "camproj %s: %s\n", c.name, e.what());
            return cli::kExitFailed;
        } catch (const std::bad_alloc &) {
            std::fprintf(stderr, "camproj %s: out of memory\n", c.name);
            return cli::kExitFailed;
        } catch (const std::exception &e) { // OpenCV's codecs throw cv::Exception
            std::fprintf(stderr, "camproj %s: %s\n", c.name, e.what());
            return cli::kExitFailed;
        }
    }
    std::fprintf(stderr, "camproj: unknown command \"%s\"\n\n", name);
    usage(stderr);
    return cli::kExitUsage;
}

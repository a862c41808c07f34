// camproj convert: calibration files from one format to another.
#include <camproj/camproj.h>

#include <cstdio>

#include "cli.h"
#include "commands.h"

namespace
{

const char *kUsage =
    "usage: camproj convert IN OUT [--from FORMAT] [--to FORMAT]\n\n"
    "Converts a calibration file. FORMAT is opencv-yaml, opencv-json, ros or colmap; without\n"
    "--from the input's format is recognised from its content, without --to the output's\n"
    "comes from its extension (.yml / .yaml: OpenCV YAML, .json: OpenCV JSON, .txt: COLMAP;\n"
    "ROS needs --to ros). Values are copied bit for bit; a camera the output format cannot\n"
    "hold (COLMAP: skew, thin-prism or tilt terms) is an error, never an approximation.\n";

camproj_calibration_format format_option(const cli::Args &args, const char *option)
{
    if (!args.has(option))
        return CAMPROJ_CALIBRATION_AUTO;
    camproj_calibration_format f = CAMPROJ_CALIBRATION_AUTO;
    if (!camproj_calibration_format_parse(args.get(option).c_str(), &f) ||
        f == CAMPROJ_CALIBRATION_AUTO)
        throw cli::UsageError(std::string(option) +
                              ": expected opencv-yaml, opencv-json, ros or colmap, got \"" +
                              args.get(option) + "\"");
    return f;
}

} // namespace

int cmd_convert(int argc, char **argv)
{
    cli::Args args(argc, argv, {{"--from", true}, {"--to", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (args.positional().size() != 2)
        throw cli::UsageError("expected IN and OUT (see --help)");
    camproj_calibration_format from = format_option(args, "--from");
    camproj_calibration_format to = format_option(args, "--to");
    const std::string &in = args.positional()[0], &out = args.positional()[1];
    cli::refuse_overwriting_inputs(out, {{in, "the calibration it converts"}});
    if (to == CAMPROJ_CALIBRATION_AUTO &&
        camproj_calibration_format_from_path(out.c_str()) == CAMPROJ_CALIBRATION_AUTO)
        throw cli::UsageError(out + ": cannot tell the format from the extension; use --to");
    cli::Calibration cal(in, from);
    camproj_status s = camproj_calibration_write(&cal.get(), out.c_str(), to);
    if (s != CAMPROJ_OK)
        throw cli::Failure(out + ": " + camproj_last_error_message());
    return cli::kExitOk;
}

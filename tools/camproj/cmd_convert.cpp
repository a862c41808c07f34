// camproj convert: calibration files from one format to another.
#include <camproj/camproj.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "cli.h"
#include "commands.h"

namespace
{

const char *kUsage =
    "usage: camproj convert IN OUT [--from FORMAT] [--to FORMAT] [--camera N]\n\n"
    "Converts a calibration file. FORMAT is opencv-yaml, opencv-json, ros or colmap (one\n"
    "camera), or kalibr or basalt (rigs of cameras); without --from the input's format is\n"
    "recognised from its content, without --to the output's comes from its extension (.yml /\n"
    ".yaml: OpenCV YAML, .json: OpenCV JSON, .txt: COLMAP; from a rig, .yaml / .yml: Kalibr\n"
    "and .json: Basalt; ROS needs --to ros). A rig into a one-camera format takes its camera\n"
    "N (--camera, default 0); one camera into a rig format makes a rig of it. Values are\n"
    "copied bit for bit (rig poses to rounding); a camera the output format cannot hold\n"
    "(skew, a lens the format has no model for) is an error, never an approximation.\n";

// A format option: a one-camera format, or (in *rig) a rig format.
camproj_calibration_format format_option(const cli::Args &args, const char *option,
                                         camproj_rig_format *rig)
{
    *rig = CAMPROJ_RIG_AUTO;
    if (!args.has(option))
        return CAMPROJ_CALIBRATION_AUTO;
    const std::string name = args.get(option);
    camproj_rig_format r = CAMPROJ_RIG_AUTO;
    if (camproj_rig_format_parse(name.c_str(), &r) && r != CAMPROJ_RIG_AUTO) {
        *rig = r;
        return CAMPROJ_CALIBRATION_AUTO;
    }
    camproj_calibration_format f = CAMPROJ_CALIBRATION_AUTO;
    if (!camproj_calibration_format_parse(name.c_str(), &f) || f == CAMPROJ_CALIBRATION_AUTO) {
        // The formats' own names, from the library's lists.
        std::string expected;
        for (int i = 1; std::strcmp(camproj_calibration_format_name(camproj_calibration_format(i)),
                                    "unknown") != 0;
             i++)
            expected += std::string(camproj_calibration_format_name(camproj_calibration_format(i))) + ", ";
        for (int i = 1; std::strcmp(camproj_rig_format_name(camproj_rig_format(i)), "unknown") != 0; i++)
            expected += std::string(camproj_rig_format_name(camproj_rig_format(i))) + ", ";
        expected.resize(expected.size() - 2);
        throw cli::UsageError(std::string(option) + ": expected one of " + expected + ", got \"" +
                              name + "\"");
    }
    return f;
}

bool ends_with(const std::string &s, const char *suffix)
{
    const size_t n = std::strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

} // namespace

int cmd_convert(int argc, char **argv)
{
    cli::Args args(argc, argv, {{"--from", true}, {"--to", true}, {"--camera", true}});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (args.positional().size() != 2)
        throw cli::UsageError("expected IN and OUT (see --help)");
    camproj_rig_format rig_from, rig_to;
    camproj_calibration_format from = format_option(args, "--from", &rig_from);
    camproj_calibration_format to = format_option(args, "--to", &rig_to);
    const size_t camera =
        size_t(cli::parse_integer(args.get("--camera", "0"), "--camera", 0, CAMPROJ_RIG_MAX_CAMERAS - 1));
    const std::string &in = args.positional()[0], &out = args.positional()[1];
    cli::refuse_overwriting_inputs(out, {{in, "the calibration it converts"}});
    const bool rig_in =
        rig_from != CAMPROJ_RIG_AUTO || (from == CAMPROJ_CALIBRATION_AUTO && cli::looks_like_rig(in));
    // From a rig, .yaml and .json mean the rig formats; otherwise the one-camera ones.
    if (rig_in && rig_to == CAMPROJ_RIG_AUTO && to == CAMPROJ_CALIBRATION_AUTO) {
        if (ends_with(out, ".yaml") || ends_with(out, ".yml"))
            rig_to = CAMPROJ_RIG_KALIBR;
        else if (ends_with(out, ".json"))
            rig_to = CAMPROJ_RIG_BASALT;
    }
    if (rig_to == CAMPROJ_RIG_AUTO && to == CAMPROJ_CALIBRATION_AUTO &&
        camproj_calibration_format_from_path(out.c_str()) == CAMPROJ_CALIBRATION_AUTO)
        throw cli::UsageError(out + ": cannot tell the format from the extension; use --to");
    camproj_rig rig{};
    if (rig_in) {
        if (camproj_rig_read(in.c_str(), rig_from, &rig) != CAMPROJ_OK)
            throw cli::Failure(camproj_last_error_message());
    }
    camproj_status s;
    if (rig_to != CAMPROJ_RIG_AUTO) {
        if (!rig_in) { // one camera: a rig of it, at the rig's origin
            cli::Calibration cal(in, from);
            rig.camera_count = 1;
            rig.cameras[0].intrinsics = cal.get().intrinsics;
            rig.cameras[0].distortion = cal.get().distortion;
            rig.cameras[0].image_width = cal.get().image_width;
            rig.cameras[0].image_height = cal.get().image_height;
            rig.cameras[0].from_rig = camproj_extrinsics_identity();
        }
        s = camproj_rig_write(&rig, out.c_str(), rig_to);
    } else if (rig_in) {
        if (camera >= rig.camera_count)
            throw cli::Failure(in + ": --camera " + std::to_string(camera) + ": the rig has " +
                               std::to_string(rig.camera_count) + " cameras");
        const camproj_calibration cal = cli::calibration_of(rig.cameras[camera]);
        s = camproj_calibration_write(&cal, out.c_str(), to);
    } else {
        cli::Calibration cal(in, from);
        s = camproj_calibration_write(&cal.get(), out.c_str(), to);
    }
    if (s != CAMPROJ_OK)
        throw cli::Failure(out + ": " + camproj_last_error_message());
    return cli::kExitOk;
}

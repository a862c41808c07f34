// What the subcommands share (see cli.h).
#include "cli.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace cli
{

Args::Args(int argc, char **argv, const std::vector<OptionSpec> &spec)
{
    bool options_done = false;
    for (int i = 0; i < argc; i++) {
        std::string a = argv[i];
        if (options_done || a == "-" || a.size() < 2 || a[0] != '-') {
            positional_.push_back(a);
            continue;
        }
        if (a == "--") {
            options_done = true;
            continue;
        }
        if (a == "--help" || a == "-h") {
            help_ = true;
            continue;
        }
        std::string name = a, value;
        bool inline_value = false;
        size_t eq = a.find('=');
        if (a.rfind("--", 0) == 0 && eq != std::string::npos) {
            name = a.substr(0, eq);
            value = a.substr(eq + 1);
            inline_value = true;
        }
        const OptionSpec *found = nullptr;
        for (const OptionSpec &o : spec)
            if (name == o.name)
                found = &o;
        if (!found)
            throw UsageError("unknown option " + name + " (see --help)");
        if (found->takes_value && !inline_value) {
            if (i + 1 >= argc)
                throw UsageError(name + " needs a value");
            value = argv[++i];
        } else if (!found->takes_value && inline_value) {
            throw UsageError(name + " takes no value");
        }
        if (values_.count(name))
            throw UsageError(name + " is given twice");
        values_[name] = value;
    }
}

std::string Args::get(const std::string &name, const std::string &fallback) const
{
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
}

double parse_number(const std::string &text, const std::string &option)
{
    char *end = nullptr;
    errno = 0;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw UsageError(option + ": expected a number, got \"" + text + "\"");
    return v;
}

long long parse_integer(const std::string &text, const std::string &option, long long lo,
                        long long hi)
{
    char *end = nullptr;
    errno = 0;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
        throw UsageError(option + ": expected an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got \"" + text + "\"");
    return v;
}

camproj_vec3 parse_vec3(const std::string &text, const std::string &option)
{
    double v[3];
    size_t start = 0;
    for (int i = 0; i < 3; i++) {
        size_t stop = text.find_first_of(", ", start);
        if ((i < 2) != (stop != std::string::npos))
            throw UsageError(option + ": expected X,Y,Z, got \"" + text + "\"");
        v[i] = parse_number(
            text.substr(start, stop == std::string::npos ? std::string::npos : stop - start),
            option);
        start = stop == std::string::npos ? stop : stop + 1;
    }
    return camproj_vec3{v[0], v[1], v[2]};
}

camproj_backend parse_backend(const std::string &text)
{
    return parse_choice<camproj_backend>(text, "--backend",
                                         {{"auto", CAMPROJ_BACKEND_AUTO},
                                          {"cpu", CAMPROJ_BACKEND_CPU},
                                          {"vulkan", CAMPROJ_BACKEND_VULKAN}});
}

void check(camproj_status s, const std::string &what)
{
    if (s != CAMPROJ_OK)
        throw Failure(what + ": " + camproj_last_error_message() + " (" + camproj_status_string(s) +
                      ")");
}

Context make_context(camproj_backend backend)
{
    camproj_context_options p = camproj_context_options_default();
    p.backend = backend;
    camproj_context *ctx = nullptr;
    check(camproj_context_create(&p, &ctx),
          std::string("creating the ") + camproj_backend_name(backend) + " context");
    return Context(ctx);
}

bool looks_like_rig(const std::string &path)
{
    FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
        return false;
    char head[4096];
    size_t n = std::fread(head, 1, sizeof head - 1, f);
    std::fclose(f);
    head[n] = '\0';
    const std::string text(head, n);
    return text.rfind("cam0:", 0) == 0 || text.find("\ncam0:") != std::string::npos ||
           text.find("\"value0\"") != std::string::npos;
}

camproj_calibration calibration_of(const camproj_rig_camera &camera)
{
    camproj_calibration cal = camproj_calibration_empty();
    cal.intrinsics = camera.intrinsics;
    cal.distortion = camera.distortion;
    cal.image_width = camera.image_width;
    cal.image_height = camera.image_height;
    return cal;
}

Calibration::Calibration(const std::string &path, camproj_calibration_format format,
                         size_t rig_camera)
    : cal_(camproj_calibration_empty()), path_(path)
{
    if (format == CAMPROJ_CALIBRATION_AUTO && looks_like_rig(path)) {
        camproj_rig rig;
        if (camproj_rig_read(path.c_str(), CAMPROJ_RIG_AUTO, &rig) != CAMPROJ_OK)
            throw Failure(camproj_last_error_message());
        if (rig_camera >= rig.camera_count)
            throw Failure(path + ": camera " + std::to_string(rig_camera) + ": the rig has " +
                          std::to_string(rig.camera_count) + " cameras");
        cal_ = calibration_of(rig.cameras[rig_camera]);
        return;
    }
    camproj_status s = camproj_calibration_read(path.c_str(), format, &cal_);
    if (s != CAMPROJ_OK)
        throw Failure(camproj_last_error_message());
}

NewCamera parse_new_camera(const Args &args)
{
    NewCamera c;
    c.has_alpha = args.has("--alpha");
    c.has_balance = args.has("--balance");
    if (c.has_alpha && c.has_balance)
        throw UsageError(
            "--alpha (perspective lenses) and --balance (fisheye lenses) exclude each other");
    if (c.has_alpha)
        c.alpha = parse_number(args.get("--alpha"), "--alpha");
    if (c.has_balance)
        c.balance = parse_number(args.get("--balance"), "--balance");
    if ((c.has_alpha && (c.alpha < 0 || c.alpha > 1)) ||
        (c.has_balance && (c.balance < 0 || c.balance > 1)))
        throw UsageError(std::string(c.has_alpha ? "--alpha" : "--balance") +
                         " must lie in [0, 1]");
    return c;
}

camproj_intrinsics new_intrinsics(const camproj_camera &camera, const NewCamera &choice)
{
    camproj_intrinsics k = camera.intrinsics;
    if (choice.has_alpha)
        check(camproj_new_intrinsics_alpha(&camera, choice.alpha, 0, 0, &k, nullptr), "--alpha");
    if (choice.has_balance) {
        camproj_balance_options o = camproj_balance_options_default();
        o.balance = choice.balance;
        check(camproj_new_intrinsics_balance(&camera, &o, &k), "--balance");
    }
    return k;
}

bool is_directory(const std::string &path)
{
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

void refuse_overwriting_inputs(const std::string &path, const std::vector<Input> &inputs)
{
    struct stat out;
    if (path.empty() || path == "-" || stat(path.c_str(), &out) != 0)
        return; // a new file cannot be an input
    for (const Input &in : inputs) {
        struct stat st;
        if (in.path.empty() || in.path == "-" || stat(in.path.c_str(), &st) != 0)
            continue;
        if (st.st_dev == out.st_dev && st.st_ino == out.st_ino)
            throw Failure(path + ": refusing to overwrite " + in.what + " (" + in.path + ")");
    }
}

std::string output_identity(std::string path)
{
    namespace fs = std::filesystem;
    struct stat st;
    if (stat(path.c_str(), &st) == 0)
        return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    // A dangling symbolic link creates its target when written: follow it by hand (at
    // most as deep as the kernel would).
    for (int depth = 0; depth < 40 && lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
         depth++) {
        std::error_code ec;
        fs::path target = fs::read_symlink(path, ec);
        if (ec)
            break;
        path = (target.is_absolute() ? target : fs::path(path).parent_path() / target).string();
    }
    // The folder resolved as far as it exists (weakly_canonical); where even that fails,
    // its lexical form, so that this never throws.
    std::error_code ec;
    const fs::path p(path);
    fs::path folder = fs::absolute(p.parent_path().empty() ? fs::path(".") : p.parent_path(), ec);
    if (ec)
        folder = p.parent_path();
    fs::path resolved = fs::weakly_canonical(folder, ec);
    if (ec)
        resolved = folder.lexically_normal();
    return "path " + (resolved / p.filename()).string();
}

void refuse_shared_outputs(const std::vector<Output> &outputs)
{
    std::vector<std::string> ids(outputs.size());
    for (size_t i = 0; i < outputs.size(); i++) {
        if (outputs[i].path.empty() || outputs[i].path == "-")
            continue;
        ids[i] = output_identity(outputs[i].path);
        for (size_t j = 0; j < i; j++)
            if (!ids[j].empty() && ids[j] == ids[i])
                throw UsageError(std::string(outputs[j].option) + " " + outputs[j].path + " and " +
                                 outputs[i].option + " " + outputs[i].path +
                                 " name the same file");
    }
}

PoseChoice parse_pose(const Args &args)
{
    if (args.has("--view") && (args.has("--rvec") || args.has("--tvec")))
        throw UsageError("--view and --rvec/--tvec exclude each other");
    if (args.has("--rvec") != args.has("--tvec"))
        throw UsageError("--rvec and --tvec go together");
    PoseChoice pose;
    if (args.has("--view"))
        pose.view = parse_integer(args.get("--view"), "--view", 0, 1LL << 40);
    if (args.has("--rvec")) {
        pose.has_rvec = true;
        pose.rvec = parse_vec3(args.get("--rvec"), "--rvec");
        pose.tvec = parse_vec3(args.get("--tvec"), "--tvec");
    }
    return pose;
}

camproj_camera posed_camera(const Calibration &cal, const PoseChoice &pose)
{
    const camproj_calibration &c = cal.get();
    if (pose.view >= 0 && size_t(pose.view) >= c.view_count)
        throw Failure(cal.path() + ": --view " + std::to_string(pose.view) + " but the file has " +
                      std::to_string(c.view_count) + " views (extrinsic_parameters rows)");
    camproj_camera camera;
    check(camproj_calibration_get_camera(
              &c, pose.view >= 0 ? size_t(pose.view) : CAMPROJ_CALIBRATION_NO_VIEW, &camera),
          cal.path());
    if (pose.has_rvec)
        check(camproj_extrinsics_from_rvec_tvec(pose.rvec, pose.tvec, &camera.extrinsics),
              "--rvec/--tvec");
    return camera;
}

} // namespace cli

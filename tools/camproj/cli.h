// What the subcommands of the camproj tool share: option parsing, exit codes, messages,
// the backend, the calibration and the new camera of an undistorted image.
#pragma once

#include <camproj/camproj.h>

#include <initializer_list>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli
{

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1; // the operation failed (a file, the library)
constexpr int kExitUsage = 2;  // the command line is wrong

// Thrown for bad usage (exit 2) and failed operations (exit 1); main() prints
// "camproj COMMAND: message" and exits with the code.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct OptionSpec {
    const char *name; // "--calib", "-o"
    bool takes_value;
};

// A subcommand's command line: options (--name V, --name=V) and positional arguments.
class Args
{
  public:
    Args(int argc, char **argv, const std::vector<OptionSpec> &spec);
    bool has(const std::string &name) const
    {
        return values_.count(name) != 0;
    }
    // The option's value, or `fallback` when it is absent.
    std::string get(const std::string &name, const std::string &fallback = "") const;
    const std::vector<std::string> &positional() const
    {
        return positional_;
    }
    bool help() const
    {
        return help_;
    }

  private:
    std::map<std::string, std::string> values_;
    std::vector<std::string> positional_;
    bool help_ = false;
};

double parse_number(const std::string &text, const std::string &option);
long long parse_integer(const std::string &text, const std::string &option, long long lo,
                        long long hi);
// "X,Y,Z" (commas or spaces).
camproj_vec3 parse_vec3(const std::string &text, const std::string &option);
camproj_backend parse_backend(const std::string &text);

// The value of the named choice `text` of `option`; UsageError "OPTION: expected a, b or c,
// got "TEXT"" for any other.
template <class T>
T parse_choice(const std::string &text, const std::string &option,
               std::initializer_list<std::pair<const char *, T>> choices)
{
    std::string names;
    size_t i = 0;
    for (const auto &choice : choices) {
        if (text == choice.first)
            return choice.second;
        names += (i == 0                    ? ""
                  : i + 1 == choices.size() ? " or "
                                            : ", ") +
                 std::string(choice.first);
        i++;
    }
    throw UsageError(option + ": expected " + names + ", got \"" + text + "\"");
}

// Throws Failure with `what` and the library's message unless `s` is CAMPROJ_OK.
void check(camproj_status s, const std::string &what);

struct ContextDeleter {
    void operator()(camproj_context *c) const
    {
        camproj_context_destroy(c);
    }
};
using Context = std::unique_ptr<camproj_context, ContextDeleter>;
Context make_context(camproj_backend backend);

// A calibration file, freed with the object.
// Whether the file at `path` is a rig (a Kalibr camchain or a Basalt calibration), from
// its first bytes: a top-level "cam0:" or a "value0" key.
bool looks_like_rig(const std::string &path);
// The one-camera calibration of a rig's camera: its intrinsics, lens and size (no views).
camproj_calibration calibration_of(const camproj_rig_camera &camera);

class Calibration
{
  public:
    // A rig file (Kalibr camchain, Basalt calibration: camproj/rig.h) gives its camera
    // `rig_camera` (when `format` is AUTO).
    explicit Calibration(const std::string &path,
                         camproj_calibration_format format = CAMPROJ_CALIBRATION_AUTO,
                         size_t rig_camera = 0);
    Calibration(const Calibration &) = delete;
    Calibration &operator=(const Calibration &) = delete;
    ~Calibration()
    {
        camproj_calibration_clear(&cal_);
    }
    const camproj_calibration &get() const
    {
        return cal_;
    }
    camproj_calibration &get()
    {
        return cal_;
    }
    const std::string &path() const
    {
        return path_;
    }

  private:
    camproj_calibration cal_;
    std::string path_;
};

// The pose the command line asks for: --view N (row N of the file's extrinsic_parameters)
// or --rvec X,Y,Z --tvec X,Y,Z (an OpenCV world-to-camera pose), or the identity with
// neither. parse_pose checks the options (UsageError) before any file is read.
struct PoseChoice {
    long long view = -1;
    bool has_rvec = false;
    camproj_vec3 rvec{}, tvec{};
};
PoseChoice parse_pose(const Args &args);
// The calibration's camera with that pose (Failure for a view the file does not have).
camproj_camera posed_camera(const Calibration &cal, const PoseChoice &pose);

// The intrinsics of the undistorted image: the calibrated ones, or from --alpha
// (cv::getOptimalNewCameraMatrix) or --balance (cv::fisheye's estimateNew...), for a
// camera with an image size.
struct NewCamera {
    bool has_alpha = false, has_balance = false;
    double alpha = 0, balance = 0;
};
NewCamera parse_new_camera(const Args &args);
camproj_intrinsics new_intrinsics(const camproj_camera &camera, const NewCamera &choice);

// Whether `path` names an existing folder.
bool is_directory(const std::string &path);

// A file the command reads, with what it is ("the calibration", "the points").
struct Input {
    std::string path;
    const char *what;
};

// Throws a Failure when the output `path` is one of `inputs` (the same file: device and
// inode, so "./a.yml", a hard link or a symbolic link to it all count), before anything
// is written. Standard input ("-") is never a file.
void refuse_overwriting_inputs(const std::string &path, const std::vector<Input> &inputs);

// A file a command writes, with the option that names it ("-o", "--depth").
struct Output {
    std::string path;
    const char *option;
};

// Throws a UsageError when two of `outputs` name one file, before anything is written:
// compared by what they name, not how they are spelled. An existing file is its device and
// inode (so "./d.tiff", "x/../d.tiff", a hard link and a symbolic link to it all match); a
// file not yet there is its resolved folder plus its name, after following any symbolic
// link that the name already is. Empty paths and standard output ("-") are skipped.
void refuse_shared_outputs(const std::vector<Output> &outputs);

// What an output path names, by that rule: two paths name one file when their identities
// are equal.
std::string output_identity(std::string path);

} // namespace cli

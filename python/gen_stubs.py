"""Writes camproj's type stubs: python/camproj/__init__.pyi.in with every @NAME@ replaced by
the names the built extension module holds, which it reads from the library's own lists
(camproj.BACKENDS, camproj.DISTORTION_MODELS, ..., and camproj.Status). Run by the build
after the module is linked:

    python3 gen_stubs.py TEMPLATE MODULE_FILE OUTPUT
"""
import importlib.util
import re
import sys


def load(module_file):
    spec = importlib.util.spec_from_file_location("_camproj", module_file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# The types of the table's kinds (python/src/transforms.c), as arguments and as results.
ARGUMENT_TYPES = {"scalar": "float", "uint32": "int", "pose": "PoseLike",
                  "extrinsics": "ExtrinsicsLike", "projection": "ViewProjection"}
RESULT_TYPES = {"none": "None", "scalar": "float", "bool": "bool", "pose": "Pose",
                "extrinsics": "Extrinsics", "axis_angle": "Tuple[Matrix, float]",
                "rvec_tvec": "Tuple[Matrix, Matrix]",
                "decomposition": "Tuple[Matrix, Extrinsics, Matrix]",
                "fov_limits": "Tuple[Tuple[float, bool], Tuple[float, bool]]"}


def transform_stub(name, args, result):
    params = ", ".join(f"{arg}: {ARGUMENT_TYPES.get(kind, 'ArrayLike')}" for arg, kind in args)
    return f"def {name}({params}) -> {RESULT_TYPES.get(result, 'Matrix')}: ..."


def main(template, module_file, output):
    m = load(module_file)
    values = {}
    for name in ("BACKENDS", "DEVICE_TYPES", "INTERPOLATIONS", "BORDERS", "VIEW_PROJECTIONS",
                 "DEPTH_MEASURES", "UNDISTORTER_MODES", "CAMERA_MODELS", "DISTORTION_MODELS",
                 "CALIBRATION_FORMATS", "RIG_FORMATS", "VIEW_CHOICES"):
        values[name] = ", ".join(f'"{v}"' for v in getattr(m, name))
    values["STATUS"] = "\n".join(f"    {s.name} = {int(s)}" for s in m.Status)
    values["TRANSFORMS"] = "\n".join(transform_stub(*entry) for entry in m._TRANSFORMS)
    text = open(template).read()

    def replace(match):
        key = match.group(1)
        if key not in values:
            raise SystemExit(f"gen_stubs.py: {template} names @{key}@, which the module lacks")
        return values[key]

    text = re.sub(r"@([A-Z_]+)@", replace, text)
    with open(output, "w") as f:
        f.write(text)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])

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


def main(template, module_file, output):
    m = load(module_file)
    values = {}
    for name in ("BACKENDS", "DEVICE_TYPES", "INTERPOLATIONS", "BORDERS", "VIEW_PROJECTIONS",
                 "DEPTH_MEASURES", "UNDISTORTER_MODES", "CAMERA_MODELS", "DISTORTION_MODELS",
                 "CALIBRATION_FORMATS", "RIG_FORMATS"):
        values[name] = ", ".join(f'"{v}"' for v in getattr(m, name))
    values["STATUS"] = "\n".join(f"    {s.name} = {int(s)}" for s in m.Status)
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

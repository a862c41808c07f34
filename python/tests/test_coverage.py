"""The README's table of every public C function and its Python counterpart, against the
headers and the module: each function a header declares is in the table once; each Python
name the table gives exists in the module; a function left unbound says why."""
import glob
import os
import re

import camproj
from conftest import SOURCE


def header_functions():
    names = []
    for path in sorted(glob.glob(os.path.join(SOURCE, "include", "camproj", "*.h"))):
        names += re.findall(r"CAMPROJ_API[^;(]*?\b(camproj_\w+)\s*\(", open(path).read())
    return names


def readme_table():
    text = open(os.path.join(SOURCE, "README.md")).read()
    section = text[text.index("\n## Python"):]
    section = section[:section.index("\n## ", 1)]
    rows = [line for line in section.splitlines() if line.startswith("| `camproj_")]
    table = []
    for row in rows:
        c_cell, py_cell = [cell.strip() for cell in row.strip("|").split("|")]
        table.append((re.findall(r"`(camproj_\w+)`", c_cell), py_cell))
    return table


def resolve(dotted):
    obj = camproj
    for part in dotted.split("."):
        fields = getattr(obj, "__dataclass_fields__", {})
        obj = fields[part] if part in fields else getattr(obj, part)
    return obj


def test_every_header_function_is_in_the_table_once():
    listed = [c for cs, _ in readme_table() for c in cs]
    declared = header_functions()
    assert len(declared) > 150
    assert sorted(set(declared) - set(listed)) == [], "declared but not in the README's table"
    assert sorted(set(listed) - set(declared)) == [], "in the table but not declared"
    assert len(listed) == len(set(listed)), "listed twice"


def test_every_python_name_of_the_table_exists():
    for cs, py in readme_table():
        if py.startswith("—"):
            assert len(py) > 10, (cs, "an unbound function says why")
            continue
        names = re.findall(r"`([A-Za-z_][\w.]*)`", py)
        assert names, (cs, py)
        for name in names:
            resolve(name)  # AttributeError names what is missing


def test_the_table_leaves_unbound_only_what_python_does_itself():
    unbound = {c for cs, py in readme_table() if py.startswith("—") for c in cs}
    for c in unbound:
        assert (c.endswith("_options_default") or c in {
            "camproj_free", "camproj_input_packed", "camproj_output_packed", "camproj_camera_validate",
            "camproj_distortion_none", "camproj_calibration_empty", "camproj_calibration_clear",
            "camproj_posed_images_clear", "camproj_depth_rays_destroy",
            "camproj_calibration_format_from_path",
            "camproj_last_kernel_time_ns"}), c

"""The type stubs against the module itself: the stubs are generated at build time from the
module's names (python/gen_stubs.py), and here every enumeration they spell is compared
with the module's, names and values: Status's members, and each Literal alias with the
module's tuple of the same names, in the same order. A stub edited by hand, a template that
lost a marker or a name list that changed without a rebuild fails here."""
import ast
import os
import re

import camproj

STUB = os.path.join(os.path.dirname(camproj.__file__), "__init__.pyi")

# Each Literal alias of the stubs and the module tuple it must spell.
ALIASES = {
    "Backend": camproj.BACKENDS,
    "DistortionModel": camproj.DISTORTION_MODELS,
    "ViewProjection": camproj.VIEW_PROJECTIONS,
    "Interpolation": camproj.INTERPOLATIONS,
    "Border": camproj.BORDERS,
    "DepthMeasure": camproj.DEPTH_MEASURES,
    "UndistorterMode": camproj.UNDISTORTER_MODES,
    "CameraModel": camproj.CAMERA_MODELS,
    "DeviceType": camproj.DEVICE_TYPES,
    "CalibrationFormat": ("auto",) + camproj.CALIBRATION_FORMATS,
}


def stub_tree():
    with open(STUB) as f:
        return ast.parse(f.read(), STUB)


def literal_aliases(tree):
    out = {}
    for node in tree.body:
        if (isinstance(node, ast.Assign) and len(node.targets) == 1 and
                isinstance(node.targets[0], ast.Name) and isinstance(node.value, ast.Subscript) and
                isinstance(node.value.value, ast.Name) and node.value.value.id == "Literal"):
            items = node.value.slice
            elts = items.elts if isinstance(items, ast.Tuple) else [items]
            out[node.targets[0].id] = tuple(e.value for e in elts)
    return out


def test_stubs_are_generated():
    text = open(STUB).read()
    assert not re.search(r"@[A-Z_]+@", text), "a marker of __init__.pyi.in was left in the stubs"


def test_literal_aliases_are_the_modules_names():
    aliases = literal_aliases(stub_tree())
    for alias, names in ALIASES.items():
        assert alias in aliases, alias
        assert aliases[alias] == tuple(names), (alias, aliases[alias], names)


def test_status_members_and_values():
    tree = stub_tree()
    status = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Status")
    members = {}
    for node in status.body:
        if isinstance(node, ast.Assign):
            members[node.targets[0].id] = node.value.value
    assert members == {s.name: int(s) for s in camproj.Status}


def test_module_names_are_the_librarys():
    # The module's tuples are what its arguments accept and its results spell.
    cam = camproj.Camera.opencv([[100.0, 0, 32], [0, 100, 24], [0, 0, 1]], size=(64, 48))
    assert cam.model in camproj.CAMERA_MODELS and cam.distortion in camproj.DISTORTION_MODELS
    for backend in camproj.BACKENDS:
        if backend != "vulkan":
            camproj.Context(backend)
    assert camproj.Context("cpu").info["device_type"] in camproj.DEVICE_TYPES
    for mode in camproj.UNDISTORTER_MODES:
        camproj.Undistorter(cam, "uint8", 1, mode=mode, ctx=camproj.Context("cpu"))
    for interpolation in camproj.INTERPOLATIONS:
        for border in camproj.BORDERS:
            camproj.Undistorter(cam, "uint8", 1, interpolation=interpolation, border=border,
                                ctx=camproj.Context("cpu"))

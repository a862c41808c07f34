"""The type stubs against the module itself: the stubs are generated at build time from the
module's names (python/gen_stubs.py), and here every enumeration they spell is compared
with the module's, names and values: Status's members, and each Literal alias with the
module's tuple of the same names, in the same order. A stub edited by hand, a template that
lost a marker or a name list that changed without a rebuild fails here."""
import ast
import enum
import inspect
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
    "ViewChoice": camproj.VIEW_CHOICES,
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


# ---- every public name and signature of the stubs against the module ----

def _stub_params(fn, method):
    """(name, keyword-only, has-default) of a stub function's parameters, self/cls left out."""
    a = fn.args
    pos = a.posonlyargs + a.args
    if method and pos and pos[0].arg in ("self", "cls"):
        pos = pos[1:]
    n_defaults = len(a.defaults)
    out = [(p.arg, False, i >= len(pos) - n_defaults) for i, p in enumerate(pos)]
    out += [(p.arg, True, d is not None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.vararg:
        out.append(("*" + a.vararg.arg, False, False))
    if a.kwarg:
        out.append(("**" + a.kwarg.arg, False, False))
    return out


def _module_params(obj):
    sig = inspect.signature(obj)
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls", "$self", "$cls", "$module", "$type"):
            continue
        if p.kind == p.VAR_POSITIONAL:
            out.append(("*" + p.name, False, False))
            continue
        if p.kind == p.VAR_KEYWORD:
            out.append(("**" + p.name, False, False))
            continue
        out.append((p.name, p.kind == p.KEYWORD_ONLY, p.default is not p.empty))
    return out


def _public(names):
    return {n for n in names if not n.startswith("_")}


def test_stub_names_are_the_modules():
    tree = stub_tree()
    defined = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            defined.add(node.target.id)
    module_names = set(camproj.__all__) | {"__version__"}
    assert module_names - defined == set(), "in the module, not the stubs"
    # Every stub name but the aliases of types is the module's.
    extra = {n for n in defined - module_names if not hasattr(camproj, n)}
    assert extra == set(), "in the stubs, not the module"


def test_stub_signatures_are_the_modules():
    mismatches = []
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            got = _module_params(getattr(camproj, node.name))
            if _stub_params(node, False) != got:
                mismatches.append((node.name, _stub_params(node, False), got))
        elif isinstance(node, ast.ClassDef) and hasattr(camproj, node.name):
            cls = getattr(camproj, node.name)
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members.add(item.name)
                    if item.name.startswith("__") and item.name not in ("__init__", "__call__"):
                        continue
                    if any(isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list):
                        assert hasattr(cls, item.name), (node.name, item.name)
                        continue
                    target = cls if item.name == "__init__" else getattr(cls, item.name)
                    if item.name == "__call__" and "*args" in (getattr(target, "__text_signature__", "") or "*args"):
                        continue  # a C type's slot: its signature is in the type's docstring
                    got = _module_params(target)
                    if _stub_params(item, True) != got:
                        mismatches.append((f"{node.name}.{item.name}", _stub_params(item, True), got))
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
                elif isinstance(item, ast.Assign):
                    members.update(t.id for t in item.targets if isinstance(t, ast.Name))
            if issubclass(cls, (enum.Enum, BaseException)):
                continue
            base_names = _public(dir(tuple)) if issubclass(cls, tuple) else set()
            missing = _public(dir(cls)) - base_names - members - {"n_fields", "n_sequence_fields",
                                                                  "n_unnamed_fields"}
            if missing:
                mismatches.append((node.name, "not in the stubs", sorted(missing)))
            extra = {m for m in _public(members) if not hasattr(cls, m) and
                     m not in getattr(cls, "__dataclass_fields__", {})}
            if extra:
                mismatches.append((node.name, "not in the module", sorted(extra)))
    assert mismatches == []

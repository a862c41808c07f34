"""The README's promise that the module installs as users install it, with Debian's
packages only: `pip wheel --no-build-isolation --no-deps --no-index <source>` builds a
wheel (what `pip install .` builds and installs), which is installed into a fresh virtual
environment that has numpy (the system's site packages) and nothing of the build: no
PYTHONPATH, no build tree, no libyaml (linked into the module). The installed module
projects points, says its version and licence in its metadata, carries generated stubs,
needs no shared library but libc, libm and libgomp, and `python -m camproj` runs. Exit 77
(a skip) where venv or pip is missing for this interpreter (Debian: python3-venv,
python3-pip).

Arguments: the source tree, a scratch folder."""
import glob
import os
import shutil
import subprocess
import sys
import venv

source, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
try:
    import ensurepip  # noqa: F401  (python3-venv brings it)
except ImportError:
    print("skipped: this Python has no ensurepip (python3-venv)")
    sys.exit(77)
env = dict(os.environ, PIP_NO_INPUT="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
env.pop("PYTHONPATH", None)
wheels = os.path.join(scratch, "wheels")
subprocess.check_call([sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps",
                       "--no-index", "-w", wheels, source], env=env, cwd=scratch)
(wheel,) = glob.glob(os.path.join(wheels, "camproj-*.whl"))
print("wheel:", os.path.basename(wheel))

env_dir = os.path.join(scratch, "venv")
venv.create(env_dir, system_site_packages=True, with_pip=True)
python = os.path.join(env_dir, "bin", "python")
subprocess.check_call([python, "-m", "pip", "install", "--no-deps", "--no-index", wheel],
                      env=env, cwd=scratch)
check = r"""
import camproj, numpy as np, sys, os, subprocess, importlib.metadata as md
assert camproj.__file__.startswith(sys.prefix), camproj.__file__
cam = camproj.Camera.opencv(np.array([[500., 0, 320], [0, 500, 240], [0, 0, 1]]), size=(640, 480))
uv, depth, status = cam.project([[0.0, 0.0, 2.0], [0.1, 0.2, 1.0]], ctx=camproj.Context("cpu"))
assert np.allclose(uv, [[320, 240], [370, 340]]) and (status == camproj.Status.OK).all()
meta = md.metadata("camproj")
assert meta["Version"] == camproj.library_version, (meta["Version"], camproj.library_version)
assert "MIT" in (meta.get("License") or "") + " ".join(meta.get_all("Classifier") or []), meta
stub = open(os.path.join(os.path.dirname(camproj.__file__), "__init__.pyi")).read()
assert "@STATUS@" not in stub and '"brown_conrady"' in stub, "the installed stubs were not generated"
module = camproj._camproj.__file__
needed = subprocess.run(["ldd", module], capture_output=True, text=True, check=True).stdout
libs = {line.split()[0] for line in needed.splitlines() if line.strip()}
allowed = ("linux-vdso", "libc.so", "libm.so", "libgomp.so", "ld-linux", "/lib64/ld-linux")
extra = [lib for lib in libs if not lib.startswith(allowed)]
assert not extra, f"the module needs {extra}"
print("installed:", camproj.__file__)
"""
subprocess.check_call([python, "-c", check], env=env, cwd=scratch)
out = subprocess.run([python, "-m", "camproj"], env=env, cwd=scratch, capture_output=True,
                     text=True, check=True).stdout
assert out.startswith("camproj ") and "cpu backend" in out, out
print(out, end="")

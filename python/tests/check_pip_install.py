"""The README's promise that `pip install` works from the source tree with Debian's
packages only: a virtual environment (with the system's site packages, for numpy) gets
`pip install --no-build-isolation --no-deps --no-index <source>`, and the installed module
projects points. Exit 77 (a skip) where venv or pip is missing for this interpreter
(Debian: python3-venv, python3-pip).

Arguments: the source tree, a scratch folder."""
import os
import shutil
import subprocess
import sys
import venv

source, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
try:
    import ensurepip  # noqa: F401  (python3-venv brings it)
except ImportError:
    print("skipped: this Python has no ensurepip (python3-venv)")
    sys.exit(77)
env_dir = os.path.join(scratch, "venv")
venv.create(env_dir, system_site_packages=True, with_pip=True)
python = os.path.join(env_dir, "bin", "python")
env = dict(os.environ, PIP_NO_INPUT="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
env.pop("PYTHONPATH", None)
subprocess.check_call([python, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
                       "--no-index", source], env=env, cwd=scratch)
check = """
import camproj, numpy as np, sys, os
assert camproj.__file__.startswith(sys.prefix), camproj.__file__
cam = camproj.Camera.opencv(np.array([[500., 0, 320], [0, 500, 240], [0, 0, 1]]), size=(640, 480))
uv, depth, status = cam.project(np.array([[0.0, 0.0, 2.0], [0.1, 0.2, 1.0]]), ctx=camproj.Context("cpu"))
assert np.allclose(uv, [[320, 240], [370, 340]]) and (status == camproj.Status.OK).all()
stub = open(os.path.join(os.path.dirname(camproj.__file__), "__init__.pyi")).read()
assert "@STATUS@" not in stub and '"brown_conrady"' in stub, "the installed stubs were not generated"
print("installed:", camproj.__file__)
"""
subprocess.check_call([python, "-c", check], env=env, cwd=scratch)

"""The stubs against typed code: `mypy --strict` (Debian's mypy) passes on the README's
Python examples and on typed_usage.py, which calls every public function, and that file
runs on both backends. Skipped where mypy is not installed, which CI does not allow."""
import os
import re
import shutil
import subprocess
import sys

import pytest

import camproj
from conftest import SOURCE

HERE = os.path.dirname(__file__)


def readme_examples():
    text = open(os.path.join(SOURCE, "README.md")).read()
    section = text[text.index("\n## Python"):]
    section = section[:section.index("\n## ", 1)]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_typed_usage_runs(ctx):
    sys.path.insert(0, HERE)
    try:
        import typed_usage
    finally:
        sys.path.remove(HERE)
    assert typed_usage.use_everything(ctx.backend) > 90


def test_readme_examples_run():
    if not os.path.exists("/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml"):
        if os.environ.get("CAMPROJ_TEST_REQUIRE_SAMPLES") == "1":
            raise AssertionError("opencv-doc's samples are required")
        pytest.skip("opencv-doc is not installed")
    for code in readme_examples():
        exec(compile(code, "README.md", "exec"), {})


def test_mypy_strict_passes(tmp_path):
    if not shutil.which("mypy"):
        pytest.skip("mypy is not installed (Debian: mypy)")
    examples = readme_examples()
    assert examples, "the README's Python section has no example"
    files = [os.path.join(HERE, "typed_usage.py")]
    for i, code in enumerate(examples):
        path = tmp_path / f"readme_example_{i}.py"
        path.write_text(code)
        files.append(str(path))
    package_dir = os.path.dirname(os.path.dirname(camproj.__file__))
    env = dict(os.environ, MYPYPATH=package_dir)
    # Dask's packages import their public names without re-exporting them (no __all__), which
    # --strict refuses for every use of dask.array; their own names are what they document.
    config = tmp_path / "mypy.ini"
    config.write_text("[mypy]\n\n[mypy-dask.*]\nimplicit_reexport = True\n")
    result = subprocess.run(["mypy", "--strict", "--config-file", str(config), "--no-incremental",
                             "--cache-dir", str(tmp_path / "cache"), *files],
                            capture_output=True, text=True, env=env, cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr

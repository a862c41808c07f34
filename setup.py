"""Builds the Python module camproj for pip: the package's Python files from python/camproj
and the extension camproj._camproj, made by this project's CMake build (the C library
needs its SPIR-V kernels compiled by glslang, which only CMake knows how to drive), linked
with the static library so that the installed module is one file with no libcamproj.so
to find. The build needs what the library needs (Debian: cmake, libyaml-dev, and for the
Vulkan backend libvulkan-dev glslang-tools spirv-tools) and python3-dev; not OpenCV.

Environment: CAMPROJ_VULKAN=OFF builds without the Vulkan backend; CMAKE_BUILD_PARALLEL_LEVEL
the compile jobs (default: one per processor)."""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeExtension(Extension):
    def __init__(self):
        super().__init__("camproj._camproj", sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.join(os.path.abspath(self.build_temp), "cmake")
        os.makedirs(build, exist_ok=True)
        configure = [
            "cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
            "-DCAMPROJ_BUILD_TESTS=OFF", "-DCAMPROJ_BUILD_TOOLS=OFF", "-DCAMPROJ_PYTHON=ON",
            f"-DPython3_EXECUTABLE={sys.executable}",
            f"-DCAMPROJ_VULKAN={os.environ.get('CAMPROJ_VULKAN', 'ON')}",
        ]
        subprocess.check_call(configure)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        # The stubs' target builds the module, then its stubs from it (python/gen_stubs.py).
        subprocess.check_call(["cmake", "--build", build, "--target", "camproj_python_stubs",
                               "--parallel", jobs])
        built = os.path.join(build, "python", "camproj", os.path.basename(self.get_ext_fullpath(ext.name)))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)
        # The stubs the build generated from the module (python/gen_stubs.py).
        shutil.copyfile(os.path.join(os.path.dirname(built), "__init__.pyi"),
                        os.path.join(os.path.dirname(target), "__init__.pyi"))


setup(
    packages=["camproj"],
    package_dir={"": "python"},
    package_data={"camproj": ["py.typed", "__init__.pyi", "dask.pyi"]},
    ext_modules=[CMakeExtension()],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)

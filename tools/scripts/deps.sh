#!/bin/sh
# Installs Debian packages that are missing (run as root on Debian 12). Sourced by the
# quick-start scripts; `apt-get update` runs only when something has to be installed.
camproj_install_packages() {
    missing=""
    for pkg in "$@"; do
        if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
            missing="$missing $pkg"
        fi
    done
    if [ -n "$missing" ]; then
        echo "camproj: installing Debian packages:$missing"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        # shellcheck disable=SC2086
        apt-get install -y -qq --no-install-recommends $missing
    fi
}

# What building and testing camproj needs: the toolchain, Check and OpenCV (tests and
# tools; its contrib modules for cv::omnidir, the tests' reference of Mei's model), libjpeg (the tool checks JPEG files with it), the Vulkan headers and the shader compiler and validator (build), and Mesa's
# lavapipe with the Khronos validation layer (so that the GPU suite runs without a GPU);
# python3-dev for the Python module (python/) and GStreamer's headers for the plugin (gst/),
# which the build makes where they are found.
# shellcheck disable=SC2034
CAMPROJ_BUILD_PACKAGES="build-essential cmake pkg-config check libopencv-dev libopencv-contrib-dev libyaml-dev libjpeg-dev libvulkan-dev \
glslang-tools spirv-tools mesa-vulkan-drivers vulkan-validationlayers python3-dev \
libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev"
# What the checks of tools/run-tests.sh need beyond that: clang with LLVM's OpenMP, whose
# Archer tool lets ThreadSanitizer see OpenMP's synchronisation, and libFuzzer (in clang);
# Open3D for Debian's python3, the reference of the depth-image comparison
# (tests/open3d/test_open3d.py) and of the benchmark against project_to_depth_image; the
# Python suite's numpy, OpenCV (cv2) and pytest for that python3, venv, pip and setuptools
# for its wheel check, and mypy for its typing check (python/tests); gst-launch-1.0 and the
# plugins that decode the sample video and photographs for the element's tests (gst/tests);
# Dask and its distributed scheduler for camproj.dask's tests (python/tests/test_dask.py).
# shellcheck disable=SC2034
CAMPROJ_CHECK_PACKAGES="clang-14 libomp-14-dev python3-open3d python3-numpy python3-opencv python3-pytest \
python3-venv python3-pip python3-setuptools mypy \
gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-libav \
python3-dask python3-distributed"

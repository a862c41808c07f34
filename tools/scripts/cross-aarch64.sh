#!/bin/sh
# Cross-builds camproj for 64-bit Arm (aarch64) Linux and runs its smoke check there under
# qemu-aarch64: the library with the Vulkan backend, -Werror, and tests/cross/smoke.c,
# which requires the vectorised CPU paths (NEON at the aarch64 baseline) to give the generic
# loops' bytes. Installs what it needs (Debian 12, as root): the cross compiler, qemu-user
# and libyaml-dev:arm64 (adding the arm64 architecture to dpkg). The Check suites and the
# tool need OpenCV for arm64 and are not built here.
# Usage: tools/scripts/cross-aarch64.sh [BUILD_DIR]   (default build-aarch64)
set -eu
cd "$(dirname "$0")/../.."
. tools/scripts/deps.sh
build="${1:-build-aarch64}"
# shellcheck disable=SC2086
camproj_install_packages gcc-aarch64-linux-gnu g++-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user cmake pkg-config \
    libvulkan-dev glslang-tools spirv-tools
if ! dpkg-query -W -f='${Status}' libyaml-dev:arm64 2>/dev/null | grep -q "install ok installed"; then
    dpkg --add-architecture arm64
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libyaml-dev:arm64
fi
cmake -S . -B "$build" -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/aarch64-linux-gnu.cmake" \
      -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_WERROR=ON -DCAMPROJ_BUILD_TESTS=OFF \
      -DCAMPROJ_BUILD_TOOLS=OFF -DCAMPROJ_TEST_HOOKS=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)"
file -L "$build/src/libcamproj.so" | sed 's/^/camproj: /'
# ctest runs the smoke check through CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64), with
# one thread: under qemu-aarch64 7.2 any OpenMP team of two hangs in libgomp's barriers
# (a five-line OpenMP loop does too), which is the emulator's, not camproj's.
(cd "$build" && CAMPROJ_SMOKE_THREADS=1 ctest --output-on-failure -R cpu_smoke -V | grep -E "camproj|smoke|tests passed|Failed")

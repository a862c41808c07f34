#!/bin/sh
# Quick start, command 1: installs what it needs, builds camproj, and runs the example on
# the chessboard calibration shipped by Debian's opencv-doc package.
set -eu
cd "$(dirname "$0")/.."
. tools/scripts/deps.sh
# shellcheck disable=SC2086
camproj_install_packages $CAMPROJ_BUILD_PACKAGES opencv-doc
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_BUILD_TESTS=OFF >/dev/null
cmake --build build --parallel "$(nproc)" --target camproj_example
./build/tools/camproj_example /usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml

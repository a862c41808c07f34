#!/bin/sh
# Quick start, command 2 (and what CI runs): installs what it needs, builds camproj with
# warnings as errors, and runs the whole test suite; then again under AddressSanitizer and
# UndefinedBehaviorSanitizer.
set -eu
cd "$(dirname "$0")/.."
. tools/scripts/deps.sh
# shellcheck disable=SC2086
camproj_install_packages $CAMPROJ_BUILD_PACKAGES opencv-doc
jobs="$(nproc)"
# The Vulkan suite may skip only where no Vulkan device exists; here lavapipe is installed,
# so a skip would hide a broken driver set-up: make it a failure.
export CAMPROJ_TEST_REQUIRE_VULKAN=1
# The photograph tests read opencv-doc's chessboard views: installed above, so required.
export CAMPROJ_TEST_REQUIRE_SAMPLES=1

echo "== release build, -Werror"
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_WERROR=ON -DCAMPROJ_BUILD_TOOLS=ON >/dev/null
cmake --build build-test --parallel "$jobs"
(cd build-test && ctest --output-on-failure --parallel "$jobs")
# Show in the log that the GPU suite really ran, and on what.
grep -h "test_vulkan: running on\|vulkan device:\|Checks:" \
    build-test/Testing/Temporary/LastTest.log || true

echo "== sanitizer build (address, undefined)"
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAMPROJ_WERROR=ON \
      -DCAMPROJ_SANITIZE=ON -DCAMPROJ_BUILD_TOOLS=ON >/dev/null
cmake --build build-sanitize --parallel "$jobs"
# OpenMP's runtime keeps its thread pool alive at exit; that is not a leak of camproj's.
# The tool runs here too (its timing benchmark does not: sanitizers make it meaningless).
(cd build-sanitize && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --output-on-failure --parallel "$jobs" --label-exclude install --exclude-regex cli_bench)
echo "camproj: all tests passed"

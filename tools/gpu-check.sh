#!/bin/sh
# One step on a machine with a real GPU: builds camproj (Release), lists the Vulkan devices,
# runs the GPU suites under the Khronos validation layer (every suite must end with zero
# validation errors) on the device the library picks (a discrete GPU first; set
# CAMPROJ_VULKAN_DEVICE to an index or a name to choose), then the benchmarks with --json.
#
#   tools/gpu-check.sh [OUTDIR]      (default: build-gpu/results)
#
# OUTDIR receives devices.txt, tests.log, bench-projection-f32.json,
# bench-projection-f64.json, bench-undistortion.json (one JSON object per line, as
# `camproj bench --json` prints) and summary.txt. As root on Debian it installs the packages
# it needs first (CAMPROJ_GPU_CHECK_INSTALL=0 skips that); elsewhere they must be there.
# CAMPROJ_GPU_CHECK_BENCH=0 skips the benchmarks, CAMPROJ_GPU_CHECK_QUICK=1 makes them
# smoke runs (--quick), CAMPROJ_GPU_CHECK_BUILD names another build folder (default
# build-gpu). Exit status: that of the tests, or of the first step that failed.
set -eu
cd "$(dirname "$0")/.."
build="${CAMPROJ_GPU_CHECK_BUILD:-build-gpu}"
out="${1:-$build/results}"
mkdir -p "$out"
jobs="$(nproc)"

if [ "${CAMPROJ_GPU_CHECK_INSTALL:-1}" != 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    . tools/scripts/deps.sh
    # vulkan-tools for vulkaninfo; lavapipe comes along, and the library prefers a real GPU.
    # shellcheck disable=SC2086
    camproj_install_packages $CAMPROJ_BUILD_PACKAGES vulkan-tools
fi

echo "== build (Release)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_BUILD_TOOLS=ON -DCAMPROJ_TEST_HOOKS=ON >/dev/null
cmake --build "$build" --parallel "$jobs" >/dev/null

echo "== Vulkan devices"
{
    if command -v vulkaninfo >/dev/null; then
        vulkaninfo --summary 2>&1 || true
    else
        echo "(vulkaninfo not installed)"
    fi
    echo
    "$build/tools/camproj" info 2>&1 || true
} | tee "$out/devices.txt"

echo "== GPU suites under the validation layer"
# The suites enable the layer themselves and fail on any validation error;
# CAMPROJ_TEST_REQUIRE_VULKAN=1 makes a missing device or layer a failure, not a skip.
status=0
fail() { [ "$status" != 0 ] || status=1; }
(cd "$build" && CAMPROJ_TEST_REQUIRE_VULKAN=1 ctest --output-on-failure --parallel "$jobs" \
    --label-regex gpu) >"$out/tests.log" 2>&1 || status=$?
grep -h "test_vulkan: running on" "$build/Testing/Temporary/LastTest.log" | sort -u |
    tee "$out/tested-device.txt" || true
tail -n 5 "$out/tests.log"

if [ "${CAMPROJ_GPU_CHECK_BENCH:-1}" != 0 ]; then
    quick=""
    [ "${CAMPROJ_GPU_CHECK_QUICK:-0}" != 0 ] && quick="--quick"
    echo "== benchmarks (--json)"
    # Each line of a table is also on standard error, kept beside the JSON.
    "$build/tools/camproj" bench projection --float32 --json $quick \
        >"$out/bench-projection-f32.json" 2>"$out/bench-projection-f32.txt" || fail
    "$build/tools/camproj" bench projection --json $quick \
        >"$out/bench-projection-f64.json" 2>"$out/bench-projection-f64.txt" || fail
    "$build/tools/camproj" bench undistortion --json $quick \
        >"$out/bench-undistortion.json" 2>"$out/bench-undistortion.txt" || fail
    grep -h "vulkan" "$out"/bench-*.json | head -n 40 || true
fi

{
    echo "camproj GPU check, $(date -u +%Y-%m-%dT%H:%M:%SZ), $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
    cat "$out/tested-device.txt" 2>/dev/null || true
    tail -n 3 "$out/tests.log"
    echo "exit status: $status"
} >"$out/summary.txt"
cat "$out/summary.txt"
exit "$status"

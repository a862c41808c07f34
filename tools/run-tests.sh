#!/bin/sh
# Quick start, command 2 (and what CI runs): installs what it needs, builds camproj with
# warnings as errors, and runs the whole test suite (the Python module's pytest suite and
# its pip install among them); again without the Vulkan backend (with
# the Vulkan headers made unusable, to prove that build needs none); again under
# AddressSanitizer and UndefinedBehaviorSanitizer; the concurrency suite and the suites of
# the parallel CPU loops and multi-view colouring under ThreadSanitizer; and every fuzz target for 15 s (set
# CAMPROJ_FUZZ_SECONDS to change it, 0 to skip). Each stage says how long it took: CI's
# budget is 30 minutes on two cores. A test that reports a skip fails the run
# unless CAMPROJ_TEST_EXPECTED_SKIPS (an extended regular expression over CTest's test
# names) expects it: CI expects none.
set -eu
cd "$(dirname "$0")/.."
. tools/scripts/deps.sh
# shellcheck disable=SC2086
camproj_install_packages $CAMPROJ_BUILD_PACKAGES $CAMPROJ_CHECK_PACKAGES opencv-doc
jobs="$(nproc)"
# The Vulkan suites may skip only where no Vulkan device exists; here lavapipe is installed,
# so a skip would hide a broken driver set-up: make it a failure.
export CAMPROJ_TEST_REQUIRE_VULKAN=1
# The photograph tests read opencv-doc's chessboard views: installed above, so required.
export CAMPROJ_TEST_REQUIRE_SAMPLES=1
# camproj.dask's suite needs Dask, installed above: a missing one fails instead of skipping.
export CAMPROJ_TEST_REQUIRE_DASK=1

# Starts a stage: prints how long the one before took, then the new one's name (none at
# the end: the total instead).
run_started=$(date +%s)
stage_name=""
stage() {
    now=$(date +%s)
    if [ -n "$stage_name" ]; then
        echo "camproj: $stage_name: $((now - stage_started)) s"
    fi
    stage_name="$1"
    stage_started=$now
    if [ -n "$1" ]; then
        echo "== $1"
    else
        echo "camproj: all stages: $((now - run_started)) s"
    fi
}

# Runs ctest in build folder $1 with the remaining arguments, then fails on any skip that
# CAMPROJ_TEST_EXPECTED_SKIPS does not name.
run_ctest() {
    dir="$1"
    shift
    # ctest's own exit status survives the pipe through a file (|| keeps set -e from
    # ending the group before it is written).
    { rc=0; (cd "$dir" && ctest --output-on-failure --parallel "$jobs" "$@") || rc=$?; echo "$rc" >"$dir/ctest.rc"; } |
        tee "$dir/ctest.out"
    [ "$(cat "$dir/ctest.rc")" = 0 ] || exit 1
    skipped=$(sed -n 's/^ *[0-9]*\/[0-9]* Test *#[0-9]*: \([^ ]*\) .*\*\*\*Skipped.*/\1/p' "$dir/ctest.out")
    unexpected=""
    for name in $skipped; do
        if [ -z "${CAMPROJ_TEST_EXPECTED_SKIPS:-}" ] ||
            ! echo "$name" | grep -Eqx "$CAMPROJ_TEST_EXPECTED_SKIPS"; then
            unexpected="$unexpected $name"
        fi
    done
    if [ -n "$unexpected" ]; then
        echo "camproj: tests skipped that were expected to run:$unexpected" >&2
        grep -h "SKIPPED\|skipped" "$dir/Testing/Temporary/LastTest.log" >&2 || true
        exit 1
    fi
}

stage "release build, -Werror"
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_WERROR=ON -DCAMPROJ_BUILD_TOOLS=ON \
      -DCAMPROJ_TEST_HOOKS=ON >/dev/null
cmake --build build-test --parallel "$jobs"
run_ctest build-test
# Show in the log that the GPU suites really ran, and on what.
grep -h "test_vulkan: running on\|vulkan device:\|Checks:" \
    build-test/Testing/Temporary/LastTest.log || true

stage "build without the Vulkan backend (-DCAMPROJ_VULKAN=OFF), -Werror"
# A <vulkan/vulkan.h> that stops the compiler, first on the include path: any file of this
# build that still included the Vulkan headers would fail here.
poison=build-novulkan/poisoned-include
mkdir -p "$poison/vulkan"
echo '#error "a build without the Vulkan backend must not need the Vulkan headers"' \
    >"$poison/vulkan/vulkan.h"
cmake -S . -B build-novulkan -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_WERROR=ON \
      -DCAMPROJ_VULKAN=OFF -DCAMPROJ_BUILD_TOOLS=ON -DCAMPROJ_TEST_HOOKS=ON \
      "-DCMAKE_C_FLAGS=-I$PWD/$poison" "-DCMAKE_CXX_FLAGS=-I$PWD/$poison" >/dev/null
cmake --build build-novulkan --parallel "$jobs"
# The CPU suites (test_context checks what a build without Vulkan answers) and the
# installed package; the tool's tests compare against the Vulkan backend, so not here, and
# the GStreamer element's run the same CPU path as in the release build (they are built,
# so the element is known to compile without the backend).
run_ctest build-novulkan --label-regex "cpu|install|fuzz" --label-exclude gstreamer

stage "sanitizer build (address, undefined)"
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAMPROJ_WERROR=ON \
      -DCAMPROJ_SANITIZE=ON -DCAMPROJ_BUILD_TOOLS=ON -DCAMPROJ_TEST_HOOKS=ON >/dev/null
cmake --build build-sanitize --parallel "$jobs"
# OpenMP's runtime keeps its thread pool alive at exit; that is not a leak of camproj's.
# The tool runs here too (its timing benchmark does not: sanitizers make it meaningless).
(
    export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
    # Mesa's lavapipe keeps one-time state, allocated under vkEnumeratePhysicalDevices, in a
    # static of the driver; when vkDestroyInstance unloads the driver, LeakSanitizer no longer
    # sees that static and reports the block as a leak of "<unknown module>". Preloading the
    # driver keeps it mapped to the end, so the leak check still covers all that camproj and
    # the tests allocate. ASan's runtime then is not first in the list, which it accepts
    # when told (tests/CMakeLists.txt tells it too where a test sets ASAN_OPTIONS itself).
    # Why not a suppression: docs/decisions/0001-sanitizer-run-preloads-lavapipe.md.
    lvp=$(sed -n 's/.*"library_path": *"\([^"]*\)".*/\1/p' /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -n 1)
    if [ -n "$lvp" ] && [ -e "$lvp" ]; then
        LD_PRELOAD="$lvp"
        ASAN_OPTIONS="$ASAN_OPTIONS:verify_asan_link_order=0"
        export LD_PRELOAD
    fi
    run_ctest build-sanitize --label-exclude install --exclude-regex cli_bench
)
stage "ThreadSanitizer build (clang, LLVM's OpenMP with its Archer tool)"
# Every report fails the test (ThreadSanitizer's exit code 66). tests/tsan.supp says what is
# left out: only what the uninstrumented OpenMP runtime, lavapipe and the Vulkan loader do.
CC=clang-14 CXX=clang++-14 cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCAMPROJ_WERROR=ON -DCAMPROJ_SANITIZE_THREAD=ON -DCAMPROJ_BUILD_TOOLS=OFF \
      -DCAMPROJ_TEST_HOOKS=ON >/dev/null
tsan_suites="concurrency context points remap undistorter color_accumulator"
# shellcheck disable=SC2046
cmake --build build-tsan --parallel "$jobs" --target $(printf 'test_%s ' $tsan_suites)
(
    export OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so
    export TSAN_OPTIONS="ignore_noninstrumented_modules=1 suppressions=$PWD/tests/tsan.supp"
    # ThreadSanitizer runs the suites 5-15 times slower: Check's per-test limits with it.
    export CK_TIMEOUT_MULTIPLIER=10
    run_ctest build-tsan --tests-regex "^($(echo $tsan_suites | tr ' ' '|'))\$"
)

if [ "${CAMPROJ_FUZZ_SECONDS:-15}" != 0 ]; then
    stage "fuzzing, ${CAMPROJ_FUZZ_SECONDS:-15} s per target (libFuzzer, ASan, UBSan)"
    ./tools/scripts/run-fuzzers.sh "${CAMPROJ_FUZZ_SECONDS:-15}"
fi
stage ""
echo "camproj: all tests passed"

#!/bin/sh
# Builds the libFuzzer targets (clang, AddressSanitizer, UndefinedBehaviorSanitizer) and
# fuzzes each for a bounded time, starting from its regression corpus, two at a time:
#   tools/scripts/run-fuzzers.sh [SECONDS]      (default 30 s per target; CI passes 15)
# Fails when any target finds a crash, a leak, a timeout or an out-of-memory; the input
# that did it is kept in build-fuzz/artifacts/ and printed. New inputs go to a scratch
# corpus in build-fuzz, never into the repository's corpus.
set -eu
cd "$(dirname "$0")/../.."
seconds="${1:-30}"
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCAMPROJ_FUZZ=ON -DCAMPROJ_VULKAN=OFF >/dev/null
cmake --build build-fuzz --parallel "$(nproc)"
mkdir -p build-fuzz/artifacts
fuzz_one() {
    target="$1"
    dict=""
    case "$target" in calibration_* | rig_*) dict="-dict=tests/fuzz/calibration.dict" ;; esac
    rm -rf "build-fuzz/corpus-$target"
    mkdir -p "build-fuzz/corpus-$target"
    # shellcheck disable=SC2086
    if build-fuzz/tests/fuzz/fuzz_"$target" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 $dict \
        -artifact_prefix="build-fuzz/artifacts/$target-" \
        "build-fuzz/corpus-$target" "tests/fuzz/corpus/$target" \
        >"build-fuzz/fuzz-$target.log" 2>&1; then
        echo "fuzz $target: $(grep -h 'stat::number_of_executed_units' "build-fuzz/fuzz-$target.log" |
            sed 's/.*: *//') executions in ${seconds} s, nothing found"
    else
        echo "fuzz $target: FAILED" >&2
        tail -40 "build-fuzz/fuzz-$target.log" >&2
        return 1
    fi
}
failed=0
set -- calibration_opencv calibration_ros calibration_colmap calibration_auto rig_kalibr rig_basalt \
    posed_images points
while [ $# -gt 0 ]; do
    fuzz_one "$1" & first=$!
    second=""
    if [ $# -gt 1 ]; then fuzz_one "$2" & second=$!; fi
    wait "$first" || failed=1
    if [ -n "$second" ]; then wait "$second" || failed=1; fi
    shift
    [ $# -gt 0 ] && shift
done
exit "$failed"

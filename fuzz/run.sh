#!/bin/sh
# Builds the libFuzzer targets with clang-14 (a CMake build of its own, apart
# from the GCC build) and runs each: first over fuzz/regressions/ (every input
# that once failed must now run clean), then for SECONDS from a seed corpus of
# the built-in scenes and tests/data. New corpus entries go to BUILD/corpus/,
# findings to BUILD/artifacts/. Exit 0 only if nothing was found.
#   sh fuzz/run.sh [BUILD] [SECONDS]      (make fuzz: build-fuzz, FUZZ_SECONDS=120)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-fuzz}
seconds=${2:-120}
jobs=${JOBS:-2}

CC=clang-14 CXX=clang++-14 cmake -S "$root/fuzz" -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$jobs"
mkdir -p "$build/corpus/scene" "$build/corpus/obj" "$build/artifacts"

options="-timeout=10 -rss_limit_mb=2048 -print_final_stats=1"
status=0
for target in scene obj; do
  regressions="$root/fuzz/regressions/$target"
  if [ -n "$(ls -A "$regressions" 2>/dev/null)" ]; then
    echo "fuzz_$target: the regression inputs in fuzz/regressions/$target"
    # shellcheck disable=SC2086
    "$build/fuzz_$target" $options "$regressions"/* || status=1
  fi
  case $target in
    scene) seeds="$root/scenes $root/tests/data/scenes $root/tests/data/malformed" ;;
    obj) seeds="$root/tests/data/meshes" ;;
  esac
  echo "fuzz_$target: ${seconds} s from the seeds in $seeds"
  # shellcheck disable=SC2086
  "$build/fuzz_$target" $options -max_total_time="$seconds" \
    -artifact_prefix="$build/artifacts/$target-" "$build/corpus/$target" $seeds || status=1
done
[ "$status" = 0 ] && echo "fuzz: no findings" || echo "fuzz: findings in $build/artifacts (see above)"
exit "$status"

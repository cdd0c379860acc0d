#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite twice: the release build, and
# a build with AddressSanitizer + UndefinedBehaviorSanitizer; then the tests that run on threads
# (ctest label "threads") under ThreadSanitizer. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
# The reference implementation (three.js) and the Khronos glTF validator come from npm, pinned by
# tests/reference/package-lock.json (skipped while the repository has no lock file). npm writes
# node_modules/.package-lock.json last, so it marks a complete install that matches the lock.
ref=tests/reference
if [ -f "$ref/package-lock.json" ]; then
  if [ ! -f "$ref/node_modules/.package-lock.json" ] ||
     [ "$ref/package-lock.json" -nt "$ref/node_modules/.package-lock.json" ]; then
    npm ci --prefix "$ref" --no-audit --no-fund --loglevel=error
  fi
fi
SWEEPSKIN_BUILD_DIR=build-sanitize \
  SWEEPSKIN_CMAKE_ARGS="-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWEEPSKIN_SANITIZE=ON -DSWEEPSKIN_BUILD_BENCH=OFF" \
  scripts/setup.sh
# The libraries and the threaded tests only (CMakeLists.txt), no GL: none of them draws.
SWEEPSKIN_BUILD_DIR=build-tsan \
  SWEEPSKIN_CMAKE_ARGS="-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWEEPSKIN_TSAN=ON -DSWEEPSKIN_BUILD_GPU=OFF" \
  scripts/setup.sh

jobs=$(nproc)
echo "== release build"
ctest --test-dir build --output-on-failure -j"$jobs"
echo "== address + undefined-behavior sanitizers"
# Tests that draw preload Mesa's driver (tests/CMakeLists.txt), so ASan's runtime is not first.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:verify_asan_link_order=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs"
echo "== thread sanitizer (the tests on threads)"
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  ctest --test-dir build-tsan --output-on-failure -j"$jobs" -L threads
echo "== fuzzing (every target briefly, from its corpus and regression inputs)"
SWEEPSKIN_FUZZ_SEED=${SWEEPSKIN_FUZZ_SEED:-1} SWEEPSKIN_FUZZ_RUNS=${SWEEPSKIN_FUZZ_RUNS:-10000} \
  scripts/fuzz.sh "${SWEEPSKIN_FUZZ_SECONDS:-60}"

#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run): installs what is missing, then
#   1. Release build (tests and benchmarks) in build/, every CTest test (all labels);
#   2. address + undefined-behaviour sanitizer build in build/sanitize, the unit and CLI tests;
#   3. install to build/install and build and run examples/consumer against the installed
#      package (find_package(tendril)).
# A failed build stops the script; failed tests are reported and the later stages still run.
# Exits non-zero when any stage failed. TENDRIL_JOBS sets the parallelism (default: all cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD
jobs=${TENDRIL_JOBS:-$(nproc)}
start=$SECONDS

failed=()

stage() {
  echo
  echo "==== $* ($((SECONDS - start)) s)"
}

stage "setup"
bash scripts/setup.sh

launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

stage "release build"
# The report front-end is required here (setup.sh installed node and npm; the build runs
# `npm ci`): a missing npm fails the build instead of dropping the bundle and the browser test.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DTENDRIL_BUILD_TESTS=ON \
  -DTENDRIL_BUILD_BENCHMARKS=ON -DTENDRIL_SANITIZE=OFF -DTENDRIL_REPORT_WEB=ON "${launcher[@]}"
cmake --build build --parallel "$jobs"

stage "release tests"
ctest --test-dir build --output-on-failure --no-tests=error --parallel "$jobs" ||
  failed+=("release tests")

stage "sanitizer build (address, undefined)"
# -O1, as the sanitizers' documentation recommends: quicker to build, still fast enough to run.
# GCC 12 gives false -Wmaybe-uninitialized warnings inside <regex> and <functional> with the
# sanitizers at -O1; they would be errors under -Werror.
cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG -Wno-maybe-uninitialized" \
  -DTENDRIL_SANITIZE=ON -DTENDRIL_BUILD_TESTS=ON -DTENDRIL_BUILD_BENCHMARKS=OFF "${launcher[@]}"
cmake --build build/sanitize --parallel "$jobs"

stage "sanitizer tests (unit, cli)"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir build/sanitize --output-on-failure --no-tests=error --parallel "$jobs" \
  -L '^(unit|cli)$' || failed+=("sanitizer tests")

stage "install and consumer project"
rm -rf build/install build/consumer
cmake --install build --prefix "$root/build/install" >/dev/null
cmake -S examples/consumer -B build/consumer -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$root/build/install"
cmake --build build/consumer --parallel "$jobs"
build/consumer/tendril_consumer || failed+=("consumer")

if ((${#failed[@]} > 0)); then
  stage "FAILED: ${failed[*]}"
  exit 1
fi
stage "all stages passed"

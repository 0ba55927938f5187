#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: install what is
# missing, check the formatting, build with warnings as errors and run every
# test, then build again with AddressSanitizer + UBSan and run them again.
# Usage: scripts/test.sh [--fast]   (--fast skips the sanitizer build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
fast=0
[ "${1:-}" = "--fast" ] && fast=1

scripts/install-deps.sh

# The MovingAI maps the tests use ship in data/movingai; the tests find them
# through PSHIELD_MAP_PATH, which CTest sets from PSHIELD_TEST_MAP_PATH.
# RapidCheck draws a fresh seed per run unless told; CI pins one (a failing
# property prints the seed that reproduces it).
export RC_PARAMS="${RC_PARAMS:-seed=20261214 max_success=300}"
jobs=$(nproc)

echo "== format check"
files=$(git ls-files '*.cpp' '*.hpp')
if [ -n "$files" ]; then
  # shellcheck disable=SC2086
  clang-format --dry-run --Werror $files
fi

run_suite() {
  local dir=$1
  shift
  echo "== build $dir ($*)"
  cmake -S . -B "$dir" -G Ninja -DPSHIELD_WERROR=ON -DPSHIELD_TEST_MAP_PATH="$root/data/movingai" "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
  echo "== test $dir"
  # Label long: the docs' commands too long for the suite (the full sweeps
  # and fleets, docs.commands_long.*); `ctest -L long` runs them.
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" --timeout 600 -LE long
}

run_suite build-test -DCMAKE_BUILD_TYPE=Release
if [ "$fast" -eq 0 ]; then
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # Any test may draw a PNG with text, and fontconfig (through librsvg and
  # pango) frees nothing at exit: tests/lsan.supp says so, for every test.
  export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp"
  # An AddressSanitizer extension cannot be loaded into an uninstrumented
  # python: the Python module is built and tested by the Release build only.
  run_suite build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPSHIELD_SANITIZE=ON -DPSHIELD_BUILD_BENCH=OFF \
    -DPSHIELD_BUILD_PYTHON=OFF
fi
echo "== all tests passed"

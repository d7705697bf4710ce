#!/usr/bin/env bash
# Sets up, builds and runs rangemap's whole test suite, twice: a Release build with warnings as
# errors, then an AddressSanitizer + UndefinedBehaviorSanitizer build. Usable on a fresh machine.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"

scripts/install-deps.sh

echo "== Release build (-Wall -Wextra -Werror) =="
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DRANGEMAP_WERROR=ON
cmake --build build/release -j "$jobs"
ctest --test-dir build/release -j "$jobs" --output-on-failure

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build =="
cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRANGEMAP_WERROR=ON \
      -DRANGEMAP_SANITIZE=ON -DRANGEMAP_BUILD_BENCH=OFF
cmake --build build/sanitize -j "$jobs"
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ctest --test-dir build/sanitize -j "$jobs" --output-on-failure

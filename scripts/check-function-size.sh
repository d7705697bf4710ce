#!/usr/bin/env bash
# Fails when a function of the libraries, apps or Python bindings is longer than 60 lines (clang-tidy's
# readability-function-size), or when clang cannot parse a source file. Run by scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"
# Older exceptions, to shrink and never to grow: a table of command-line options, an AVX-512
# kernel kept in one piece for its register allocation.
allowed='Cli\.cpp:[0-9:]+ warning: function .parseCommandLine.|RayStartsAvx512\.cpp:[0-9:]+ warning: function .startRaysAvx512.'
# clang parses the sources in unity batches of 8, as the instrumented builds compile them (the
# heavy headers once per batch: a minute instead of three); the functions of the batched .cpp
# files are checked through the header filter, and sources kept out of batches on their own.
dirs='(core|files|observation|maps|integration|apps|python)'
cmake -S . -B build/tidy -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
      -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 -DRANGEMAP_BUILD_TESTS=OFF -DRANGEMAP_BUILD_BENCH=OFF >/dev/null
report="$(run-clang-tidy -p build/tidy -j "$jobs" -quiet -checks='-*,readability-function-size' \
          -header-filter="$PWD/$dirs/.*\.cpp$" \
          -config='{CheckOptions: [{key: readability-function-size.LineThreshold, value: 60}]}' \
          "$PWD/($dirs/|build/tidy/$dirs/.*/Unity/)" 2>/dev/null |
          sed 's/\x1b\[[0-9;]*m//g' | grep -E '(warning|error):' | sort -u || true)"
offending="$(printf '%s\n' "$report" | grep -v -E "$allowed" | grep -E '(warning|error):' || true)"
if [ -n "$offending" ]; then
  printf 'check-function-size: functions over 60 lines or files clang cannot parse:\n%s\n' "$offending"
  exit 1
fi
echo "check-function-size: every function within 60 lines ($(printf '%s\n' "$report" | grep -c -E 'warning:' || true) listed exceptions)"

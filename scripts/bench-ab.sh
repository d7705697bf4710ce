#!/usr/bin/env bash
# Same-session A/B of two builds' benchmarks, for changes that must not change speed: runs each
# named benchmark binary of build A, then of build B (5 repetitions, medians), and prints a
# Markdown table of both medians and B/A per row. Both builds must be Release.
#   scripts/bench-ab.sh OLD/build NEW/build/release bench_octree bench_voxel_map > ab.md
set -euo pipefail
a="$1"; b="$2"; shift 2
out="$(mktemp -d)"
for bench in "$@"; do
  for side in a b; do
    dir="$a"; [ "$side" = b ] && dir="$b"
    "$dir/bench/$bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
      --benchmark_out="$out/${bench}_$side.json" --benchmark_out_format=json >/dev/null
  done
done
python3 - "$out" "$a" "$b" "$@" <<'PY'
import json, sys
out, a, b, benches = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
print(f"A = {a}, B = {b}; medians of 5 repetitions, real time in ms\n")
print("| benchmark | A | B | B/A |\n|---|---|---|---|")
for bench in benches:
    rows = {}
    for side in "ab":
        for x in json.load(open(f"{out}/{bench}_{side}.json"))["benchmarks"]:
            if x.get("aggregate_name") == "median":
                scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[x["time_unit"]]
                rows.setdefault(x["run_name"], {})[side] = x["real_time"] * scale
    for name, v in rows.items():
        if "a" in v and "b" in v:
            print(f"| {name} | {v['a']:.3f} | {v['b']:.3f} | {v['b'] / v['a']:.2f} |")
        else:
            print(f"| {name} | {v.get('a', float('nan')):.3f} | {v.get('b', float('nan')):.3f} | only in {'A' if 'a' in v else 'B'} |")
PY
rm -rf "$out"

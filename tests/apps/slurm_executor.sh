#!/usr/bin/env bash
# map-build --executor slurm on a one-node Slurm cluster of this machine (scripts/slurm-cluster.sh):
# a small synthetic city mapped through Slurm equals the one-process map byte for byte; a tile
# task killed (cancelled) makes the run fail naming that task and leaves the outputs alone; the
# same command run again builds only what is missing and gives the same bytes.
# Usage: slurm_executor.sh MAP_BUILD SYNTH_CITY. Exit 77 (skipped) without root or Slurm.
set -euo pipefail
map_build=$1 synth_city=$2
scripts=$(cd "$(dirname "$0")/../../scripts" && pwd)

if [[ $(id -u) -ne 0 ]] || ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null; then
  echo "SKIPPED: the Slurm executor test needs root and Debian's slurmctld, slurmd and slurm-client (scripts/install-deps.sh)"
  exit 77
fi

work=$(mktemp -d)
trap '"$scripts/slurm-cluster.sh" stop "$work/cluster"; rm -rf "$work"' EXIT
"$scripts/slurm-cluster.sh" start "$work/cluster"
export SLURM_CONF=$work/cluster/slurm.conf

"$synth_city" "$work/city" --scans 12 --blocks 2 --azimuth-steps 512
seq=$work/city/sequences/00
opts=(--resolution 0.1 --max-range 40 -q)
"$map_build" "$seq" "${opts[@]}" -o "$work/one.bt" -o "$work/one.ot"

echo "== the city through Slurm: 4 tile tasks, 2 at a time"
"$map_build" "$seq" "${opts[@]}" -o "$work/s.bt" -o "$work/s.ot" --executor slurm --tile-depth 9 --groups 4 --max-parallel 2
cmp "$work/one.bt" "$work/s.bt"
cmp "$work/one.ot" "$work/s.ot"
[[ ! -e "$work/s.bt.tiles" ]] || { echo "FAIL: the plan folder outlived a successful run"; exit 1; }

echo "== one tile task killed: the run fails naming it, the outputs stay as they were"
rm -f "$work/s.bt" "$work/s.ot"
plan=$work/plan
run_tiled() {
  "$map_build" "$seq" "${opts[@]}" -o "$work/s.bt" -o "$work/s.ot" --executor slurm --tile-depth 9 --groups 4 --plan-dir "$plan" "$@"
}
# Submitted on hold, so that the task is killed before it can run, whatever the machine's speed.
run_tiled --sbatch=--hold > "$work/killed.log" 2>&1 &
runner=$!
for _ in $(seq 200); do
  [[ $(squeue -h -o %j | grep -c map-build) -eq 3 ]] && break
  sleep 0.1
done
array=$(squeue -h -n map-build-tile -o %F | head -1)
scancel "${array}_2"
for id in $(squeue -h -o %A); do scontrol release "$id" 2>/dev/null || true; done
status=0
wait "$runner" || status=$?
cat "$work/killed.log"
[[ $status -eq 1 ]] || { echo "FAIL: a run with a killed task exited $status, not 1"; exit 1; }
grep -q "tile task ${array}_2 failed" "$work/killed.log" || { echo "FAIL: the killed task is not named"; exit 1; }
[[ ! -e "$work/s.bt" && ! -e "$work/s.ot" ]] || { echo "FAIL: an output appeared after a failed run"; exit 1; }

echo "== the same command again: only the killed task's tiles are built"
run_tiled > "$work/again.log" 2>&1 || { cat "$work/again.log"; exit 1; }
cmp "$work/one.bt" "$work/s.bt"
cmp "$work/one.ot" "$work/s.ot"
echo "slurm executor: PASSED"

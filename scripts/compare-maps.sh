#!/usr/bin/env bash
# Writes the maps a map-build binary makes of the shared recorded data (TUM at 2 and 5 cm, with
# and without max range, OctoMap-exact, the range model, KITTI) into a folder, so that two builds
# can be compared byte for byte after a change that must not alter behaviour:
#   scripts/compare-maps.sh OLD/map-build /tmp/old; scripts/compare-maps.sh NEW/map-build /tmp/new
#   diff -r /tmp/old /tmp/new
set -euo pipefail
bin="$1"; out="$2"
shared="$(cd "$(dirname "$0")/.." && pwd)/../shared/data"
[ -d "$shared" ] || { echo "compare-maps: $shared not found"; exit 1; }
mkdir -p "$out"
tum="$shared/tum_rgbd_fr1_rpy"
kitti="$shared/kitti_odometry_00_excerpt/sequences/00"
kitti_poses="$shared/kitti_odometry_00_excerpt/poses/00.txt"
run() { local name="$1"; shift; "$bin" "$@" --quiet --stats "$out/$name.json" >/dev/null; }
run tum5 "$tum" --count 30 -o "$out/tum5.bt" -o "$out/tum5.pcd" -o "$out/tum5.ply" --resolution 0.05
run tum2 "$tum" --count 30 -o "$out/tum2.bt" --resolution 0.02
run tum5_range "$tum" --count 30 -o "$out/tum5_range.bt" --resolution 0.05 --max-range 2.0
run tum5_exact "$tum" --count 30 -o "$out/tum5_exact.bt" -o "$out/tum5_exact.ot" --resolution 0.05 --octomap-exact
run tum5_exact_range "$tum" --count 30 -o "$out/tum5_exact_range.bt" --resolution 0.05 --octomap-exact --max-range 2.0
run tum5_colour "$tum" --count 20 -o "$out/tum5_colour.ot" --resolution 0.05 --colour --octomap-exact
run tum5_model "$tum" --count 20 -o "$out/tum5_model.bt" --resolution 0.05 --sensor-model range
run tum5_nodisc "$tum" --count 10 -o "$out/tum5_nodisc.bt" --resolution 0.05 --discretize false
run kitti "$kitti" --poses "$kitti_poses" -o "$out/kitti.bt" --resolution 0.1 --max-range 50
run kitti_exact "$kitti" --poses "$kitti_poses" --count 1 -o "$out/kitti_exact.bt" --resolution 0.2 --octomap-exact
# The statistics hold timings: keep only what a map is made of.
for f in "$out"/*.json; do
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k,None) for k in ('seconds','frames_per_second','timing','elapsed_seconds')]; s=json.dumps(d,sort_keys=True,indent=1).replace(sys.argv[2],'OUT'); open(sys.argv[1],'w').write(s)" "$f" "$out"
done
echo "compare-maps: wrote $(ls "$out" | wc -l) files to $out"

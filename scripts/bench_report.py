#!/usr/bin/env python3
"""Turns Google Benchmark JSON files into bench/RESULTS.md: every median and each ratio of a
candidate to the baseline it is compared with (baseline time / candidate time: >1 is faster)."""
import json
import pathlib
import platform
import subprocess
import sys
from datetime import datetime, timezone

CITY = "synthetic city (synth-city, 24x24 blocks, 1.8 km square; 200 scans of a 64-beam LiDAR along 400 m of street) at 0.1 m, --max-range 50, to .bt"

# (what is compared, baseline benchmark, candidate benchmark)
COMPARISONS = [
    ("640x480 TUM frame to world points: LUT (auto kernel) vs naive loop",
     "BM_NaiveProjectAndTransform", "BM_RangemapProjectAndTransform_LUT"),
    ("640x480 TUM frame to world points: LUT (scalar kernel) vs naive loop",
     "BM_NaiveProjectAndTransform", "BM_RangemapProjectAndTransform_LUTScalarKernel"),
    ("640x480 TUM frame to world points: no LUT vs naive loop",
     "BM_NaiveProjectAndTransform", "BM_RangemapProjectAndTransform_NoLUT"),
    ("project3DPointsFromDepthImage: LUT vs no LUT",
     "BM_Project3DPointsFromDepthImage/lut:0", "BM_Project3DPointsFromDepthImage/lut:1"),
    ("observation allocate/free per frame: pooled vs unpooled, glibc's free pages handed back to the kernel between frames (each buffer faulted in afresh, as in a heap without room)",
     "BM_ObservationLifecycle_Unpooled/heap_reused:0", "BM_ObservationLifecycle_Pooled"),
    ("the same: pooled vs unpooled, glibc's thresholds at their dynamic maximum, as map-build sets them (freed buffers reused from the heap)",
     "BM_ObservationLifecycle_Unpooled/heap_reused:1", "BM_ObservationLifecycle_Pooled"),
    ("TUM frame at 5 cm: OccupancyOctree (OctoMap-exact, discretize=false, 1 thread) vs OctoMap OcTree insertPointCloud (discretize=false, 1 thread)",
     "BM_OctoMapInsertPointCloud/res_cm:5/discretize:0/iterations:10",
     "BM_RangemapOccupancyOctree/res_cm:5/discretize:0/threads:1/iterations:10"),
    ("TUM frame at 5 cm: OccupancyOctree (OctoMap-exact, discretize=false, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=false, 1 thread)",
     "BM_OctoMapInsertPointCloud/res_cm:5/discretize:0/iterations:10",
     "BM_RangemapOccupancyOctree/res_cm:5/discretize:0/threads:2/iterations:10"),
    ("TUM frame at 5 cm: OccupancyOctree (OctoMap-exact, discretize=true, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=true, 1 thread)",
     "BM_OctoMapInsertPointCloud/res_cm:5/discretize:1/iterations:10",
     "BM_RangemapOccupancyOctree/res_cm:5/discretize:1/threads:2/iterations:10"),
    ("TUM frame at 5 cm: VoxelMap ray casting (discretize=true, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=true, 1 thread)",
     "BM_OctoMapInsertPointCloudDiscretized/res_cm:5/iterations:10",
     "BM_VoxelMapRayCast/res_cm:5/threads:2/iterations:10"),
    ("TUM frame at 2 cm: VoxelMap ray casting (discretize=true, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=true, 1 thread)",
     "BM_OctoMapInsertPointCloudDiscretized/res_cm:2/iterations:10",
     "BM_VoxelMapRayCast/res_cm:2/threads:2/iterations:10"),
    ("TUM frame at 5 cm: VoxelMap projective insertion (2 threads) vs OctoMap OcTree insertPointCloud (discretize=true, 1 thread)",
     "BM_OctoMapInsertPointCloudDiscretized/res_cm:5/iterations:10",
     "BM_VoxelMapProjective/res_cm:5/threads:2/iterations:10"),
    ("voxel down-sampling at 5 cm of a TUM frame: PointCloudMap vs pcl::VoxelGrid",
     "BM_PclVoxelGrid", "BM_PointCloudMapVoxelDownsample"),
    ("synthetic room (long rays) at 5 cm: OccupancyOctree (OctoMap-exact, discretize=false, 2 threads) vs OctoMap OcTree (discretize=false, 1 thread)",
     "BM_OctoMapRoom/res_cm:5/iterations:2", "BM_RangemapOctreeRoom/res_cm:5/threads:2/iterations:2"),
    ("synthetic room (long rays) at 2 cm: OccupancyOctree (OctoMap-exact, discretize=false, 2 threads) vs OctoMap OcTree (discretize=false, 1 thread)",
     "BM_OctoMapRoom/res_cm:2/iterations:2", "BM_RangemapOctreeRoom/res_cm:2/threads:2/iterations:2"),
    ("KITTI scan at 0.1 m: VoxelMap ray casting (discretize=true, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=true, 1 thread)",
     "BM_OctoMapKitti/discretize:1/iterations:2", "BM_VoxelMapKitti/discretize:1/iterations:5"),
    ("KITTI scan at 0.1 m: VoxelMap ray casting (discretize=false, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=false, 1 thread)",
     "BM_OctoMapKitti/discretize:0/iterations:2", "BM_VoxelMapKitti/discretize:0/iterations:5"),
    ("KITTI scan at 0.1 m: OccupancyOctree (OctoMap-exact, discretize=false, 1 thread) vs OctoMap OcTree insertPointCloud (discretize=false, 1 thread)",
     "BM_OctoMapKitti/discretize:0/iterations:2", "BM_OctreeKitti/threads:1/iterations:3"),
    ("KITTI scan at 0.1 m: OccupancyOctree (OctoMap-exact, discretize=false, 2 threads) vs OctoMap OcTree insertPointCloud (discretize=false, 1 thread)",
     "BM_OctoMapKitti/discretize:0/iterations:2", "BM_OctreeKitti/threads:2/iterations:3"),
    ("VoxelMap box query, a 1 m cube in 10 TUM frames at 5 cm: overlapping blocks only vs a scan of every voxel",
     "BM_VoxelMapBoxQueryFullScan", "BM_VoxelMapBoxQuery"),
    ("renderDepth, 640x480 from a TUM camera into the 10-frame map at 5 cm, 1 thread vs per-pixel castRay",
     "BM_RenderDepthByCastRay/iterations:5", "BM_RenderDepth/threads:1/iterations:5"),
    ("renderDepth, 640x480 from a TUM camera into the 10-frame map at 5 cm, 2 threads vs per-pixel castRay (1 thread)",
     "BM_RenderDepthByCastRay/iterations:5", "BM_RenderDepth/threads:2/iterations:5"),
    ("renderDepth of an OccupancyOctree, 640x480 into the 10-frame map at 5 cm, 1 thread vs per-pixel castRay",
     "BM_RenderDepthOctreeByCastRay/iterations:3", "BM_RenderDepthOctree/threads:1/iterations:3"),
    ("renderDepth of an OccupancyOctree, the same on 2 threads vs per-pixel castRay (1 thread)",
     "BM_RenderDepthOctreeByCastRay/iterations:3", "BM_RenderDepthOctree/threads:2/iterations:3"),
    ("decoding the 10 shipped TUM depth PNGs in process: ImageFiles (libdeflate path) vs OpenCV imread",
     "BM_DecodeTumDepthOpenCv", "BM_DecodeTumDepthRangemap"),
    ("a fresh process decoding one TUM depth PNG (codec libraries loaded at start-up): ImageFiles vs OpenCV imgcodecs",
     "BM_ProcessDecodingOnePngOpenCv/iterations:20/real_time", "BM_ProcessDecodingOnePngRangemap/iterations:20/real_time"),
    ("writing a TUM frame's points as binary .pcd in process: rangemap vs pcl::PCDWriter",
     "BM_WritePcdBinaryPcl", "BM_WritePcdBinaryRangemap"),
    ("a fresh process writing a 1000-point binary .pcd (libraries loaded at start-up): rangemap vs PCL",
     "BM_ProcessWritingOnePcdPcl/iterations:20/real_time", "BM_ProcessWritingOnePcdRangemap/iterations:20/real_time"),
    ("Python: a TUM frame into a VoxelMap at 5 cm (2 threads), insertObservation from Python vs the same C++ call",
     "BM_CppInsertFrame/octree:0/iterations:20", "BM_PythonInsertFrame/octree:0/iterations:20"),
    ("Python: a TUM frame into an OccupancyOctree at 5 cm (2 threads), from Python vs the same C++ call",
     "BM_CppInsertFrame/octree:1/iterations:20", "BM_PythonInsertFrame/octree:1/iterations:20"),
    ("Python: occupancyAt of 1 M points, one vectorised call on 1 thread vs a C++ loop",
     "BM_CppOccupancyQueryLoop1M/iterations:10", "BM_PythonOccupancyQuery1M/threads:1/iterations:10"),
    ("Python: occupancyAt of 1 M points, one vectorised call on 2 threads vs a C++ loop (1 thread)",
     "BM_CppOccupancyQueryLoop1M/iterations:10", "BM_PythonOccupancyQuery1M/threads:2/iterations:10"),
    ("LiveMap<VoxelMap>: 10 TUM frames at 5 cm on 1 thread, a snapshot published after every scan, vs the plain VoxelMap",
     "BM_PlainMapInsert<VoxelMap>/iterations:20", "BM_LiveMapInsert<VoxelMap>/readers:0/iterations:20"),
    ("LiveMap<VoxelMap>: the same insertion with 2 query threads running vs with none (2 cores for 3 threads)",
     "BM_LiveMapInsert<VoxelMap>/readers:0/iterations:20", "BM_LiveMapInsert<VoxelMap>/readers:2/iterations:20"),
    ("LiveMap<OccupancyOctree>: 10 TUM frames at 5 cm on 1 thread, behind its read-write lock, vs the plain octree",
     "BM_PlainMapInsert<OccupancyOctree>/iterations:3", "BM_LiveMapInsert<OccupancyOctree>/readers:0/iterations:3"),
    ("LiveMap<OccupancyOctree>: the same insertion with 2 query threads running vs with none",
     "BM_LiveMapInsert<OccupancyOctree>/readers:0/iterations:3", "BM_LiveMapInsert<OccupancyOctree>/readers:2/iterations:3"),
    ("saving a VoxelMap of 2.1 M known voxels (the 10 TUM frames at 1 cm): .vdb (lossless) vs .bt (maximum likelihood)",
     "BM_SaveBt/iterations:5", "BM_SaveVdb/iterations:5"),
    ("loading the same map into a VoxelMap: .vdb (reader in a child process) vs .bt read and expanded by toVoxelMap",
     "BM_LoadBtIntoVoxelMap/iterations:5", "BM_LoadVdb/iterations:5"),
    ("loading the same map: .vdb into a VoxelMap vs .bt into an OccupancyOctree (OctoMap's own form)",
     "BM_LoadBtIntoOctree/iterations:5", "BM_LoadVdb/iterations:5"),
    ("exact re-mapping after a loop closure (last 10 of the 60 shared TUM frames corrected, 5 cm): updatePoses vs rebuilding from all 60",
     "BM_RebuildAfterLoopClosure/iterations:3", "BM_RemapAfterLoopClosure/iterations:3"),
    ("the same for the OctoMap-exact octree (discretize=false, 2 threads): RemappableOctree::updatePoses vs rebuilding the OccupancyOctree from all 60",
     "BM_RebuildOctreeAfterLoopClosure/iterations:3", "BM_RemapOctreeAfterLoopClosure/iterations:3"),
    ("map-build, 60 shared TUM frames at 5 cm to .bt, process wall clock: VoxelMap (discretize=true, 2 threads) vs an OpenCV + OctoMap loop (discretize=true, 1 thread)",
     "BM_OpenCvOctoMapLoopTum60/discretize:1/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:0/threads:0/fine:0/iterations:1/real_time"),
    ("the same: VoxelMap (discretize=true, 1 thread) vs the OpenCV + OctoMap loop (discretize=true, 1 thread)",
     "BM_OpenCvOctoMapLoopTum60/discretize:1/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:0/threads:1/fine:0/iterations:1/real_time"),
    ("the same: VoxelMap, 2 threads vs 1 thread",
     "BM_MapBuildTum60/octomap_exact:0/threads:1/fine:0/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:0/threads:0/fine:0/iterations:1/real_time"),
    ("the same: --octomap-exact (OccupancyOctree, discretize=false, 2 threads; OctoMap's tree leaf for leaf) vs the OpenCV + OctoMap loop (discretize=false, 1 thread)",
     "BM_OpenCvOctoMapLoopTum60/discretize:0/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:1/threads:0/fine:0/iterations:1/real_time"),
    ("the same: --octomap-exact on 1 thread vs the OpenCV + OctoMap loop (discretize=false, 1 thread)",
     "BM_OpenCvOctoMapLoopTum60/discretize:0/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:1/threads:1/fine:0/iterations:1/real_time"),
    ("the same at 2 cm: VoxelMap (discretize=true), 2 threads vs 1 thread",
     "BM_MapBuildTum60/octomap_exact:0/threads:1/fine:1/iterations:1/real_time", "BM_MapBuildTum60/octomap_exact:0/threads:0/fine:1/iterations:1/real_time"),
    ("map-build, the 4 shared KITTI scans at 0.1 m (--max-range 50) to .bt, process wall clock: VoxelMap (discretize=true, 2 threads) vs an OctoMap loop (insertPointCloud, discretize=true, 1 thread)",
     "BM_OctoMapLoopKitti/iterations:1/real_time", "BM_MapBuildKitti/resolution_mm:100/iterations:1/real_time"),
    (f"map-build, {CITY}, process wall clock: --executor local, 2 workers, tile depth 7, 2 groups vs one process (2 threads); the same bytes",
     "BM_CityOneProcess/iterations:1/real_time", "BM_CityTiled/workers:2/tile_depth:7/groups:2/iterations:1/real_time"),
    ("the same: --executor local, 2 workers vs 1 worker (tile depth 7, 2 groups)",
     "BM_CityTiled/workers:1/tile_depth:7/groups:2/iterations:1/real_time", "BM_CityTiled/workers:2/tile_depth:7/groups:2/iterations:1/real_time"),
]

# (what is measured, benchmark): tiled map-build runs, with --stats' shares and tile job memory
TILED = [
    ("one process, 2 threads", "BM_CityOneProcess/iterations:1/real_time"),
    ("--executor local, 1 worker, tile depth 7, 2 groups", "BM_CityTiled/workers:1/tile_depth:7/groups:2/iterations:1/real_time"),
    ("--executor local, 2 workers, tile depth 7, 2 groups", "BM_CityTiled/workers:2/tile_depth:7/groups:2/iterations:1/real_time"),
    ("--executor local, 2 workers, tile depth 9, 8 groups", "BM_CityTiled/workers:2/tile_depth:9/groups:8/iterations:1/real_time"),
]

# (what is compared, benchmark, counter of the baseline, counter of rangemap)
COUNTER_COMPARISONS = [
    ("memory of the same map, 10 TUM frames at 5 cm, the same rays (discretize=false), total MB: VoxelMap memoryUsage() vs OctoMap OcTree memoryUsage()",
     "BM_MemoryPerVoxel/iterations:1", "octomap_MB", "voxelmap_MB"),
    ("memory of the same map, a KITTI scan at 0.1 m, the same rays (discretize=false), total MB: VoxelMap memoryUsage() vs OctoMap OcTree memoryUsage()",
     "BM_MemoryKitti/iterations:1", "octomap_MB", "voxelmap_MB"),
]

UNIT_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


# (what is measured, benchmark): map-build runs whose peak resident memory (peak_MB) is reported
PEAKS = [
    ("60 shared TUM frames at 5 cm, VoxelMap, 2 threads", "BM_MapBuildTum60/octomap_exact:0/threads:0/fine:0/iterations:1/real_time"),
    ("60 shared TUM frames at 5 cm, --octomap-exact, 2 threads", "BM_MapBuildTum60/octomap_exact:1/threads:0/fine:0/iterations:1/real_time"),
    ("60 shared TUM frames at 2 cm, VoxelMap, 2 threads", "BM_MapBuildTum60/octomap_exact:0/threads:0/fine:1/iterations:1/real_time"),
    ("4 shared KITTI scans at 0.1 m, --max-range 50, VoxelMap, 2 threads", "BM_MapBuildKitti/resolution_mm:100/iterations:1/real_time"),
    ("4 shared KITTI scans at 5 cm, --max-range 50, VoxelMap, 2 threads", "BM_MapBuildKitti/resolution_mm:50/iterations:1/real_time"),
]

# (what is measured, benchmark): query latency counters of a benchmark that queries while inserting
LATENCIES = [
    ("LiveMap<VoxelMap>, 1 query thread", "BM_LiveMapInsert<VoxelMap>/readers:1/iterations:20"),
    ("LiveMap<VoxelMap>, 2 query threads", "BM_LiveMapInsert<VoxelMap>/readers:2/iterations:20"),
    ("LiveMap<OccupancyOctree>, 1 query thread", "BM_LiveMapInsert<OccupancyOctree>/readers:1/iterations:3"),
    ("LiveMap<OccupancyOctree>, 2 query threads", "BM_LiveMapInsert<OccupancyOctree>/readers:2/iterations:3"),
]


def load(folder):
    medians, counters, context = {}, {}, None
    for f in sorted(pathlib.Path(folder).glob("*.json")):
        data = json.loads(f.read_text())
        context = context or data["context"]
        for b in data["benchmarks"]:
            if b.get("aggregate_name") != "median":
                continue
            name = b["run_name"]
            medians[name] = b["real_time"] * UNIT_TO_MS[b["time_unit"]]
            counters[name] = {k: v for k, v in b.items() if isinstance(v, (int, float))}
    return medians, counters, context


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main(folder, out):
    medians, counters, ctx = load(folder)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    # Figures measured from uncommitted sources say so: the commit alone would not reproduce them.
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True).stdout.strip()
    if dirty:
        commit += " with uncommitted changes"
    lines = [
        "# Benchmark results",
        "",
        "Written by `scripts/bench.sh`; do not edit by hand. Each figure is the median of 5",
        "repetitions (insertion benchmarks: of 10 frames into a fresh map each), wall time; a binary's",
        "repetitions run in random order across its benchmarks, so a candidate and its baseline are",
        "measured over the same minutes of this VM, whose speed drifts. Each row",
        "names both sides' map type, discretization and threads where they apply; OctoMap runs on one",
        "thread (it has no other). The memory rows are totals in MB, not per voxel. Inputs: the shipped",
        "TUM fr1 frames; the map-build rows and the KITTI rows read the shared data beside the checkout.",
        "",
        f"- date: {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
        f"- commit: {commit}",
        f"- machine: {cpu_name()}, {ctx['num_cpus']} cores, {ctx['mhz_per_cpu']} MHz",
        "- build: CMake Release (-O3), GCC, no -march flags (vector kernels are chosen at run time)",
        "",
        "## Comparisons",
        "",
        "| work | baseline (ms) | rangemap (ms) | speed-up |",
        "|---|---|---|---|",
    ]
    for title, base, cand in COMPARISONS:
        if base not in medians or cand not in medians:
            lines.append(f"| {title} | missing | missing | — |")
            continue
        b, c = medians[base], medians[cand]
        lines.append(f"| {title} | {b:.3f} | {c:.3f} | {b / c:.2f}x |")
    for title, bench, base, cand in COUNTER_COMPARISONS:
        c = counters.get(bench, {})
        if base in c and cand in c:
            # A ratio of bytes, rangemap's over the baseline's: below 1 is smaller.
            lines.append(f"| {title} | {c[base]:.2f} | {c[cand]:.2f} | {c[cand] / c[base]:.2f}x the bytes |")
        else:
            lines.append(f"| {title} | missing | missing | — |")
    lines += ["", "## map-build: whole process", "",
              "Wall clock and peak resident memory of the map-build process (the kernel's account, wait4, taken by bench/probes/peak_rss.cpp so that the benchmark's own memory is not counted). Each timed run follows one untimed run of the same command (the hand-written loops beside them: one read of their input files), as hyperfine's --warmup does: inputs and libraries in the page cache, which this VM empties of files no process maps after about a minute.", "",
              "| run | wall clock (ms) | peak memory (MB) |", "|---|---|---|"]
    for title, bench in PEAKS:
        c = counters.get(bench, {})
        if bench in medians and "peak_MB" in c:
            lines.append(f"| {title} | {medians[bench]:.1f} | {c['peak_MB']:.1f} |")
        else:
            lines.append(f"| {title} | missing | missing |")
    lines += ["", "## map-build in tiles", "", f"The {CITY}; every tiled run writes the one-process .bt byte for byte.",
              "Peak memory: the run's largest process (wait4); the largest tile job's and the shares from map-build's --stats.", "",
              "| run | wall clock (ms) | peak memory (MB) | largest tile job (MB) | plan share | merge share | tiles |",
              "|---|---|---|---|---|---|---|"]
    for title, bench in TILED:
        c = counters.get(bench, {})
        if bench not in medians or "peak_MB" not in c:
            lines.append(f"| {title} | missing | missing | | | | |")
        elif "largest_tile_job_MB" in c:
            lines.append(f"| {title} | {medians[bench]:.0f} | {c['peak_MB']:.0f} | {c['largest_tile_job_MB']:.0f} | "
                         f"{c['plan_share']:.1%} | {c['merge_share']:.1%} | {c['tiles']:.0f} |")
        else:
            lines.append(f"| {title} | {medians[bench]:.0f} | {c['peak_MB']:.0f} | — | — | — | — |")
    lines += ["", "## Query latency while inserting", "",
              "One query: take a view of the map, one castRay of up to 4 m and one occupancyAt, while one thread",
              "inserts the 10 TUM frames at 5 cm (medians over the repetitions of each figure).", "",
              "| map and readers | median (µs) | p99 (µs) | queries during the 10 scans |", "|---|---|---|---|"]
    for title, bench in LATENCIES:
        c = counters.get(bench, {})
        if "query_median_us" in c:
            lines.append(f"| {title} | {c['query_median_us']:.2f} | {c['query_p99_us']:.1f} | {c['queries_per_insertion_run']:.0f} |")
        else:
            lines.append(f"| {title} | missing | missing | — |")
    lines += ["", "## Every benchmark", "", "| benchmark | median (ms) |", "|---|---|"]
    for name, ms in sorted(medians.items()):
        lines.append(f"| `{name}` | {ms:.4f} |")
    pathlib.Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

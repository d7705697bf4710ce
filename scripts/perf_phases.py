#!/usr/bin/env python3
"""Where a map-build run's CPU time goes: `perf report` shares grouped into phases.

    perf record -o run.data build/release/apps/map-build/map-build INPUT -o map.bt ...
    perf report -i run.data --no-children --sort dso,symbol -q | scripts/perf_phases.py

Reads perf's report on standard input (or from the files named) and prints each phase's share
of the samples. A function belongs to the first phase whose pattern matches its library and
name; what matches none (the kernel's page faults, start-up, TBB's scheduler) is "other".
"""
import re
import sys

PHASES = [
    ("read/decode", r"libdeflate|libz\.|decodePng|unfilter|TumRgbdFolder|KittiSource|ImageFiles|Trajectory::load|from_chars"),
    ("projection", r"project|buildScan|Lut"),
    ("end voxels", r"packEndVoxels|packRayEnds|distinctRaysOf|withoutRepeats|rayBox|discretizeRays|keysOfPoints|"
                   r"discreteEndPoints|EndKeys|packEndRun|DistinctEnds|ScanEndVoxels|freeRaysOf"),
    ("ray walk", r"markVoxelWalks|markRayKeys|traceRays|startVoxelWalk|BlockBitSet::BlockBitSet|mutableBlockWords|"
                 r"stepVoxelLanes|stepKeyLanes|LaneWordMarker|GatheredWordMarker|markFirstVoxels|ThreadBits|uniteWords|"
                 r"uniteBlocks|orIndexedWord|startRays|walkInRegisters"),
    ("update", r"applyFree|applyHit|applyUpdates|[Pp]alette|setLogOdds|decodedCodes|encodeCodes|toPlainValues|"
               r"VoxelUpdateSet|popcount|blockAt|insertScan|Block::|_Map_base|_Hashtable|__shared_count|forEachBit|makeRoom"),
    ("write", r"NodeStream|writeBt|writeFile|AtomicFile|copy_folio"),
    ("allocation, zeroing", r"memset|malloc|_int_free|cfree|unlink_chunk|clear_page|tbbmalloc"),
]
LINE = re.compile(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.*)")


def phase_of(library: str, symbol: str) -> str:
    for name, pattern in PHASES:
        if re.search(pattern, library + " " + symbol):
            return name
    return "other (kernel, start-up, TBB)"


def main() -> int:
    shares: dict[str, float] = {}
    lines = (line for path in sys.argv[1:] for line in open(path)) if sys.argv[1:] else sys.stdin
    for line in lines:
        m = LINE.match(line)
        if m:
            name = phase_of(m.group(2), m.group(3))
            shares[name] = shares.get(name, 0.0) + float(m.group(1))
    for name, share in sorted(shares.items(), key=lambda kv: -kv[1]):
        print(f"{name:32s} {share:5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Builds an OctoMap .bt and a coloured .ply from a TUM RGB-D folder, then asks the map a few
questions: the script a researcher starts from.

    PYTHONPATH=build/release/python python3 examples/python/build_map.py data/tum_rgbd_fr1_rpy_10 out/
"""

import argparse
import pathlib

import numpy as np

import rangemap as rm


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="a TUM RGB-D sequence folder")
    parser.add_argument("out", help="folder for map.bt and map.ply")
    parser.add_argument("--resolution", type=float, default=0.05)
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    tum = rm.io.TumRgbdFolder(args.folder)
    octree = rm.ColourOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=args.resolution)))
    result = octree.insertObservations(tum)  # the folder's ground truth; PNGs decoded on every core
    rm.io.writeBt(octree, str(out / "map.bt"))
    rm.io.writePly(octree, str(out / "map.ply"))

    # Where does a ray from the first camera, along its optical axis, hit the scene?
    camera = tum.groundTruth().at(tum.timestamp(0))
    hit = octree.castRay(camera.translation(), camera.rotation()[:, 2], 10.0)
    # How much of a 2 m cube around the camera is known?
    grid = camera.translation() + np.stack(np.meshgrid(*[np.arange(-1, 1, args.resolution)] * 3), -1).reshape(-1, 3)
    states = octree.stateAt(grid)
    print(f"{result.frames_inserted} frames, {result.stats.scan.points} points, {octree.leafCount()} leaves")
    print(f"first hit along the first camera's axis: {None if hit is None else np.round(hit, 3).tolist()}")
    print(f"around the first camera: {np.mean(states == 1):.1%} free, {np.mean(states == 2):.1%} occupied")


if __name__ == "__main__":
    main()

"""Conversion to and from Open3D point clouds (skipped with a message when open3d is absent)."""

import numpy as np
import pytest

o3d = pytest.importorskip("open3d", reason="open3d not installed (Debian: python3-open3d)")


def test_map_to_open3d_and_back(rm, tum_folder):
    import rangemap.o3d

    tum = rm.io.TumRgbdFolder(tum_folder)
    octree = rm.ColourOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    octree.insertObservations(tum)
    pcd = rangemap.o3d.to_point_cloud(octree)
    cloud = rm.io.occupiedVoxelCentres(octree)
    assert len(pcd.points) == len(cloud) > 1000
    np.testing.assert_array_equal(np.asarray(pcd.points), cloud.worldPoints())
    points, colours = rangemap.o3d.from_point_cloud(pcd)
    np.testing.assert_array_equal(colours, cloud.colours)
    np.testing.assert_array_equal(points, cloud.worldPoints())


def test_open3d_cloud_inserts_like_the_array(rm):
    import rangemap.o3d

    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, size=(5000, 3)) + [3, 0, 0]
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    a, b = rm.VoxelMap(), rm.VoxelMap()
    a.insertPointCloud(rangemap.o3d.from_point_cloud(pcd)[0], [0, 0, 0])
    b.insertPointCloud(pts, [0, 0, 0])
    assert a.knownVoxelCount() == b.knownVoxelCount() > 0
    ka, kb = a.knownVoxels(), b.knownVoxels()
    order_a, order_b = np.lexsort(ka["index"].T), np.lexsort(kb["index"].T)
    np.testing.assert_array_equal(ka["log_odds"][order_a], kb["log_odds"][order_b])

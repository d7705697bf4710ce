"""Conversions between rangemap and Open3D (`open3d`, Debian's python3-open3d), when it is installed.

    import rangemap.o3d
    cloud = rangemap.o3d.to_point_cloud(octree)          # occupied voxel centres, coloured if any
    points, colours = rangemap.o3d.from_point_cloud(pcd)  # float64 N×3, uint8 N×3 or None
    octree.insertPointCloud(points, sensor_origin)
"""

import numpy as np

from . import _rangemap

try:
    import open3d as _o3d
except ImportError as error:  # pragma: no cover - exercised only without open3d
    raise ImportError("rangemap.o3d needs open3d (Debian: apt-get install python3-open3d)") from error


def to_point_cloud(source):
    """An open3d.geometry.PointCloud of a MapCloud, of a map's occupied voxel centres or of a
    PointCloudMap's points, in world coordinates (float64), with colours in [0, 1] when it has any."""
    cloud = source if isinstance(source, _rangemap.io.MapCloud) else _rangemap.io.occupiedVoxelCentres(source)
    pcd = _o3d.geometry.PointCloud()
    pcd.points = _o3d.utility.Vector3dVector(cloud.worldPoints())
    colours = cloud.colours
    if len(colours):
        pcd.colors = _o3d.utility.Vector3dVector(colours.astype(np.float64) / 255.0)
    return pcd


def from_point_cloud(pcd):
    """(points float64 N×3, colours uint8 N×3 or None) of an open3d.geometry.PointCloud, ready for
    insertPointCloud or MapCloud."""
    points = np.asarray(pcd.points, dtype=np.float64)
    colours = None
    if pcd.has_colors():
        colours = np.clip(np.rint(np.asarray(pcd.colors) * 255.0), 0, 255).astype(np.uint8)
    return points, colours

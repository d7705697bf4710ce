"""rangemap: occupancy and point maps from range and depth observations.

The C++ engine (rangemap._rangemap) under its C++ names, with NumPy arrays for images, points
and query results. A ten-line session::

    import rangemap as rm
    tum = rm.io.TumRgbdFolder("data/tum_rgbd_fr1_rpy_10", rm.io.TumRgbdOptions(colour=False))
    octree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    octree.insertObservations(tum)                 # its ground truth; frames decoded on all cores
    rm.io.writeBt(octree, "map.bt")
    print(octree.occupancyAt([[0.5, 0.0, 1.0]]))   # NaN where unknown

Maps lock themselves: any number of Python threads may query one map while another inserts into
it; a query waits at most for the insertion in progress.
"""

from . import _rangemap
from ._rangemap import *  # noqa: F401,F403  (the bindings are the package's API)
from ._rangemap import io

__all__ = [name for name in dir(_rangemap) if not name.startswith("_")]



def _read_by_extension(path, options=None):
    """Reads a map file by its extension: .bt → OccupancyOctree, .ot → OccupancyOctree or
    ColourOctree (as the file's tree class says), .vdb → VoxelMap, .pcd / .ply → io.MapCloud."""
    options = options if options is not None else OctreeOptions()
    lower = path.lower().removesuffix(".gz")
    if lower.endswith(".bt"):
        return io.readBt(path, options)
    if lower.endswith(".ot"):
        try:
            return io.readOt(path, options)
        except FileError as error:
            if "readColourOt" not in str(error):
                raise
            return io.readColourOt(path, options)
    if lower.endswith(".vdb"):
        return io.readVdb(path)
    if lower.endswith(".pcd"):
        return io.readPcd(path)
    if lower.endswith(".ply"):
        return io.readPly(path)
    raise ValueError(f"{path}: unknown map format (expected .bt, .ot, .vdb, .pcd or .ply)")


io.read = _read_by_extension  # beside io.write, which the module itself defines

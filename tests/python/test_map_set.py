"""Map sets from Python: a VoxelMap reaching beyond OctoMap's 16-bit keys written as one .bt per
super-tile, opened, and queried with the super-tiles read as the queries reach them."""

import numpy as np
import pytest


def wall_points(x0, n=40, res=0.05):
    """A wall of points 3 m in front of a sensor at (x0, 0, 1), as an N×3 array."""
    ys, zs = np.meshgrid(np.linspace(-1.0, 1.0, n), np.linspace(0.2, 1.8, n))
    return np.stack([np.full(ys.size, x0 + 3.0), ys.ravel(), zs.ravel()], axis=1).astype(np.float32)


@pytest.fixture(scope="module")
def far_map(rm):
    m = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    for x0 in (0.0, 2000.0):  # 40000 voxels out: beyond one .bt's keys
        m.insertPointCloud(wall_points(x0), np.array([x0, 0.0, 1.0]))
    return m


def test_a_map_set_answers_as_the_map_does(rm, far_map, tmp_path):
    folder = str(tmp_path / "walls.mapset")
    rm.io.writeMapSet(far_map, folder)
    s = rm.io.OctreeMapSet.open(folder)
    assert s.superTileCount >= 2 and s.loadedCount == 0
    assert s.resolution == pytest.approx(0.05)
    for p in ([2003.01, 0.0, 1.0], [2001.5, 0.0, 1.0], [3.01, 0.2, 0.9], [1.5, 0.0, 1.0], [1000.0, 0.0, 1.0]):
        assert s.stateAt(np.array(p)) == far_map.stateAt(np.array(p)), p
    assert s.stateAt(np.array([2003.01, 0.0, 1.0])) == rm.Occupancy.occupied
    assert s.occupancyAt(np.array([1000.0, 0.0, 1.0])) is None
    assert 2 <= s.loadedCount <= s.superTileCount  # the walls and what their rays crossed
    rm.io.write(far_map, str(tmp_path / "again.mapset"))
    assert rm.io.OctreeMapSet.open(str(tmp_path / "again.mapset")).superTileCount == s.superTileCount


def test_a_damaged_set_is_a_file_error_naming_the_file(rm, far_map, tmp_path):
    folder = tmp_path / "walls.mapset"
    rm.io.writeMapSet(far_map, str(folder))
    (folder / "index.json").write_text("{}")
    with pytest.raises(rm.FileError, match="index.json"):
        rm.io.OctreeMapSet.open(str(folder))

"""The voxel map's .vdb: read by OpenVDB's own Python module (pyopenvdb) with the same voxels as
rangemap's map, and back into rangemap bit for bit."""

import math

import numpy as np
import pytest


@pytest.fixture(scope="module")
def pyopenvdb():
    return pytest.importorskip("pyopenvdb", reason="OpenVDB's Python module (python3-openvdb) is not installed")


@pytest.fixture(scope="module")
def vdb_and_cloud(map_build, tum_folder, tmp_path_factory):
    folder = tmp_path_factory.mktemp("vdb")
    vdb, pcd = folder / "map.vdb", folder / "map.pcd"
    map_build(tum_folder, "--colour", "-o", vdb, "-o", pcd)
    return vdb, pcd


def active_voxels(grid):
    """Every active voxel of a grid as {(i, j, k): value}; rangemap writes voxels, never tiles."""
    out = {}
    for item in grid.citerOnValues():
        assert item["min"] == item["max"], "a tile where rangemap writes voxels"
        out[tuple(item["min"])] = item["value"]
    return out


def test_openvdb_reads_the_same_voxels(rm, pyopenvdb, vdb_and_cloud):
    vdb, pcd = vdb_and_cloud
    grids, _ = pyopenvdb.readAll(str(vdb))
    by_name = {g.name: g for g in grids}
    assert set(by_name) == {"log_odds", "hit_count", "colour"}
    log_odds = by_name["log_odds"]
    assert log_odds["resolution"] == pytest.approx(0.05)
    assert log_odds["colour"] is True

    ours = rm.io.readVdb(str(vdb)).knownVoxels()
    theirs = active_voxels(log_odds)
    assert len(theirs) == len(ours["index"]) > 10000
    for index, value in zip(map(tuple, ours["index"].tolist()), ours["log_odds"].tolist()):
        assert theirs[index] == value  # float32 both sides: exact
    hits = active_voxels(by_name["hit_count"])
    for index, count in zip(map(tuple, ours["index"].tolist()), ours["hit_count"].tolist()):
        assert hits.get(index, 0.0) == count

    # OpenVDB's transform puts each occupied voxel where the .pcd map-build wrote puts its centre.
    occupied = [index for index, value in theirs.items() if value >= 0.0]
    centres = np.array([log_odds.transform.indexToWorld(index) for index in occupied], dtype=np.float32)
    cloud = rm.io.readPcd(str(pcd)).worldPoints()
    assert len(centres) == len(cloud)
    as_set = lambda points: {tuple(np.round(p, 4)) for p in points.tolist()}
    assert as_set(centres) == as_set(cloud)


def test_rangemap_reads_it_back_bit_for_bit(rm, vdb_and_cloud, tmp_path):
    vdb, _ = vdb_and_cloud
    first = rm.io.readVdb(str(vdb))
    again = tmp_path / "again.vdb"
    rm.io.write(first, str(again))
    assert again.read_bytes() == vdb.read_bytes(), "the same map gives the same file"
    second = rm.io.read(str(again))
    a, b = first.knownVoxels(), second.knownVoxels()
    for key in ("index", "log_odds", "hit_count", "occupied"):
        assert np.array_equal(a[key], b[key]), key


def test_a_damaged_vdb_is_a_file_error(rm, vdb_and_cloud, tmp_path):
    vdb, _ = vdb_and_cloud
    data = vdb.read_bytes()
    broken = tmp_path / "broken.vdb"
    broken.write_bytes(data[: len(data) // 2])
    with pytest.raises(rm.FileError) as error:
        rm.io.readVdb(str(broken))
    assert "broken.vdb" in str(error.value)

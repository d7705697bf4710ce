"""OctoMap scan graphs from Python: the loop a script writes over a graph's nodes gives
map-build's (and so graph2tree's) tree byte for byte; damaged files raise FileError."""

import pathlib

import numpy as np
import pytest

from conftest import SOURCE_DIR

SAMPLE = SOURCE_DIR / "data" / "octomap" / "spherical_scan.graph"


def test_reading_the_sample(rm):
    reader = rm.io.ScanGraphReader(str(SAMPLE))
    assert len(reader) == 1
    nodes = list(reader)
    assert reader.edges() == 0
    node = nodes[0]
    assert node.points.shape == (10201, 3) and node.points.dtype == np.float32
    np.testing.assert_array_equal(node.translation, [1.0, 0.0, -0.5])
    np.testing.assert_array_equal(node.rotation, [1.0, 0.0, 0.0, 0.0])
    world, origin = node.toWorldFrame()
    np.testing.assert_array_equal(world, node.points + node.translation)  # the identity rotation, in float
    np.testing.assert_array_equal(origin, node.translation)
    same, origin_g = node.toWorldFrame(points_global=True)
    np.testing.assert_array_equal(same, node.points)


def test_a_python_loop_builds_map_builds_tree(rm, map_build, tmp_path):
    map_build(SAMPLE, "--octomap-exact", "--resolution", "0.05", "-o", tmp_path / "cpp.ot")
    tree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    for node in rm.io.ScanGraphReader(str(SAMPLE)):
        points, origin = node.toWorldFrame()
        tree.insertPointCloud(points, origin.astype(np.float64))
    rm.io.write(tree, str(tmp_path / "py.ot"))
    assert pathlib.Path(tmp_path / "py.ot").read_bytes() == pathlib.Path(tmp_path / "cpp.ot").read_bytes()


def test_a_cut_graph_raises_file_error(rm, tmp_path):
    cut = tmp_path / "cut.graph"
    cut.write_bytes(SAMPLE.read_bytes()[:1000])
    with pytest.raises(rm.FileError, match="truncated") as e:
        list(rm.io.ScanGraphReader(str(cut)))
    assert e.value.path == str(cut)


def _scan_log(path):
    """A plain-text scan log (log2graph's input): two turned scans of a random room."""
    rng = np.random.default_rng(4)
    lines = ["# two scans"]
    for pose in ([0.5, -0.2, 0.3, 0.05, -0.1, 1.2], [-1.0, 0.7, 0.3, 0.0, 0.08, -2.5]):
        lines.append("NODE " + " ".join(f"{v:.9g}" for v in pose))
        for p in rng.uniform(-5, 5, size=(800, 3)) * [1, 1, 0.3]:
            lines.append(" ".join(f"{v:.9g}" for v in p))
    path.write_text("\n".join(lines) + "\n")


def test_a_python_loop_over_a_scan_log_builds_map_builds_tree(rm, map_build, tmp_path):
    log = tmp_path / "scans.log"
    _scan_log(log)
    assert rm.io.ScanLogReader.looksLike(str(log))
    map_build(log, "--octomap-exact", "--resolution", "0.1", "-o", tmp_path / "cpp.ot")
    tree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    reader = rm.io.ScanLogReader(str(log))
    for node in reader:
        assert node.points.shape == (800, 3)
        points, origin = node.toWorldFrame()
        tree.insertPointCloud(points, origin.astype(np.float64))
    assert reader.nodesRead() == 2
    rm.io.write(tree, str(tmp_path / "py.ot"))
    assert (tmp_path / "py.ot").read_bytes() == (tmp_path / "cpp.ot").read_bytes()


def test_a_malformed_scan_log_raises_file_error(rm, tmp_path):
    bad = tmp_path / "bad.log"
    bad.write_text("NODE 0 0 0 0 0 0\n1 2 3\n1 2 zz\n")
    with pytest.raises(rm.FileError, match="not a number: 'zz'") as e:
        list(rm.io.ScanLogReader(str(bad)))
    assert e.value.path == str(bad)
    assert not rm.io.ScanLogReader.looksLike(str(SAMPLE))

"""Readers, writers and the errors they raise: a bad file is a FileError naming the file and
the place, never a crash."""

import gzip
import pathlib
import shutil

import numpy as np
import pytest


def test_mrpt_rawlog_reads_and_round_trips(rm, mrpt_data, tmp_path):
    reader = rm.io.RawlogReader(str(mrpt_data / "tests_rgbd.rawlog"))
    observations = list(reader)
    assert len(observations) == 1 and reader.stopped() is None
    obs = observations[0]
    assert obs.hasRangeImage and obs.rangeImage.shape == (480, 640)
    out = tmp_path / "copy.rawlog"
    with rm.io.RawlogWriter(str(out), "written from Python") as writer:
        writer.write(obs)
    again = rm.io.RawlogReader(str(out))
    copy = next(again)
    assert again.comment() == "written from Python"
    np.testing.assert_array_equal(copy.rangeImage, obs.rangeImage)
    np.testing.assert_array_equal(copy.intensityImage, obs.intensityImage)
    assert copy.cameraParams == obs.cameraParams
    assert copy.sensorPose.isApprox(obs.sensorPose, 1e-12)


def test_rawlog_writer_leaves_nothing_after_an_exception(rm, mrpt_data, tmp_path):
    obs = next(rm.io.RawlogReader(str(mrpt_data / "tests_rgbd.rawlog")))
    out = tmp_path / "never.rawlog"
    with pytest.raises(KeyError):
        with rm.io.RawlogWriter(str(out)) as writer:
            writer.write(obs)
            raise KeyError("interrupted")
    assert not out.exists()


def test_truncated_rawlog_names_file_and_offset(rm, mrpt_data, tmp_path):
    data = gzip.decompress((mrpt_data / "tests_rgbd.rawlog").read_bytes())
    bad = tmp_path / "truncated.rawlog"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(rm.FileError) as error:
        list(rm.io.RawlogReader(str(bad)))
    assert error.value.path == str(bad)
    assert error.value.offset is not None and 0 < error.value.offset <= len(data) // 2
    assert str(bad) in str(error.value)
    assert isinstance(error.value, OSError)


def test_other_mrpt_classes_are_stepped_over(rm, mrpt_data):
    reader = rm.io.RawlogReader(str(mrpt_data / "localization_demo.rawlog"))
    assert list(reader) == []
    assert reader.skipped() == {"CActionRobotMovement2D": 37, "CObservation2DRangeScan": 37}


def test_missing_image_names_the_png(rm, tum_folder, tmp_path):
    folder = tmp_path / "rgbd_dataset_freiburg1_copy"
    shutil.copytree(tum_folder, folder)
    tum = rm.io.TumRgbdFolder(str(folder))
    victim = folder / tum.depthFile(3)
    victim.unlink()
    with pytest.raises(rm.FileError) as error:
        tum[3]
    assert error.value.path == str(victim)
    voxels = rm.VoxelMap()
    with pytest.raises(rm.FileError, match=victim.name):
        voxels.insertObservations(tum)  # raised from a worker thread, reaching Python all the same


def test_bad_trajectory_line(rm, tmp_path):
    poses = tmp_path / "poses.txt"
    poses.write_text("1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 0\n")
    with pytest.raises(rm.FileError) as error:
        rm.io.Trajectory.load(str(poses))
    assert error.value.line == 2 and error.value.path == str(poses)


def test_trajectory_lookup(rm, tum_folder):
    truth = rm.io.TumRgbdFolder(tum_folder).groundTruth()
    times = truth.times()
    assert len(truth) == len(times) > 10
    mid = 0.5 * (times[3] + times[4])
    a, b = truth.poses()[3][1], truth.poses()[4][1]
    np.testing.assert_allclose(truth.at(mid).translation(), 0.5 * (a.translation() + b.translation()), atol=1e-12)
    assert truth.at(times[0] - 1.0) is None


def test_option_errors(rm):
    with pytest.raises(ValueError, match="resolution"):
        rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=-1)))
    with pytest.raises(ValueError, match="prob_hit"):
        rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(prob_hit=0.4)))
    # The octrees take the range-uncertainty model too (the voxel map's updates on their leaves).
    rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(sensor_model=rm.SensorModel.range_uncertainty)))
    with pytest.raises(TypeError, match="no field named 'resolutoin'"):
        rm.OccupancyOptions(resolutoin=0.1)


def test_non_finite_points_are_counted_not_inserted(rm):
    m = rm.VoxelMap()
    pts = np.array([[1, 0, 0], [np.nan, 0, 0], [np.inf, 1, 1], [0, 1, 0]], np.float64)
    stats = m.insertPointCloud(pts, [0, 0, 0])
    assert (stats.scan.points, stats.scan.invalid, stats.map.points) == (2, 2, 2)
    with pytest.raises(ValueError, match="finite"):
        m.insertPointCloud(pts[:1], [np.nan, 0, 0])


def test_exports_are_atomic_and_name_the_path(rm, tmp_path):
    m = rm.VoxelMap()
    m.insertPointCloud(np.array([[1, 0, 0]], np.float32), [0, 0, 0])
    target = tmp_path / "map.pcd"
    target.write_text("the old map")
    rm.io.write(m, str(target))
    assert target.read_bytes().startswith(b"# .PCD v0.7")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.pcd"]  # no temporary left behind
    with pytest.raises(rm.FileError, match="no_such_folder"):
        rm.io.writeBt(m, str(tmp_path / "no_such_folder" / "map.bt"))
    with pytest.raises(ValueError, match="unknown map format"):
        rm.io.write(m, str(tmp_path / "map.xyz"))
    with pytest.raises(TypeError):
        rm.io.writeBt(rm.PointCloudMap(), str(tmp_path / "points.bt"))


def test_map_cloud_exports(rm, tmp_path):
    cloud = rm.io.MapCloud(np.array([[0, 0, 0], [1, 2, 3]], np.float32), np.array([[255, 0, 0], [0, 255, 0]], np.uint8),
                           origin=[100.0, 0.0, 0.0])
    np.testing.assert_array_equal(cloud.worldPoints(), [[100, 0, 0], [101, 2, 3]])
    rm.io.writePly(cloud, str(tmp_path / "c.ply"), rm.io.PlyEncoding.ascii)
    text = (tmp_path / "c.ply").read_text()
    assert "property uchar red" in text and "101 2 3 0 255 0" in text


def test_ot_load_and_continue_is_exact(rm, tum_folder, tmp_path):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    frames = [(tum[k], truth.at(tum.timestamp(k))) for k in range(len(tum))]
    options = rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05))
    first, whole = rm.OccupancyOctree(options), rm.OccupancyOctree(options)
    first.insertObservations(frames[:5], threads=1)
    whole.insertObservations(frames, threads=1)
    rm.io.writeOt(first, str(tmp_path / "first.ot"))
    rm.io.writeOt(whole, str(tmp_path / "whole.ot"))
    loaded = rm.io.readOt(str(tmp_path / "first.ot"), options)
    assert loaded.resolution == 0.05 and loaded.nodeCount() == first.nodeCount()
    loaded.insertObservations(frames[5:])
    rm.io.writeOt(loaded, str(tmp_path / "continued.ot"))
    assert (tmp_path / "continued.ot").read_bytes() == (tmp_path / "whole.ot").read_bytes()
    rm.io.writeBt(whole, str(tmp_path / "whole.bt"))
    from_bt = rm.io.readBt(str(tmp_path / "whole.bt"))
    # The same occupied space; the .bt, pruned as OctoMap's writeBinary prunes, holds it in fewer,
    # larger leaves.
    ours, theirs = whole.occupiedInBox([-5, -5, -5], [5, 5, 5]), from_bt.occupiedInBox([-5, -5, -5], [5, 5, 5])
    assert (from_bt.stateAt(ours["centre"]) == whole.stateAt(ours["centre"])).all()
    assert (from_bt.stateAt(theirs["centre"]) == whole.stateAt(theirs["centre"])).all()
    np.testing.assert_allclose((theirs["edge"] ** 3).sum(), (ours["edge"] ** 3).sum())


def test_damaged_bt_is_a_file_error(rm, tmp_path):
    m = rm.OccupancyOctree()
    m.insertPointCloud(np.random.default_rng(0).uniform(-3, 3, (2000, 3)), [0, 0, 0])
    good = tmp_path / "good.bt"
    rm.io.writeBt(m, str(good))
    bad = tmp_path / "bad.bt"
    bad.write_bytes(good.read_bytes()[:-7])
    with pytest.raises(rm.FileError) as error:
        rm.io.readBt(str(bad))
    assert error.value.path == str(bad) and error.value.offset is not None


def test_clouds_read_back_and_open3d_agrees(rm, tmp_path):
    rng = np.random.default_rng(9)
    points = rng.uniform(-10, 10, (3000, 3)).astype(np.float32)
    colours = rng.integers(0, 255, (3000, 3), dtype=np.uint8)
    cloud = rm.io.MapCloud(points, colours)
    for name, write in [("c.pcd", rm.io.writePcd), ("c.ply", rm.io.writePly)]:
        write(cloud, str(tmp_path / name))
        back = rm.io.read(str(tmp_path / name))
        np.testing.assert_array_equal(back.points, points)
        np.testing.assert_array_equal(back.colours, colours)
    o3d = pytest.importorskip("open3d", reason="open3d not installed (Debian: python3-open3d)")
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points.astype(np.float64)))
    pcd.colors = o3d.utility.Vector3dVector(colours / 255.0)
    for name, ascii in [("o3d-ascii.ply", True), ("o3d-binary.ply", False), ("o3d-ascii.pcd", True), ("o3d-binary.pcd", False)]:
        assert o3d.io.write_point_cloud(str(tmp_path / name), pcd, write_ascii=ascii)
        ours, theirs = rm.io.read(str(tmp_path / name)), o3d.io.read_point_cloud(str(tmp_path / name))
        np.testing.assert_allclose(ours.worldPoints(), np.asarray(theirs.points), rtol=0, atol=1e-6, err_msg=name)
        np.testing.assert_array_equal(ours.colours, np.rint(np.asarray(theirs.colors) * 255).astype(np.uint8), err_msg=name)


def test_read_dispatches_on_extension(rm, tmp_path):
    m = rm.ColourOctree()
    m.insertPointCloud(np.array([[1.0, 0, 0]]), [0, 0, 0], colours=np.array([[10, 20, 30]], np.uint8))
    rm.io.writeOt(m, str(tmp_path / "c.ot"))
    assert isinstance(rm.io.read(str(tmp_path / "c.ot")), rm.ColourOctree)
    rm.io.writeBt(m, str(tmp_path / "c.bt"))
    assert isinstance(rm.io.read(str(tmp_path / "c.bt")), rm.OccupancyOctree)
    with pytest.raises(ValueError, match="unknown map format"):
        rm.io.read(str(tmp_path / "c.xyz"))
    with pytest.raises(rm.FileError):
        rm.io.readPcd(str(tmp_path / "missing.pcd"))


def test_html_view_from_python(rm, tmp_path):
    import os
    if not (os.path.exists("/usr/share/javascript/three/three.min.js") or os.environ.get("RANGEMAP_THREE_JS")):
        pytest.skip("three.js (Debian libjs-three) not installed")
    m = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    m.insertPointCloud(np.random.default_rng(1).uniform(-2, 2, (500, 3)) + [4, 0, 0], [0, 0, 0])
    occupied = int(m.knownVoxels()["occupied"].sum())
    rm.io.writeHtmlView(m, str(tmp_path / "a.html"), trajectory=[[0, 0, 0], [0.5, 0, 0]], statistics=[("frames", "2")])
    rm.io.write(m, str(tmp_path / "b.html"))
    for name in ("a.html", "b.html"):
        page = (tmp_path / name).read_text(encoding="utf-8")
        assert f'"voxels":{occupied},' in page and "THREE.OrbitControls" in page
    with pytest.raises(TypeError):
        rm.io.writeHtmlView(rm.PointCloudMap(), str(tmp_path / "c.html"))


def test_voxel_map_ot_holds_every_known_voxels_log_odds(rm, tum_folder, tmp_path):
    # The voxel map's .ot is streamed from its blocks: OctoMap's tree read back from it holds
    # each known voxel's log-odds (pruned leaves hold their children's common value).
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    m = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    m.insertObservations([(tum[k], truth.at(tum.timestamp(k))) for k in range(3)])
    rm.io.write(m, str(tmp_path / "voxels.ot"))
    tree = rm.io.readOt(str(tmp_path / "voxels.ot"))
    known = m.knownVoxels()
    assert len(known["log_odds"]) > 10000
    centres = (known["index"].astype(np.float64) + 0.5) * 0.05
    np.testing.assert_allclose(tree.occupancyAt(centres), 1.0 / (1.0 + np.exp(-known["log_odds"].astype(np.float64))),
                               rtol=1e-6)


def test_pcd_viewpoint_is_the_sensor_pose(rm, tmp_path):
    header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
    path = tmp_path / "v.pcd"
    # w first: a quarter turn about z.
    path.write_text(header + "VIEWPOINT 1 2 3 0.70710678118654757 0 0 0.70710678118654757\nPOINTS 1\nDATA ascii\n1 0 0\n")
    pose = rm.io.readPcdViewpoint(str(path))
    assert (pose.x, pose.y, pose.z) == (1.0, 2.0, 3.0)
    assert abs(pose.yaw - np.pi / 2) < 1e-12
    path.write_text(header + "VIEWPOINT 0 0 0 3 0 0 0\nPOINTS 1\nDATA ascii\n1 0 0\n")
    with pytest.raises(rm.FileError, match="VIEWPOINT"):
        rm.io.readPcdViewpoint(str(path))


def test_top_view_png_draws_through_the_preview_module(rm, tmp_path):
    m = rm.VoxelMap()
    m.insertPointCloud(np.array([[1, 0, 0], [1, 1, 0.5], [2, 1, 1]], np.float32), [0, 0, 0])
    target = tmp_path / "top.png"
    rm.io.writeTopViewPng(m, m.resolution, str(target))
    assert target.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    # OpenCV imgproc draws it from a module loaded on the first preview, not at import.
    assert "librangemap_preview.so" in pathlib.Path("/proc/self/maps").read_text()
    with pytest.raises(rm.FileError, match="nothing to draw"):
        rm.io.writeTopViewPng(rm.VoxelMap(), 0.1, str(tmp_path / "empty.png"))

"""Planar laser scans from Python: a rawlog's observations of every kind with their odometry, a
2D scan as the points maps take, maps built from them byte for byte map-build's, and virtual
scans from depth images."""

import json
import math
import pathlib

import numpy as np
import pytest

SENA = "2006-01ENE-21-SENA_Telecom_Faculty_one_loop_only.rawlog"


def same_pose(a, b):
    return np.array_equal(a.translation(), b.translation()) and np.array_equal(a.rotation(), b.rotation())


def entries(rm, path):
    return list(rm.io.RawlogReader(str(path)).entries())


def test_entries_are_every_observation_with_the_odometry_so_far(rm, mrpt_data, map_build):
    got = entries(rm, mrpt_data / SENA)
    info = json.loads(map_build("--info", mrpt_data / SENA, "--json").stdout)
    assert len(got) == info["observations"]["CObservation2DRangeScan"] == 225
    assert all(isinstance(obs, rm.Observation2DRangeScan) for obs, _ in got)
    assert sum(odometry is not None for _, odometry in got) == info["observations_with_odometry"]
    assert got[0][1] is None  # nothing before the first action
    # Dead reckoning moves the robot around the faculty's loop and back near its start.
    path = np.array([odometry.translation() for _, odometry in got if odometry is not None])
    assert np.ptp(path[:, 0]) > 5 and np.ptp(path[:, 1]) > 5
    assert sum(len(obs) for obs, _ in got) == info["points3D"]
    # The reader's own iteration gives 3D scans only, and these are none.
    assert list(rm.io.RawlogReader(str(mrpt_data / SENA))) == []


def test_a_scan_as_points_is_its_rays_polar_ends(rm, mrpt_data):
    scan, _ = entries(rm, mrpt_data / SENA)[40]
    assert len(scan) == 361 and scan.aperture == pytest.approx(math.pi) and scan.rightToLeft
    angles = np.array([scan.getScanAngle(i) for i in range(len(scan))])
    np.testing.assert_allclose(angles[[0, 180, 360]], [-math.pi / 2, 0, math.pi / 2], atol=1e-6)
    valid = np.array([scan.isValidRay(i) for i in range(len(scan))])
    np.testing.assert_array_equal(valid, (scan.validRange != 0) & (scan.scan > 0))
    assert 0 < valid.sum() < len(scan)
    obs = scan.toRangeScan3D()
    points = obs.points3D
    r = scan.scan.astype(np.float64)
    expected = np.stack([r * np.cos(angles), r * np.sin(angles), np.zeros_like(r)], axis=1)
    np.testing.assert_allclose(points[valid], expected[valid], rtol=1e-5, atol=1e-5)
    np.testing.assert_array_equal(points[~valid], 0)
    assert same_pose(obs.sensorPose, scan.sensorPose) and obs.timestamp == scan.timestamp
    assert obs.freeRayEnds.shape == (0, 3)
    # Rays without a return as free space: one free end per such ray, along its own angle.
    free = scan.toRangeScan3D(rm.NoReturnRays(as_free_space=True)).freeRayEnds
    assert len(free) == np.count_nonzero(~valid)
    lengths = np.asarray(scan.freeRayLengths(rm.NoReturnRays(as_free_space=True)))[~valid]
    np.testing.assert_allclose(np.linalg.norm(free, axis=1), lengths, rtol=1e-5)
    np.testing.assert_allclose(np.arctan2(free[:, 1], free[:, 0]), angles[~valid], atol=1e-5)


def test_edited_scans_keep_their_arrays_in_step(rm):
    scan = rm.Observation2DRangeScan()
    scan.scan = np.array([1.0, 2.0, 0.0, 4.0], np.float32)
    np.testing.assert_array_equal(scan.validRange, [1, 1, 1, 1])
    scan.validRange = np.array([1, 0, 1, 1], np.uint8)
    assert [scan.isValidRay(i) for i in range(4)] == [True, False, False, True]
    with pytest.raises(ValueError, match="one value per ray"):
        scan.validRange = np.ones(3, np.uint8)
    with pytest.raises(ValueError, match="one value per ray"):
        scan.intensity = np.ones(5, np.int32)
    points = scan.toRangeScan3D().points3D
    assert points.shape == (4, 3) and np.count_nonzero(points.any(axis=1)) == 2


@pytest.mark.parametrize("free_no_return", [False, True])
def test_maps_of_a_laser_rawlog_equal_map_builds(rm, mrpt_data, map_build, tmp_path, free_no_return):
    """The loop a script writes over a 2D rawlog posed by its odometry gives map-build's map."""
    args = ["--free-no-return"] if free_no_return else []
    map_build(mrpt_data / SENA, "--poses", "odometry", "--resolution", "0.1", *args, "-o", tmp_path / "cpp.bt")
    voxels = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    no_return = rm.NoReturnRays(as_free_space=free_no_return)
    inserted = 0
    for scan, odometry in entries(rm, mrpt_data / SENA):
        if odometry is None:
            continue
        voxels.insertObservation(scan, odometry, no_return=no_return)
        inserted += 1
    assert inserted == 224
    rm.io.write(voxels, str(tmp_path / "py.bt"))
    assert pathlib.Path(tmp_path / "py.bt").read_bytes() == pathlib.Path(tmp_path / "cpp.bt").read_bytes()
    # The batch call takes the planar scans of (scan, odometry) pairs itself.
    batch = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    posed = ((scan, odometry) for scan, odometry in rm.io.RawlogReader(str(mrpt_data / SENA)).entries() if odometry is not None)
    assert batch.insertObservations(posed, no_return=no_return).frames_inserted == 224
    rm.io.write(batch, str(tmp_path / "batch.bt"))
    assert pathlib.Path(tmp_path / "batch.bt").read_bytes() == pathlib.Path(tmp_path / "cpp.bt").read_bytes()


def test_entries_of_velodyne_and_depth_rawlogs_are_3d_scans(rm, mrpt_data):
    velodyne = entries(rm, mrpt_data / "test_velodyne_VLP16.rawlog")
    assert len(velodyne) >= 1 and all(isinstance(obs, rm.Observation3DRangeScan) for obs, _ in velodyne)
    assert len(velodyne[0][0].points3D) > 10000
    rgbd = entries(rm, mrpt_data / "tests_rgbd.rawlog")
    assert [obs.points3D.shape for obs, _ in rgbd] == [obs.points3D.shape for obs in rm.io.RawlogReader(str(mrpt_data / "tests_rgbd.rawlog"))]


def test_virtual_scan_of_a_depth_frame(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    obs = tum[0]
    scan = rm.convertTo2DScan(obs)
    assert isinstance(scan, rm.Observation2DRangeScan)
    assert len(scan) == int(obs.cameraParams.ncols * 1.2)  # MRPT's default oversampling
    assert same_pose(scan.sensorPose, obs.sensorPose) and scan.timestamp == obs.timestamp
    valid = np.array([scan.isValidRay(i) for i in range(len(scan))])
    assert valid.mean() > 0.5
    np.testing.assert_array_equal(scan.scan[scan.validRange == 0], 2 * obs.maxRange)  # MRPT's mark for "nothing"
    # A valid ray's range is a depth of the frame's points in the sensor's horizontal band.
    assert np.all(scan.scan[valid] < obs.maxRange)
    assert np.all(scan.scan[valid] > 0.3)
    wider = rm.convertTo2DScan(obs, rm.Points3DTo2DScanOptions(angle_sup=0.3, angle_inf=0.3))
    # A taller band holds at least the points of the narrower one: every ray sees as near or nearer.
    both = valid & np.array([wider.isValidRay(i) for i in range(len(wider))])
    assert np.all(wider.scan[both] <= scan.scan[both] + 1e-6)
    with pytest.raises(ValueError):
        rm.convertTo2DScan(obs, rm.Points3DTo2DScanOptions(oversampling_ratio=0.5))

"""Observation3DRangeScan built from NumPy arrays, projected as the seed formulas say."""

import numpy as np
import pytest


def camera(rm, w=64, h=48):
    return rm.TCamera(w, h, 50.0, 52.0, w / 2 - 0.5, h / 2 + 0.25)


def test_uint16_depth_is_scaled_by_range_units(rm):
    depth = np.arange(48 * 64, dtype=np.uint16).reshape(48, 64)
    obs = rm.Observation3DRangeScan(rangeImage=depth, cameraParams=camera(rm), rangeUnits=0.0002)
    assert obs.hasRangeImage and obs.rangeImage.dtype == np.float32
    np.testing.assert_array_equal(obs.rangeImage, depth.astype(np.float32) * np.float32(0.0002))
    assert obs.cameraParams.ncols == 64 and obs.cameraParams.nrows == 48


def test_projection_follows_the_pinhole_formula(rm):
    rng = np.random.default_rng(7)
    depth = rng.uniform(0.5, 4.0, size=(48, 64)).astype(np.float32)
    depth[3, 5] = np.nan
    depth[10, 10] = 0.0
    depth[20, 30] = -1.0
    cam = camera(rm)
    obs = rm.Observation3DRangeScan(rangeImage=depth, cameraParams=cam)
    obs.project3DPointsFromDepthImage()
    pts = obs.points3D
    rows, cols = np.nonzero(np.isfinite(depth) & (depth > 0))  # row-major order, as MRPT compacts
    assert pts.shape == (rows.size, 3)
    d = depth[rows, cols].astype(np.float64)
    # Sensor frame: +X forward (the depth), +Y left, +Z up.
    expected = np.stack([d, -(cols - cam.cx) * d / cam.fx, -(rows - cam.cy) * d / cam.fy], axis=1)
    np.testing.assert_allclose(pts, expected, rtol=2e-6, atol=2e-6)
    np.testing.assert_array_equal(obs.points3D_idxs, np.stack([cols, rows], axis=1))
    lut_free = obs.clone()
    lut_free.project3DPointsFromDepthImage(use_lut=False)
    np.testing.assert_allclose(lut_free.points3D, pts, rtol=1e-6, atol=1e-6)


def test_images_round_trip_in_bgr(rm):
    bgr = np.random.default_rng(3).integers(0, 255, size=(48, 64, 3), dtype=np.uint8)
    obs = rm.Observation3DRangeScan(rangeImage=np.ones((48, 64), np.float32), cameraParams=camera(rm), intensityImage=bgr)
    np.testing.assert_array_equal(obs.intensityImage, bgr)
    obs.project3DPointsFromDepthImage(compute_colour=True)
    # Coinciding cameras: each point takes its own pixel, RGB from BGR.
    np.testing.assert_array_equal(obs.points3D_rgb, bgr.reshape(-1, 3)[:, ::-1])


def test_points_and_zone(rm):
    obs = rm.Observation3DRangeScan(rangeImage=np.full((48, 64), 2.0, np.float32), cameraParams=camera(rm))
    obs.project3DPointsFromDepthImage()
    zone = obs.getZoneAsObs(10, 20, 30, 40)
    assert zone.rangeImage.shape == (10, 10)
    assert zone.points3D.shape == (100, 3)
    assert zone.cameraParams.cx == pytest.approx(obs.cameraParams.cx - 30)
    obs.points3D = np.array([[1, 2, 3], [4, 5, 6]], dtype=np.float64)
    np.testing.assert_array_equal(obs.points3D, [[1, 2, 3], [4, 5, 6]])


def test_bad_arrays_are_value_errors(rm):
    with pytest.raises(ValueError, match="2-D"):
        rm.Observation3DRangeScan(rangeImage=np.zeros(10, np.float32))
    with pytest.raises(ValueError, match="intensityImage"):
        rm.Observation3DRangeScan(intensityImage=np.zeros((4, 4, 2), np.uint8))
    obs = rm.Observation3DRangeScan()
    with pytest.raises(ValueError, match="N×3"):
        obs.points3D = np.zeros((4, 2))
    with pytest.raises(RuntimeError):  # std::logic_error: nothing to project
        obs.project3DPointsFromDepthImage()


def test_tum_reader_frames(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder)
    assert len(tum) == 10
    first = tum[0]
    assert first.rangeImage.shape == (480, 640)
    assert first.intensityImage.shape == (480, 640, 3)
    assert first.rangeUnits == pytest.approx(1 / 5000)
    assert tum[-1].timestamp == rm.timestampFromUnixSeconds(tum.timestamp(9))
    assert sum(1 for _ in tum) == 10
    with pytest.raises(IndexError):
        tum[10]
    assert first.sensorPose.isApprox(rm.opticalFrameInSensorFrame().inverse(), 1e-12)

"""Maps built from Python are byte for byte the maps map-build (C++) writes from the same frames."""

import pathlib

import numpy as np
import pytest


def voxel_map(rm, **voxel_options):
    return rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05), **voxel_options))


def exact_octree(rm):
    return rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))


@pytest.fixture(scope="module")
def reference(tmp_path_factory, map_build, tum_folder):
    """map-build's .bt (voxel map), .bt (--octomap-exact) and .pcd of the shipped TUM frames."""
    out = tmp_path_factory.mktemp("cpp")
    map_build(tum_folder, "-o", out / "voxel.bt", "-o", out / "voxel.pcd", "-o", out / "voxel.ot")
    map_build(tum_folder, "--octomap-exact", "-o", out / "exact.bt", "-o", out / "exact.ot")
    return out


def same_bytes(a, b):
    return pathlib.Path(a).read_bytes() == pathlib.Path(b).read_bytes()


def test_reader_batch_equals_map_build(rm, tum_folder, reference, tmp_path):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    voxels = voxel_map(rm)
    result = voxels.insertObservations(tum)
    assert result.frames_inserted == 10 and result.frames_without_pose == 0
    rm.io.write(voxels, str(tmp_path / "voxel.bt"))
    rm.io.write(voxels, str(tmp_path / "voxel.pcd"))
    rm.io.writeOt(voxels, str(tmp_path / "voxel.ot"))
    for name in ("voxel.bt", "voxel.pcd", "voxel.ot"):
        assert same_bytes(tmp_path / name, reference / name), name

    octree = exact_octree(rm)
    octree.insertObservations(tum, tum.groundTruth(), threads=1)
    rm.io.writeBt(octree, str(tmp_path / "exact.bt"))
    rm.io.writeOt(octree, str(tmp_path / "exact.ot"))
    assert same_bytes(tmp_path / "exact.bt", reference / "exact.bt")
    assert same_bytes(tmp_path / "exact.ot", reference / "exact.ot")


def test_one_observation_at_a_time_equals_map_build(rm, tum_folder, reference, tmp_path):
    """The loop a script writes: frames from the reader, poses looked up in the ground truth."""
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    octree = exact_octree(rm)
    for k, obs in enumerate(tum):
        pose = truth.at(tum.timestamp(k), 0.1)
        stats = rm.insertObservationInto(octree, obs, pose)
        assert stats.scan.points + stats.scan.invalid == 640 * 480
    rm.io.writeBt(octree, str(tmp_path / "exact.bt"))
    assert same_bytes(tmp_path / "exact.bt", reference / "exact.bt")


def test_observations_from_numpy_equal_the_readers(rm, tum_folder, reference, tmp_path):
    """Observations rebuilt from plain arrays (depth counts, camera, pose) give the same map."""
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    observations, poses = [], []
    for k in range(len(tum)):
        original = tum[k]
        counts = np.rint(original.rangeImage / original.rangeUnits).astype(np.uint16)
        obs = rm.Observation3DRangeScan(rangeImage=counts, cameraParams=tum.camera, rangeUnits=original.rangeUnits,
                                        sensorPose=rm.opticalFrameInSensorFrame().inverse())
        np.testing.assert_array_equal(obs.rangeImage, original.rangeImage)
        observations.append(obs)
        poses.append(truth.at(tum.timestamp(k)))
    voxels = voxel_map(rm)
    voxels.insertObservations(observations, poses)
    rm.io.writeBt(voxels, str(tmp_path / "voxel.bt"))
    assert same_bytes(tmp_path / "voxel.bt", reference / "voxel.bt")
    pairs = voxel_map(rm)
    pairs.insertObservations(zip(observations, poses), threads=1)
    rm.io.writeBt(pairs, str(tmp_path / "pairs.bt"))
    assert same_bytes(tmp_path / "pairs.bt", reference / "voxel.bt")


def test_point_clouds_equal_observations(rm, tum_folder):
    """insertPointCloud of world points (float64) equals insertObservation of the same frame."""
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    by_obs, by_cloud = exact_octree(rm), exact_octree(rm)
    for k in range(3):
        obs, pose = tum[k], truth.at(tum.timestamp(k))
        by_obs.insertObservation(obs, pose)
        obs.project3DPointsFromDepthImage()
        sensor = pose + obs.sensorPose
        world = sensor.composePoint(obs.points3D.astype(np.float64))
        by_cloud.insertPointCloud(world, sensor.translation())
    probe = np.random.default_rng(5).uniform([-2, -2, 0], [2, 2, 3], size=(200000, 3))
    a, b = by_obs.occupancyAt(probe), by_cloud.occupancyAt(probe)
    known = ~np.isnan(a)
    assert known.sum() > 1000
    # The two differ only in where the float rounding happens (observation: in double from the
    # image; cloud: float sensor-frame points): nearly every probed voxel agrees exactly.
    assert np.mean(np.isnan(a) == np.isnan(b)) > 0.995
    agree = known & ~np.isnan(b)
    assert np.mean(a[agree] == b[agree]) > 0.99

"""Vectorised queries: the values OctoMap's update rule gives, and the same answers as the
one-point calls."""

import math

import numpy as np
import pytest


def logodds(p):
    return np.float32(math.log(p / (1 - p)))


def probability(l):
    return 1 / (1 + math.exp(-float(l)))


@pytest.fixture(params=["VoxelMap", "OccupancyOctree", "ColourOctree"])
def one_ray_map(rm, request):
    """One ray along +x from the origin to (1.02, 0.01, 0.01) at 0.1 m: ten free voxels, one hit."""
    occupancy = rm.OccupancyOptions(resolution=0.1)
    if request.param == "VoxelMap":
        m = rm.VoxelMap(rm.VoxelMapOptions(occupancy=occupancy, discretize=False))
    else:
        m = getattr(rm, request.param)(rm.OctreeOptions(occupancy=occupancy))
    stats = m.insertPointCloud(np.array([[1.02, 0.01, 0.01]], np.float32), [0.01, 0.01, 0.01])
    assert stats.map.occupied_updates == 1 and stats.map.free_updates == 10
    return m


def test_one_ray_has_octomaps_values(rm, one_ray_map):
    centres = np.array([[0.05 + 0.1 * i, 0.05, 0.05] for i in range(12)])
    occ = one_ray_map.occupancyAt(centres)
    p_miss, p_hit = probability(logodds(0.4)), probability(logodds(0.7))
    np.testing.assert_allclose(occ[:10], p_miss, rtol=1e-6)
    assert occ[10] == pytest.approx(p_hit, rel=1e-6)
    assert math.isnan(occ[11])
    np.testing.assert_array_equal(one_ray_map.stateAt(centres), [1] * 10 + [2, 0])
    assert one_ray_map.stateAt([1.05, 0.05, 0.05]) == rm.Occupancy.occupied
    assert one_ray_map.occupancyAt([1.5, 0.05, 0.05]) is None
    hit = one_ray_map.castRay([0.05, 0.05, 0.05], [1, 0, 0])
    np.testing.assert_allclose(hit, [1.05, 0.05, 0.05], atol=1e-9)
    assert one_ray_map.castRay([0.05, 0.05, 0.05], [1, 0, 0], 0.5) is None
    cells = one_ray_map.occupiedInBox([0, 0, 0], [2, 1, 1])
    np.testing.assert_allclose(cells["centre"], [[1.05, 0.05, 0.05]], atol=1e-9)
    np.testing.assert_allclose(cells["edge"], [0.1])


def test_octree_to_max_likelihood(rm):
    """OctoMap's toMaxLikelihood: each known voxel at the clamping bound of its state."""
    octree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    octree.insertPointCloud(np.array([[1.02, 0.01, 0.01]], np.float32), [0.01, 0.01, 0.01])
    centres = np.array([[0.05 + 0.1 * i, 0.05, 0.05] for i in range(12)])
    states = octree.stateAt(centres)
    octree.toMaxLikelihood()
    np.testing.assert_array_equal(octree.stateAt(centres), states)
    occ = octree.occupancyAt(centres)
    np.testing.assert_allclose(occ[:10], probability(logodds(0.1192)), rtol=1e-5)
    assert occ[10] == pytest.approx(probability(logodds(0.971)), rel=1e-5)
    assert math.isnan(occ[11])


def test_octree_point_cloud_rays(rm):
    """OctoMap's insertPointCloudRays: two rays through the same voxels give them two misses each."""
    octree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.1)))
    ends = np.array([[1.02, 0.01, 0.01], [1.03, 0.02, 0.02]], np.float32)
    stats = octree.insertPointCloudRays(ends, [0.01, 0.01, 0.01])
    assert stats.map.occupied_updates == 2 and stats.map.free_updates == 20
    centres = np.array([[0.05 + 0.1 * i, 0.05, 0.05] for i in range(11)])
    occ = octree.occupancyAt(centres)
    np.testing.assert_allclose(occ[:10], probability(2 * logodds(0.4)), rtol=1e-5)
    assert occ[10] == pytest.approx(probability(2 * logodds(0.7)), rel=1e-5)
    cut = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.1, max_range_m=2.0)))
    with pytest.raises(ValueError):
        cut.insertPointCloudRays(ends, [0.01, 0.01, 0.01])


@pytest.fixture(scope="module")
def tum_maps(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    voxels = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    octree = rm.OccupancyOctree(rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    voxels.insertObservations(tum)
    octree.insertObservations(tum)
    return voxels, octree


def test_batches_equal_single_calls(tum_maps):
    rng = np.random.default_rng(11)
    probe = rng.uniform([-1, -2, -0.5], [3, 2, 2.5], size=(20000, 3))
    for m in tum_maps:
        occ = m.occupancyAt(probe)
        assert np.count_nonzero(~np.isnan(occ)) > 500
        single = [m.occupancyAt(p) for p in probe[:3000]]
        np.testing.assert_array_equal(occ[:3000], [np.nan if v is None else v for v in single])
        np.testing.assert_array_equal(m.occupancyAt(probe, threads=1), occ)
        states = m.stateAt(probe)
        np.testing.assert_array_equal(states[:3000], [int(m.stateAt(p).value) for p in probe[:3000]])
        np.testing.assert_array_equal(states == 0, np.isnan(occ))


def test_ray_batches_equal_single_rays(tum_maps):
    rng = np.random.default_rng(12)
    directions = rng.normal(size=(500, 3))
    origin = np.array([1.3, 0.6, 1.5])
    for m in tum_maps:
        hits, found = m.castRays(origin, directions, 5.0)
        assert found.sum() > 20
        for d, h, f in zip(directions, hits, found):
            single = m.castRay(origin, d, 5.0)
            assert f == (single is not None)
            if f:
                np.testing.assert_array_equal(h, single)
            else:
                assert np.isnan(h).all()


def test_box_arrays_equal_the_visitor(tum_maps):
    for m in tum_maps:
        cells = m.occupiedInBox([0, -1, 0], [2, 1, 2])
        visited = []
        m.forEachOccupiedInBox([0, -1, 0], [2, 1, 2], lambda c, e, p: visited.append((*c, e, p)))
        assert len(visited) == len(cells["centre"]) > 100
        np.testing.assert_array_equal(np.array(visited)[:, :3], cells["centre"])
        assert (cells["probability"] >= 0.5).all()


def test_known_voxels(rm, tum_maps):
    voxels, _ = tum_maps
    known = voxels.knownVoxels()
    assert len(known["index"]) == voxels.knownVoxelCount()
    centres = (known["index"] + 0.5) * 0.05
    np.testing.assert_allclose(voxels.occupancyAt(centres), [probability(l) for l in known["log_odds"]], rtol=1e-6)
    np.testing.assert_array_equal(voxels.stateAt(centres) == 2, known["occupied"])


def test_bad_query_shapes(rm, tum_maps):
    voxels, _ = tum_maps
    with pytest.raises(ValueError, match="N×3"):
        voxels.occupancyAt(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="one origin"):
        voxels.castRays(np.zeros((2, 3)), np.ones((3, 3)))


def test_rendered_depth_agrees_with_per_pixel_rays(rm, tum_maps, tum_folder):
    """renderDepth from a frame's own camera pose sees, pixel by pixel, what castRays along the
    pixels' rays finds: nothing, or a voxel whose centre lies within a voxel diagonal of the depth."""
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    sensor_pose = tum.groundTruth().at(tum.timestamp(5)) + tum[5].sensorPose
    camera = rm.TCamera(160, 120, 130.0, 130.0, 79.5, 59.5)
    cols, rows = np.meshgrid(np.arange(160), np.arange(120))
    rays = np.stack([np.ones(cols.shape), -(cols - 79.5) / 130.0, -(rows - 59.5) / 130.0], axis=-1).reshape(-1, 3)
    rotation, origin = sensor_pose.rotation(), sensor_pose.translation()
    directions = rays @ rotation.T
    diagonal = math.sqrt(3) * 0.05
    for m in tum_maps:
        depth = m.renderDepth(camera, sensor_pose)
        assert depth.shape == (120, 160) and depth.dtype == np.float32
        np.testing.assert_array_equal(m.renderDepth(camera, sensor_pose, threads=1), depth)
        hits, found = m.castRays(origin, directions)
        assert found.sum() > 10000
        d = depth.reshape(-1).astype(np.float64)
        centre_depth = np.where(found, (np.nan_to_num(hits) - origin) @ rotation[:, 0], 0)
        agree = np.where(found, (d > 0) & (np.abs(centre_depth - d) <= diagonal), d == 0)
        assert agree.mean() > 0.995
        # Cut at 1.2 m along each ray: the same depths where the ray enters its voxel well before.
        near = m.renderDepth(camera, sensor_pose, max_range=1.2).reshape(-1)
        along = d * np.linalg.norm(rays, axis=1)
        assert ((near == 0) | (near == d)).all()
        assert (near[along > 1.2 + diagonal] == 0).all()
        np.testing.assert_array_equal(near[(d > 0) & (along < 1.2 - diagonal)], d[(d > 0) & (along < 1.2 - diagonal)])
        assert 0 < np.count_nonzero(near) < np.count_nonzero(d)


def test_render_depth_refuses_a_camera_that_cannot_project(rm, tum_maps):
    for m in tum_maps:
        with pytest.raises(ValueError, match="cannot project"):
            m.renderDepth(rm.TCamera(160, 120, 0.0, 130.0, 79.5, 59.5), rm.Pose3D())


def test_range_model_refuses_a_nan_std_error_naming_the_observation(rm, tum_folder):
    """The range model reads stdError (metadata, any value in a file): NaN is a ValueError that
    names the observation of the batch; the point-hit model takes the same observations."""
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    observations = [tum.load(0), tum.load(1)]
    observations[1].stdError = float("nan")
    poses = [rm.Pose3D(), rm.Pose3D()]
    ranged = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(
        resolution=0.05, sensor_model=rm.SensorModel.range_uncertainty)))
    with pytest.raises(ValueError, match="observation 1: range sensor model: the observation's stdError is nan"):
        ranged.insertObservations(observations, poses)
    # The same as (observation, pose) pairs from an iterable.
    with pytest.raises(ValueError, match="observation 1: range sensor model: the observation's stdError is nan"):
        ranged.insertObservations(iter(zip(observations, poses)))
    point = rm.VoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    assert point.insertObservations(observations, poses).frames_inserted == 2

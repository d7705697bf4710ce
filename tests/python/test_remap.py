"""Exact re-mapping from Python: after pose corrections and removals the map written to .bt is,
byte for byte, the map of a fresh build with the new poses (or without the removed scans)."""

import pytest


def frames(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    return [(obs, truth.at(tum.timestamp(k), 0.1)) for k, obs in enumerate(tum)]


def fresh_build(make_map, observations, poses, skip=()):
    m = make_map()
    for k, (obs, pose) in enumerate(zip(observations, poses)):
        if k not in skip:
            m.insertObservation(obs, pose)
    return m


def bt_bytes(rm, m, path):
    rm.io.writeBt(m, str(path))
    return path.read_bytes()


@pytest.fixture(params=["RemappableVoxelMap", "RemappableOctree"])
def kinds(rm, request):
    """(the remappable class, its options, a plain map of the same kind)."""
    occupancy = rm.OccupancyOptions(resolution=0.05)
    if request.param == "RemappableVoxelMap":
        options = rm.VoxelMapOptions(occupancy=occupancy)
        return rm.RemappableVoxelMap, options, lambda: rm.VoxelMap(options)
    options = rm.OctreeOptions(occupancy=occupancy)
    return rm.RemappableOctree, options, lambda: rm.OccupancyOctree(options)


def test_corrections_and_removals_equal_a_fresh_build(rm, tum_folder, kinds, tmp_path):
    remappable_class, options, make_map = kinds
    pairs = frames(rm, tum_folder)[:6]
    observations = [obs for obs, _ in pairs]
    poses = [pose for _, pose in pairs]
    remappable = remappable_class(options)
    for k, (obs, pose) in enumerate(pairs):
        assert remappable.insert(k, obs, pose)
    assert remappable.scanCount() == 6
    assert 0 < remappable.keptBytes() < 6 * 700_000

    # A loop closure's correction of the last two frames.
    for k in (4, 5):
        poses[k] = rm.Pose3D(0.03, -0.02, 0.01, 0.02, 0.0, 0.01).compose(poses[k])
    stats = remappable.updatePoses({4: poses[4], 5: poses[5]})
    assert stats.scans_retraced == 2 and stats.blocks_reset > 0 and stats.scans_kept == 6
    assert remappable.robotPose(5).translation() == pytest.approx(poses[5].translation())
    expected = bt_bytes(rm, fresh_build(make_map, observations, poses), tmp_path / "fresh.bt")
    assert bt_bytes(rm, remappable.map(), tmp_path / "remapped.bt") == expected

    snapshot = remappable.map()
    remappable.remove(2)
    assert bt_bytes(rm, remappable.map(), tmp_path / "removed.bt") == bt_bytes(
        rm, fresh_build(make_map, observations, poses, skip={2}), tmp_path / "fresh-removed.bt")
    assert bt_bytes(rm, snapshot, tmp_path / "snapshot.bt") == expected, "a map handed out changed with the re-mapping"


def test_spilled_scans_remap_exactly(rm, tum_folder, tmp_path):
    pairs = frames(rm, tum_folder)[:3]
    options = rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05))
    remappable = rm.RemappableVoxelMap(options, spill_folder=str(tmp_path / "kept"))
    for k, (obs, pose) in enumerate(pairs):
        remappable.insert(k, obs, pose)
    assert len(list((tmp_path / "kept").iterdir())) == 3
    poses = [pose for _, pose in pairs]
    poses[1] = rm.Pose3D(0.02, 0.0, 0.0, 0.01, 0.0, 0.0).compose(poses[1])
    remappable.updatePoses({1: poses[1]})
    fresh = fresh_build(lambda: rm.VoxelMap(options), [obs for obs, _ in pairs], poses)
    assert bt_bytes(rm, remappable.map(), tmp_path / "a.bt") == bt_bytes(rm, fresh, tmp_path / "b.bt")


def test_bad_ids_and_options_are_errors(rm, tum_folder):
    obs, pose = frames(rm, tum_folder)[0]
    remappable = rm.RemappableVoxelMap(rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05)))
    remappable.insert(3, obs, pose)
    with pytest.raises(ValueError):
        remappable.insert(3, obs, pose)
    with pytest.raises(IndexError):
        remappable.updatePoses({7: pose})
    with pytest.raises(IndexError):
        remappable.remove(7)
    uncertain = rm.OctreeOptions(occupancy=rm.OccupancyOptions(resolution=0.05, sensor_model=rm.SensorModel.range_uncertainty))
    with pytest.raises(ValueError):
        rm.RemappableOctree(uncertain)

"""Python threads query a map while another inserts into it: every answer is the map between two
whole scans (the binding's lock), and the result is the map of a single-threaded run."""

import threading

import numpy as np


def test_queries_during_insertion_see_whole_scans(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    frames = [(tum[k], truth.at(tum.timestamp(k))) for k in range(len(tum))]
    options = rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05))

    # The known-voxel count after each whole scan, from a run without readers.
    alone, counts_after_scan = rm.VoxelMap(options), {0}
    for obs, pose in frames:
        alone.insertObservation(obs, pose)
        counts_after_scan.add(alone.knownVoxelCount())

    shared = rm.VoxelMap(options)
    seen, errors, done = [], [], threading.Event()
    probe = np.random.default_rng(4).uniform([-1, -2, 0], [3, 2, 2.5], size=(50000, 3))

    def reader():
        try:
            while not done.is_set():
                seen.append(shared.knownVoxelCount())
                shared.occupancyAt(probe)
        except Exception as error:  # noqa: BLE001 - reported by the main thread
            errors.append(error)

    readers = [threading.Thread(target=reader) for _ in range(2)]
    for t in readers:
        t.start()
    for obs, pose in frames:
        shared.insertObservation(obs, pose)
    done.set()
    for t in readers:
        t.join()
    assert errors == []
    assert seen and set(seen) <= counts_after_scan
    np.testing.assert_array_equal(shared.occupancyAt(probe), alone.occupancyAt(probe))


def known_voxels_equal(a, b):
    ka, kb = a.knownVoxels(), b.knownVoxels()
    order_a, order_b = np.lexsort(ka["index"].T), np.lexsort(kb["index"].T)
    for field in ("index", "log_odds", "hit_count", "occupied"):
        np.testing.assert_array_equal(ka[field][order_a], kb[field][order_b])


def test_a_snapshot_is_the_map_when_taken_and_answers_during_insertion(rm, tum_folder):
    tum = rm.io.TumRgbdFolder(tum_folder, rm.io.TumRgbdOptions(colour=False))
    truth = tum.groundTruth()
    frames = [(tum[k], truth.at(tum.timestamp(k))) for k in range(len(tum))]
    first, rest = frames[: len(frames) // 2], frames[len(frames) // 2:]
    options = rm.VoxelMapOptions(occupancy=rm.OccupancyOptions(resolution=0.05))

    def built(from_frames):
        m = rm.VoxelMap(options)
        for obs, pose in from_frames:
            m.insertObservation(obs, pose)
        return m

    live = built(first)
    snap = live.snapshot()
    probe = np.random.default_rng(5).uniform([-1, -2, 0], [3, 2, 2.5], size=(50000, 3))
    at_snapshot = snap.occupancyAt(probe)
    answers, errors, done = [], [], threading.Event()

    def reader():
        try:
            while not done.is_set():
                answers.append(np.array_equal(snap.occupancyAt(probe), at_snapshot, equal_nan=True))
        except Exception as error:  # noqa: BLE001 - reported by the main thread
            errors.append(error)

    t = threading.Thread(target=reader)
    t.start()
    for obs, pose in rest:
        live.insertObservation(obs, pose)
    done.set()
    t.join()
    assert errors == [] and answers and all(answers)
    assert not np.array_equal(live.occupancyAt(probe), at_snapshot, equal_nan=True)  # the reader had something to miss
    # The snapshot stayed the map of the first frames; the live map went on to all of them.
    known_voxels_equal(snap, built(first))
    known_voxels_equal(live, built(frames))
    assert snap.knownVoxelCount() < live.knownVoxelCount()
    # Writing into the snapshot leaves the live map alone.
    snap.insertObservation(*rest[0])
    known_voxels_equal(live, built(frames))

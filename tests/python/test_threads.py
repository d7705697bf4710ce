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

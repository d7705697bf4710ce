#pragma once

#include <rangemap/integration/InsertObservation.h>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace rangemap {

/// An observation with the robot pose it was taken at. Instead of the observation itself it may
/// carry `load`, which reads it (e.g. decodes its images) on a worker thread.
struct PosedObservation {
  std::shared_ptr<const Observation3DRangeScan> observation;
  Pose3D robotPose;
  std::function<std::shared_ptr<const Observation3DRangeScan>()> load = {};
  /// Instead of an observation: the end points in the world frame with their sensor origin,
  /// made on a worker thread (robotPose is then not used). See WorldPoints.
  std::function<WorldPoints()> world_points = {};
  /// Where the observation comes from (a file, a record of a log), for messages: a
  /// std::invalid_argument from building or inserting its scan (a σ the range model cannot
  /// take, say) is thrown again with this in front.
  std::string label = {};
};

struct BatchInsertOptions {
  /// Threads for building scans (projection, transforms); 0: all hardware threads.
  int threads = 0;
  /// Observations in flight at once: bounds memory whatever the length of the input. 0: as
  /// many as the threads, enough to keep every thread busy, since insertion itself runs on all of
  /// them (a thread that has built its scan helps insert the one before); more only adds cold
  /// megabytes of scans and images, whose first touch costs page faults (a third scan in flight
  /// on 2 threads made map-build slower, not faster).
  std::size_t in_flight = 0;
  InsertObservationOptions insert;
  /// Polled between observations; once it returns true, observations not yet inserted are
  /// dropped and the call returns (the map holds the ones inserted before).
  std::function<bool()> cancelled = {};
};

/// A map that casts a scan's rays apart from applying them (VoxelMap::castScan, a const call that
/// may run beside an insertion): the pipeline casts each scan on the thread that built it, and
/// the map applies the casts in input order.
template <class M>
concept CastsScans = requires(M& map, const Scan& scan, InsertStats* stats) {
  map.insertScan(scan, std::as_const(map).castScan(scan), stats);
};

namespace detail {
template <class M>
struct ScanCastOf {
  using type = std::monostate;
};
template <CastsScans M>
struct ScanCastOf<M> {
  using type = decltype(std::declval<const M&>().castScan(std::declval<const Scan&>()));
};
}  // namespace detail

/// Inserts a stream of observations: `next()` yields them in order (nothing at the end). Loading
/// (PosedObservation::load), scan building and, for a map that CastsScans, ray casting run on
/// many threads while earlier ones are inserted; insertion itself runs in input order, one scan at
/// a time, so the map is the same for any thread count. `next` is called from one thread at a
/// time. Returns the summed statistics.
template <MetricMap Map>
ObservationInsertStats insertObservations(Map& map, const std::function<std::optional<PosedObservation>()>& next,
                                          const BatchInsertOptions& options = {}) {
  struct Job {
    PosedObservation input;
    Scan scan;
    ScanBuildStats built;
    typename detail::ScanCastOf<Map>::type cast;
  };
  ObservationInsertStats total;
  // Finished jobs are handed back to the first stage, so their scans keep their capacity: a
  // frame's megabytes of points are not allocated (and faulted in) afresh every time.
  std::vector<std::shared_ptr<Job>> spare;
  std::mutex spare_mutex;
  ScanFields fields = scanFieldsOf(map);
  // Found on the threads that build scans, while the map inserts earlier ones.
  fields.end_voxels = endVoxelGridOf(map);
  const Eigen::Vector3d origin = map.mapOrigin();
  bool depth_images = false;
  if constexpr (DepthImageMap<Map>) depth_images = map.wantsDepthImages();
  auto buildJobScan = [&](Job& job) {
    if (job.input.world_points) {
      job.built = buildScan(job.input.world_points(), origin, fields, job.scan);
      return;
    }
    if (!job.input.observation) job.input.observation = job.input.load();
    if (depth_images) {
      job.input.observation->load();  // the image is inserted whole, in the last stage
      return;
    }
    job.built = buildScan(*job.input.observation, job.input.robotPose, origin, fields, options.insert.noise, job.scan);
    job.input.observation.reset();  // free the images as soon as the scan exists
  };
  // Casting reads none of the map's voxels: it runs here, beside the insertion of earlier scans,
  // so that the in-order stage only applies (on 2 threads its serial parts left the other thread
  // idle when it also cast).
  auto castJobScan = [&](Job& job) {
    if constexpr (CastsScans<Map>) {
      if (!depth_images || job.input.world_points) job.cast = std::as_const(map).castScan(job.scan);
    }
  };
  // A std::invalid_argument from building or inserting a job's scan, thrown again with the
  // job's label in front.
  auto labelled = [](const Job& job, const auto& step) {
    try {
      step();
    } catch (const std::invalid_argument& e) {
      if (job.input.label.empty()) throw;
      throw std::invalid_argument(job.input.label + ": " + e.what());
    }
  };
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        options.in_flight > 0 ? options.in_flight : static_cast<std::size_t>(threads),
        tbb::make_filter<void, std::shared_ptr<Job>>(tbb::filter_mode::serial_in_order,
                                                     [&](tbb::flow_control& fc) -> std::shared_ptr<Job> {
                                                       auto item = next();
                                                       if (!item) {
                                                         fc.stop();
                                                         return nullptr;
                                                       }
                                                       std::shared_ptr<Job> job;
                                                       {
                                                         const std::lock_guard<std::mutex> lock(spare_mutex);
                                                         if (!spare.empty()) {
                                                           job = std::move(spare.back());
                                                           spare.pop_back();
                                                         }
                                                       }
                                                       if (!job) job = std::make_shared<Job>();
                                                       job->input = std::move(*item);
                                                       job->built = {};
                                                       return job;
                                                     }) &
            tbb::make_filter<std::shared_ptr<Job>, std::shared_ptr<Job>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Job> job) {
                  if (options.cancelled && options.cancelled()) return job;
                  labelled(*job, [&] {
                    buildJobScan(*job);
                    castJobScan(*job);
                  });
                  return job;
                }) &
            tbb::make_filter<std::shared_ptr<Job>, void>(tbb::filter_mode::serial_in_order,
                                                         [&](std::shared_ptr<Job> job) {
                                                           if (options.cancelled && options.cancelled()) return;
                                                           InsertStats inserted;
                                                           bool changed = false;
                                                           labelled(*job, [&] {
                                                             if (!depth_images || job->input.world_points ||
                                                                 !insertDepthImageIfWanted(map, *job->input.observation, job->input.robotPose,
                                                                                           options.insert.noise, job->built, inserted, changed)) {
                                                               if constexpr (CastsScans<Map>) {
                                                                 map.insertScan(job->scan, std::move(job->cast), &inserted);
                                                               } else {
                                                                 map.insertScan(job->scan, &inserted);
                                                               }
                                                             }
                                                           });
                                                           total.scan += job->built;
                                                           total.map += inserted;
                                                           job->input = {};
                                                           const std::lock_guard<std::mutex> lock(spare_mutex);
                                                           spare.push_back(std::move(job));
                                                         }));
  });
  return total;
}

/// The same over observations and robot poses held in memory (equal lengths).
template <MetricMap Map>
ObservationInsertStats insertObservations(Map& map, std::span<const std::shared_ptr<const Observation3DRangeScan>> observations,
                                          std::span<const Pose3D> robotPoses, const BatchInsertOptions& options = {}) {
  if (observations.size() != robotPoses.size()) {
    throw std::invalid_argument("insertObservations: " + std::to_string(observations.size()) + " observations but " +
                                std::to_string(robotPoses.size()) + " poses");
  }
  std::size_t i = 0;
  return insertObservations(map, std::function<std::optional<PosedObservation>()>([&]() -> std::optional<PosedObservation> {
                              if (i == observations.size()) return std::nullopt;
                              const std::size_t k = i++;
                              return PosedObservation{observations[k], robotPoses[k], {}, {}, "observation " + std::to_string(k)};
                            }),
                            options);
}

}  // namespace rangemap

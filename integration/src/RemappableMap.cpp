#include <rangemap/integration/RemappableMap.h>

#include "KeptBlobs.h"

#include <rangemap/files/FileError.h>

#include <zstd.h>

#include <algorithm>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

namespace rangemap {
namespace {

/// Bytes compressed with zstd (level 1: a depth frame in a few milliseconds), with zstd's
/// checksum, so that a spill file changed on disk fails to decompress instead of giving another
/// scan; and back.
std::vector<char> compress(const void* data, std::size_t size) {
  const std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> context(ZSTD_createCCtx(), &ZSTD_freeCCtx);
  if (!context) throw std::bad_alloc();
  ZSTD_CCtx_setParameter(context.get(), ZSTD_c_compressionLevel, 1);
  ZSTD_CCtx_setParameter(context.get(), ZSTD_c_checksumFlag, 1);
  std::vector<char> out(ZSTD_compressBound(size));
  const std::size_t n = ZSTD_compress2(context.get(), out.data(), out.size(), data, size);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("RemappableMap: zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  out.shrink_to_fit();
  return out;
}

/// `from`: the spill file the bytes were read from, named when they do not decompress.
void decompress(const std::vector<char>& in, void* data, std::size_t size, const std::filesystem::path& from) {
  const std::size_t n = ZSTD_decompress(data, size, in.data(), in.size());
  if (ZSTD_isError(n) || n != size) {
    if (!from.empty()) throw FileError(from.string(), "a kept scan that does not decompress to its size (the file was changed)");
    throw std::logic_error("RemappableMap: a kept scan does not decompress to its size");
  }
}

template <class Updates>
void addBlocks(const Updates& updates, std::unordered_set<std::uint64_t>& blocks) {
  for (const auto& b : updates.blocks) blocks.insert(b.key);
}

void checkRecordable(const VoxelMapOptions& options) {
  if (options.insertion == VoxelInsertion::projective) {
    throw std::invalid_argument("RemappableVoxelMap: re-mapping replays ray-cast scans; projective insertion is not supported");
  }
}

void checkRecordable(const OctreeOptions& options) {
  if (options.occupancy.sensor_model == SensorModel::range_uncertainty) {
    throw std::invalid_argument("RemappableOctree: re-mapping replays OctoMap's sensor model; range_uncertainty is not supported");
  }
}

}  // namespace

/// A scan as the map keeps it: the observation without its range image and points, which are
/// kept compressed beside it or in a spill file (to trace it again under a new pose), the robot
/// pose, and the record of its updates (to replay it without tracing).
template <class Map>
struct RemappableMap<Map>::Kept {
  Observation3DRangeScan observation;
  Eigen::Index rows = 0, cols = 0;
  detail::KeptBlobs blobs;
  std::filesystem::path spill_file;  // where the blobs are when not in memory
  std::size_t point_count = 0;
  int intensity_rows = 0, intensity_cols = 0, intensity_type = 0;
  Pose3D robot_pose;
  decltype(std::declval<Map&>().traceScan(std::declval<const Scan&>())) updates;  // what the scan does to the map at robot_pose

  /// Keeps what buildScan reads: the intensity image only for maps that fuse colour.
  Kept(const Observation3DRangeScan& obs, const Pose3D& pose, bool colour) : observation(obs), robot_pose(pose) {
    keepIntensity(colour);
    observation.confidenceImage.release();  // scans are built without it
    rows = observation.rangeImage.rows(), cols = observation.rangeImage.cols();
    blobs.range_image = compress(observation.rangeImage.data(), std::size_t(observation.rangeImage.size()) * sizeof(float));
    observation.rangeImage.resize(0, 0);
    point_count = observation.points3D_x.size();
    std::vector<float> xyz;
    xyz.reserve(3 * point_count);
    for (const auto* axis : {&observation.points3D_x, &observation.points3D_y, &observation.points3D_z}) {
      xyz.insert(xyz.end(), axis->begin(), axis->end());
    }
    blobs.points = compress(xyz.data(), xyz.size() * sizeof(float));
    for (auto* axis : {&observation.points3D_x, &observation.points3D_y, &observation.points3D_z}) std::vector<float>().swap(*axis);
  }

  void keepIntensity(bool colour) {
    cv::Mat& image = observation.intensityImage;
    if (colour && !image.empty()) {
      const cv::Mat continuous = image.isContinuous() ? image : image.clone();
      intensity_rows = continuous.rows, intensity_cols = continuous.cols, intensity_type = continuous.type();
      blobs.intensity = compress(continuous.data, continuous.total() * continuous.elemSize());
    }
    image.release();
  }

  Kept(const Kept&) = delete;
  Kept& operator=(const Kept&) = delete;
  ~Kept() {
    std::error_code ignored;
    if (!spill_file.empty()) std::filesystem::remove(spill_file, ignored);
  }

  /// Moves the blobs out of memory into `file`.
  void spill(const std::filesystem::path& file) {
    detail::writeKeptBlobs(file, blobs);
    spill_file = file;
    blobs = {};
  }

  /// The observation as it was inserted (as far as buildScan reads it).
  Observation3DRangeScan restored() const {
    const detail::KeptBlobs read = spill_file.empty() ? detail::KeptBlobs{} : detail::readKeptBlobs(spill_file);
    const detail::KeptBlobs& b = spill_file.empty() ? blobs : read;
    Observation3DRangeScan obs = observation;
    if (!b.intensity.empty()) {
      obs.intensityImage.create(intensity_rows, intensity_cols, intensity_type);
      decompress(b.intensity, obs.intensityImage.data, obs.intensityImage.total() * obs.intensityImage.elemSize(), spill_file);
    }
    obs.rangeImage.resize(rows, cols);
    decompress(b.range_image, obs.rangeImage.data(), std::size_t(obs.rangeImage.size()) * sizeof(float), spill_file);
    std::vector<float> xyz(3 * point_count);
    decompress(b.points, xyz.data(), xyz.size() * sizeof(float), spill_file);
    const auto n = std::ptrdiff_t(point_count);
    obs.points3D_x.assign(xyz.begin(), xyz.begin() + n);
    obs.points3D_y.assign(xyz.begin() + n, xyz.begin() + 2 * n);
    obs.points3D_z.assign(xyz.begin() + 2 * n, xyz.end());
    return obs;
  }

  std::size_t bytes() const {
    return sizeof(*this) + blobs.bytes() + updates.bytes() + observation.points3D_rgb.capacity() * sizeof(RGB8) +
           observation.points3D_intensity.capacity() * sizeof(float) +
           observation.freeRayEnds.capacity() * sizeof(Eigen::Vector3f);
  }
};

template <class Map>
RemappableMap<Map>::RemappableMap(const Options& options, const Eigen::Vector3d& map_origin, const InsertObservationOptions& insert,
                                  std::filesystem::path spill_folder)
    : map_((checkRecordable(options), std::make_unique<Map>(options, map_origin))), insert_(insert), spill_folder_(std::move(spill_folder)) {
  std::error_code error;
  if (!spill_folder_.empty() && !std::filesystem::is_directory(spill_folder_) && !std::filesystem::create_directories(spill_folder_, error)) {
    throw FileError(spill_folder_.string(), "cannot create the spill folder: " + error.message());
  }
}

template <class Map>
RemappableMap<Map>::~RemappableMap() = default;
template <class Map>
RemappableMap<Map>::RemappableMap(RemappableMap&&) noexcept = default;
template <class Map>
RemappableMap<Map>& RemappableMap<Map>::operator=(RemappableMap&&) noexcept = default;

template <class Map>
std::size_t RemappableMap<Map>::scanCount() const { return scans_.size(); }

template <class Map>
const Pose3D& RemappableMap<Map>::robotPose(ScanId id) const {
  return kept(id).robot_pose;
}

template <class Map>
std::size_t RemappableMap<Map>::keptBytes() const {
  std::size_t n = 0;
  for (const auto& [id, kept] : scans_) n += kept->bytes();
  return n;
}

template <class Map>
const typename RemappableMap<Map>::Kept& RemappableMap<Map>::kept(ScanId id) const {
  const auto it = scans_.find(id);
  if (it == scans_.end()) throw std::out_of_range("RemappableMap: no scan " + std::to_string(id));
  return *it->second;
}

template <class Map>
typename RemappableMap<Map>::Kept& RemappableMap<Map>::kept(ScanId id) {
  return const_cast<Kept&>(std::as_const(*this).kept(id));
}

template <class Map>
const Scan& RemappableMap<Map>::scanOf(const Kept& k, const Pose3D& robot_pose) {
  buildScan(k.restored(), robot_pose, map_->mapOrigin(), scanFieldsOf(*map_), insert_.noise, scan_);
  return scan_;
}

template <class Map>
bool RemappableMap<Map>::insert(ScanId id, const Observation3DRangeScan& obs, const Pose3D& robot_pose) {
  if (!scans_.empty() && id <= scans_.rbegin()->first) {
    throw std::invalid_argument("RemappableMap: scan id " + std::to_string(id) + " is not larger than every id so far");
  }
  obs.load();  // an externally stored observation: keep its data, not just its file names
  auto k = std::make_unique<Kept>(obs, robot_pose, scanFieldsOf(*map_).colours);
  if (!spill_folder_.empty()) k->spill(spill_folder_ / ("scan-" + std::to_string(id) + ".kept"));
  buildScan(obs, robot_pose, map_->mapOrigin(), scanFieldsOf(*map_), insert_.noise, scan_);
  k->updates = map_->traceScan(scan_);
  const bool changed = map_->applyScanUpdates(k->updates);
  scans_.emplace(id, std::move(k));
  return changed;
}

template <class Map>
RemapStats RemappableMap<Map>::updatePoses(const std::map<ScanId, Pose3D>& robot_poses) {
  // Every scan is traced under its new pose before anything changes: an unknown id or a spill
  // file that cannot be read leaves the map as it was.
  std::vector<decltype(Kept::updates)> traced;
  for (const auto& [id, pose] : robot_poses) traced.push_back(map_->traceScan(scanOf(kept(id), pose)));
  std::unordered_set<std::uint64_t> dirty;
  std::unordered_set<ScanId> changed;
  auto next = traced.begin();
  for (const auto& [id, pose] : robot_poses) {
    Kept& k = kept(id);
    addBlocks(k.updates, dirty);  // under the old pose
    k.robot_pose = pose;
    k.updates = std::move(*next++);
    addBlocks(k.updates, dirty);  // under the new one
    changed.insert(id);
  }
  RemapStats stats = replay(dirty, changed);
  stats.scans_retraced = changed.size();
  return stats;
}

template <class Map>
RemapStats RemappableMap<Map>::remove(ScanId id) {
  const auto it = scans_.find(id);
  if (it == scans_.end()) throw std::out_of_range("RemappableMap: no scan " + std::to_string(id));
  std::unordered_set<std::uint64_t> dirty;
  addBlocks(it->second->updates, dirty);
  scans_.erase(it);
  return replay(dirty, {});
}

template <class Map>
RemapStats RemappableMap<Map>::replay(const std::unordered_set<std::uint64_t>& dirty, const std::unordered_set<ScanId>& changed) {
  RemapStats stats;
  stats.blocks_reset = dirty.size();
  map_->eraseBlocks(dirty);
  for (auto& [id, k] : scans_) {
    const auto& blocks = k->updates.blocks;
    const bool reaches = changed.contains(id) ||
                         std::any_of(blocks.begin(), blocks.end(), [&](const auto& b) { return dirty.contains(b.key); });
    if (!reaches) continue;
    map_->applyScanUpdates(k->updates, &dirty);
    ++stats.scans_replayed;
  }
  stats.scans_kept = scans_.size();
  return stats;
}

template class RemappableMap<VoxelMap>;
template class RemappableMap<OccupancyOctree>;

}  // namespace rangemap

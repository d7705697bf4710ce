#pragma once

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyOptions.h>
#include <rangemap/maps/Scan.h>
#include <rangemap/maps/VoxelIndex.h>
#include <rangemap/observation/Pose3D.h>
#include <rangemap/observation/RangeImage.h>
#include <rangemap/observation/TCamera.h>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <unordered_map>

namespace rangemap {
namespace detail {
class VoxelUpdateSet;
}  // namespace detail

/// One voxel of a VoxelMap (8 bytes; its colour, when the map keeps colour, is stored beside
/// it: see VoxelMap::colourOf).
struct Voxel {
  float log_odds = 0.0f;        ///< occupancy log-odds, clamped to the options' bounds
  std::uint16_t hit_count = 0;  ///< occupied updates so far (saturates at 65535)
  bool known = false;           ///< observed at least once
};
static_assert(sizeof(Voxel) == 8, "a voxel is meant to take 8 bytes");

/// rangemap's own sparse voxel grid: blocks of 8×8×8 voxels in a hash map, float log-odds, a
/// hit count and an optional colour per voxel. The fast path for large scans and LiDAR.
///
/// Ray-cast insertion (insertScan) follows the same contract as OccupancyOctree, with two
/// stated differences: end points are discretised by default (one ray per distinct end voxel,
/// to its centre, as OctoMap's discretize=true and Bonxai do; setDiscretize(false) casts every
/// ray to its exact end point), and a ray cut at max_range also clears the voxel where it is cut
/// (OctoMap never clears it). Each voxel is updated at most once per scan and occupied wins.
/// With the range_uncertainty sensor model (scans with sigmas), free space stops
/// sigma_extent·σ short of the measured range r, and a voxel within ±sigma_extent·σ of r gets
/// l_miss + (l_hit − l_miss)·exp(−½(Δ/σ)²), Δ its distance to r along the ray: a hit at the
/// surface, close to a miss at the band's edges. Where several rays' bands cover a voxel in one
/// scan it gets their mean (one update per voxel and scan); a band voxel takes no plain miss.
///
/// Projective insertion (insertDepthImage) takes an organised depth image instead: every
/// voxel in the camera's view frustum is projected into the image once and compared with the
/// measured depth there.
///
/// Colour fusion: an occupied voxel's colour is the running mean over all its hits of the mean
/// colour of the scan's points in it.
///
/// Thread-safety: const queries may run concurrently with each other, never with an insertion;
/// an insertion uses `threads` threads internally.
class VoxelMap {
 public:
  static constexpr int kBlockBits = 3;
  static constexpr int kBlockSize = 1 << kBlockBits;
  static constexpr int kBlockVoxels = kBlockSize * kBlockSize * kBlockSize;
  struct Block {
    std::array<Voxel, kBlockVoxels> voxels;
    /// The running mean colour of each voxel's hits; allocated with the block's first colour,
    /// so maps without colour do not pay for it.
    std::unique_ptr<std::array<RGB8, kBlockVoxels>> colours;
  };

  explicit VoxelMap(const OccupancyOptions& options = {}, const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());

  /// Ray-cast insertion of a scan; returns whether any voxel was updated.
  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);

  /// Projective insertion of an organised depth image seen from T_map_sensor (sensor frame:
  /// +X forward). Only voxels whose centres lie in the view frustum are visited (one interval
  /// per column of voxels). A voxel whose centre projects into the square of a valid pixel of
  /// depth D, at depth z, is
  /// free when z < D − margin and occupied when |z − D| ≤ margin, where margin is half a voxel
  /// diagonal or sigma_extent·σ (range_uncertainty), whichever is larger. Voxels beyond
  /// max_range, behind the surface, or on invalid pixels are left alone.
  bool insertDepthImage(const RangeImage& depth, const TCamera& camera, bool range_is_depth,
                        const Pose3D& T_map_sensor, float sigma = 0.0f, InsertStats* stats = nullptr);

  void setDiscretize(bool on) { discretize_ = on; }
  void setColour(bool on) { colour_ = on; }
  void setThreads(int threads) { threads_ = threads; }
  /// The per-point fields this map uses.
  ScanFields scanFields() const { return {colour_, options_.sensor_model == SensorModel::range_uncertainty}; }

  const OccupancyOptions& options() const { return options_; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  double resolution() const { return options_.resolution; }

  // ---- queries (map-frame coordinates) --------------------------------------------------
  const Voxel* voxel(const VoxelIndex& index) const;
  /// The running mean colour of a known voxel's hits; nothing for an unknown voxel or when no
  /// colour was ever fused into its block.
  std::optional<RGB8> colourOf(const VoxelIndex& index) const;
  std::optional<VoxelIndex> indexOf(const Eigen::Vector3d& p) const;
  Eigen::Vector3d centreOf(const VoxelIndex& index) const;
  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  /// Centre of the first occupied voxel along the ray within max_range (< 0: 1000 voxels).
  std::optional<Eigen::Vector3d> castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                         double max_range) const;
  void forEachOccupiedInBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                            const std::function<void(const Eigen::Vector3d&, double, double)>& visit) const;
  /// Calls visit(index, voxel) for every known voxel.
  void forEachKnownVoxel(const std::function<void(const VoxelIndex&, const Voxel&)>& visit) const;
  /// Calls visit(first, block) for every allocated block, in no set order: the voxel at offset
  /// x | y << 3 | z << 6 of block.voxels is first + (x, y, z). For exporters that walk blocks in
  /// an order of their own.
  void forEachBlock(const std::function<void(const VoxelIndex& first, const Block& block)>& visit) const;
  std::size_t knownVoxelCount() const;
  std::size_t blockCount() const { return blocks_.size(); }
  std::size_t memoryUsage() const;
  bool isOccupied(const Voxel& v) const { return v.known && v.log_odds >= occupied_log_odds_; }

 private:
  Block& blockAt(std::uint64_t key);
  Voxel& touch(const VoxelIndex& index);
  void applyFree(Voxel& v) const;
  /// Adds a log-odds update to an occupied-side voxel (counted as a hit when positive).
  void applyHit(Voxel& v, float update) const;
  /// Applies a scan's de-duplicated updates: a miss to each free voxel, hit_update(v) to each
  /// occupied one.
  void applyUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update);
  void fuseColours(const Scan& scan);
  static std::uint64_t blockKey(const VoxelIndex& index);

  OccupancyOptions options_;
  Eigen::Vector3d map_origin_;
  double inv_resolution_;
  float hit_, miss_, clamp_min_, clamp_max_, occupied_log_odds_;
  bool discretize_ = true;
  bool colour_ = false;
  int threads_ = 0;
  std::unordered_map<std::uint64_t, std::unique_ptr<Block>> blocks_;
  std::vector<std::uint64_t> end_buffer_;  // scratch of insertScan: each point's end voxel
  // The block of the last touch(): updates come in raster order, mostly within one block.
  std::uint64_t last_key_ = ~std::uint64_t{0};
  Block* last_block_ = nullptr;
};

}  // namespace rangemap

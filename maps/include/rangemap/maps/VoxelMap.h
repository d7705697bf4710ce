#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/core/RGB8.h>
#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/CastScan.h>
#include <rangemap/maps/DepthImageView.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyMap.h>
#include <rangemap/maps/OccupancyOptions.h>
#include <rangemap/maps/Scan.h>
#include <rangemap/maps/ScanUpdates.h>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace rangemap {
namespace detail {
class BlockPool;
class VoxelUpdateSet;
}  // namespace detail

/// One voxel of a VoxelMap, as queries hand it out (by value: a block stores its voxels' fields
/// in separate arrays, see VoxelMap::Block).
struct Voxel {
  float log_odds = 0.0f;        ///< occupancy log-odds, clamped to the options' bounds
  std::uint16_t hit_count = 0;  ///< occupied updates so far (saturates at 65535)
  bool known = false;           ///< observed at least once
};

/// How a VoxelMap takes an observation that comes with an organised depth image.
enum class VoxelInsertion {
  ray_casting,  ///< cast a ray to every end point (insertScan)
  projective,   ///< project every voxel of the view frustum into the image (insertDepthImage)
};

/// A VoxelMap's options: the occupancy update and how scans are inserted.
struct VoxelMapOptions {
  OccupancyOptions occupancy;
  /// One ray per distinct end voxel, to its centre (OctoMap's discretize=true); false casts
  /// every ray to its exact end point.
  bool discretize = true;
  /// Fuse the scans' colours into occupied voxels.
  bool colour = false;
  /// Threads an insertion, and writing the map as .bt or .ot, uses; 0: all of the caller's arena.
  int threads = 0;
  /// Chosen by insertObservationInto for observations with an organised depth image; scans
  /// without one are always ray-cast.
  VoxelInsertion insertion = VoxelInsertion::ray_casting;
};

/// rangemap's own sparse voxel grid: blocks of 8×8×8 voxels in a hash map, float log-odds, a
/// hit count and an optional colour per voxel. The fast path for large scans and LiDAR.
///
/// Ray-cast insertion (insertScan) follows the same contract as OccupancyOctree, with two
/// stated differences: end points are discretised by default (one ray per distinct end voxel,
/// to its centre, as OctoMap's discretize=true and Bonxai do; `discretize = false` casts every
/// ray to its exact end point), and a ray cut at max_range also clears the voxel where it is cut
/// (OctoMap never clears it). Each voxel is updated at most once per scan and occupied wins.
/// With the range_uncertainty sensor model (scans with sigmas), free space stops
/// sigma_extent·σ short of the measured range r, and a voxel within ±sigma_extent·σ of r gets
/// l_miss + (l_hit − l_miss)·exp(−½(Δ/σ)²), Δ its distance to r along the ray: a hit at the
/// surface, close to a miss at the band's edges. Where several rays' bands cover a voxel in one
/// scan it gets their mean (one update per voxel and scan); a band voxel takes no plain miss.
/// The voxel holding the end point is the surface: a full hit whatever σ (its centre may lie
/// beyond the band when σ is below half a voxel), so that as σ vanishes the model is the
/// point-hit one. σ must be a finite number >= 0 (std::invalid_argument otherwise).
///
/// Projective insertion (insertDepthImage) takes an organised depth image instead: every
/// voxel in the camera's view frustum is projected into the image once and compared with the
/// measured depth there.
///
/// Colour fusion: an occupied voxel's colour is the running mean over all its hits of the mean
/// colour of the scan's points in it.
///
/// Queries follow the OccupancyMap contract (OccupancyMap.h). Thread-safety: const queries may
/// run concurrently with each other, never with an insertion; an insertion uses
/// `options.threads` threads internally. For queries during insertion, take snapshots (cheap,
/// copy-on-write) or hold the map in a LiveMap (rangemap/integration/LiveMap.h).
class VoxelMap {
 public:
  static constexpr int kBlockBits = 3;
  static constexpr int kBlockSize = 1 << kBlockBits;
  static constexpr int kBlockVoxels = kBlockSize * kBlockSize * kBlockSize;
  /// The most distinct log-odds a block's palette holds.
  static constexpr int kPaletteSize = 256;
  /// 8×8×8 voxels, each field in an array of its own indexed by the voxel's offset
  /// x | y << 3 | z << 6. A block holds few distinct log-odds (the same update sequence reaches
  /// the same value: on LiDAR and depth-camera logs a median of 2 to 6, rarely over 100), so
  /// each voxel's log-odds is a code of 1, 2, 4 or 8 bits, as few as the block's palette of
  /// values needs (64 to 512 bytes a block); a block that keeps more than half of kPaletteSize
  /// values alive goes over to plain floats. Known bits take 64 bytes; hit counts and colours
  /// exist only for the blocks that need them: most blocks of a LiDAR map are free space and
  /// never take a hit.
  struct Block {
    /// Each voxel's palette index in `code_bits` bits (voxel i at bit i·code_bits); 0 (value 0)
    /// where the voxel is unknown. Null while code_bits is 0 (every voxel is palette[0]) and
    /// once `values` is set.
    std::unique_ptr<std::uint8_t[]> codes;
    std::uint8_t code_bits = 0;  ///< 0, 1, 2, 4 or 8: the palette holds up to 2^code_bits values
    /// The distinct log-odds; palette[0] is 0. Entries no voxel uses any more stay until the
    /// palette fills up and is compacted.
    std::vector<float> palette{0.0f};
    /// The log-odds as plain floats, for a block whose values outgrew its palette.
    std::unique_ptr<std::array<float, kBlockVoxels>> values;
    std::array<std::uint64_t, kBlockVoxels / 64> known{};  ///< bit i: voxel i was observed
    /// Occupied updates per voxel (saturating at 65535); allocated with the block's first hit.
    std::unique_ptr<std::array<std::uint16_t, kBlockVoxels>> hit_counts;
    /// The running mean colour of each voxel's hits; allocated with the block's first colour,
    /// so maps without colour do not pay for it.
    std::unique_ptr<std::array<RGB8, kBlockVoxels>> colours;

    bool isKnown(int offset) const { return (known[std::size_t(offset >> 6)] >> (offset & 63) & 1u) != 0; }
    bool anyKnown() const;
    int knownCount() const;
    /// The voxel's palette index (of a block without plain values).
    unsigned code(int offset) const {
      if (code_bits == 0) return 0;
      const unsigned bit = unsigned(offset) * code_bits;
      return unsigned(codes[bit >> 3] >> (bit & 7u)) & ((1u << code_bits) - 1u);
    }
    /// The voxel's log-odds; 0 where it is unknown.
    float logOdds(int offset) const { return values ? (*values)[std::size_t(offset)] : palette[code(offset)]; }
    std::uint16_t hitCount(int offset) const { return hit_counts ? (*hit_counts)[std::size_t(offset)] : 0; }
    Voxel voxel(int offset) const { return {logOdds(offset), hitCount(offset), isKnown(offset)}; }
    /// The bytes the block holds outside itself: palette, plain values, hit counts, colours.
    std::size_t heapBytes() const;
  };

  explicit VoxelMap(const VoxelMapOptions& options = {}, const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());
  VoxelMap(VoxelMap&&) noexcept = default;
  VoxelMap& operator=(VoxelMap&&) noexcept = default;
  /// Copies share blocks: use snapshot(), which says so.
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;

  /// A copy of the map as it is now, in O(blocks) without copying a voxel: the copy shares every
  /// block with this map, and whichever of the two next changes a shared block first gives
  /// itself a private copy of it (under 1 KiB, plus its hit counts and colours). So the snapshot never changes
  /// while this map goes on inserting, and it may be queried from other threads meanwhile;
  /// each insertion afterwards copies the blocks it touches once. Not const: it marks this
  /// map's blocks as shared. Must not run concurrently with an insertion into this map.
  VoxelMap snapshot();

  /// Ray-cast insertion of a scan; returns whether any voxel was updated. The same as
  /// insertScan(scan, castScan(scan)).
  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);
  /// The half of insertScan that reads none of the map's voxels: the scan's rays cast into the
  /// voxels it makes free and occupied. Const and thread-safe, also while another thread inserts
  /// into this map: the batch pipeline casts the next scans on the threads that build them
  /// while the map applies earlier ones.
  CastScan castScan(const Scan& scan) const;
  /// The other half: applies `cast`, a castScan of `scan` by this map or any map of the same
  /// occupancy options and discretization (the scan's colours are fused from `scan`). Throws
  /// std::invalid_argument for a cast made with other options, or one moved from.
  bool insertScan(const Scan& scan, CastScan cast, InsertStats* stats = nullptr);
  /// What insertScan would do to the map, recorded instead of applied: every voxel's update,
  /// block by block, and the scan's colours. The map is not changed. A voxel's update depends
  /// only on the scan, so applying the record later gives what the insertion would have.
  ScanUpdates traceScan(const Scan& scan, InsertStats* stats = nullptr);
  /// Applies a record of traceScan, in the blocks of `only` alone when given (exact
  /// re-mapping: RemappableMap replays records into the blocks it cleared); returns
  /// whether any voxel was updated.
  bool applyScanUpdates(const ScanUpdates& updates, const std::unordered_set<std::uint64_t>* only = nullptr);
  /// Removes these blocks (all their voxels become unknown) and shrinks knownBox() to the rest.
  void eraseBlocks(const std::unordered_set<std::uint64_t>& keys);

  /// Projective insertion of an organised depth image (image.T_map_sensor: the sensor frame,
  /// +X forward, in the map frame). Only voxels whose centres lie in the view frustum are
  /// visited (one interval per column of voxels). A voxel whose centre projects into the square
  /// of a valid pixel of depth D, at depth z, is free when z < D − margin and occupied when
  /// |z − D| ≤ margin, where margin is half a voxel diagonal or sigma_extent·σ
  /// (range_uncertainty), whichever is larger. Voxels beyond max_range_m, behind the surface, or
  /// on invalid pixels are left alone. Throws std::invalid_argument for an image without pixels
  /// or intrinsics that cannot project.
  bool insertDepthImage(const DepthImageView& image, InsertStats* stats = nullptr);

  /// Sets a voxel as a map file holds it (for loaders): known, with this log-odds and hit count,
  /// and this colour when given (the block's colours are allocated for it).
  void restoreVoxel(const VoxelIndex& index, float log_odds, std::uint16_t hit_count = 0,
                    const std::optional<RGB8>& colour = std::nullopt);

  /// Whether insertObservationInto hands this map organised depth images (projective insertion).
  bool wantsDepthImages() const { return options_.insertion == VoxelInsertion::projective; }
  /// The per-point fields this map uses.
  ScanFields scanFields() const {
    return {options_.colour, options_.occupancy.sensor_model == SensorModel::range_uncertainty};
  }
  /// Where a scan's builder may find its distinct ray ends (Scan::end_voxels) for this map: with
  /// discretize and the point sensor model, the map casts one ray per distinct end voxel.
  std::optional<EndVoxelGrid> endVoxelGrid() const {
    if (!options_.discretize || options_.occupancy.sensor_model == SensorModel::range_uncertainty) return std::nullopt;
    return EndVoxelGrid{options_.occupancy.resolution, options_.occupancy.max_range_m};
  }

  const VoxelMapOptions& options() const { return options_; }
  const OccupancyOptions& occupancyOptions() const { return options_.occupancy; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  double resolution() const { return options_.occupancy.resolution; }

  // ---- queries (map-frame coordinates) --------------------------------------------------
  /// The voxel at `index`, or nothing while it is unknown.
  std::optional<Voxel> voxel(const VoxelIndex& index) const;
  /// The running mean colour of a known voxel's hits; nothing for an unknown voxel or when no
  /// colour was ever fused into its block.
  std::optional<RGB8> colourOf(const VoxelIndex& index) const;
  std::optional<VoxelIndex> indexOf(const Eigen::Vector3d& p) const;
  Eigen::Vector3d centreOf(const VoxelIndex& index) const;
  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  std::optional<Eigen::Vector3d> castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                         double max_range_m) const;
  /// Visits only the blocks that overlap the box.
  void forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const;
  /// Calls visit(index, voxel) for every known voxel (`voxel` is a temporary).
  void forEachKnownVoxel(const std::function<void(const VoxelIndex&, const Voxel&)>& visit) const;
  /// Calls visit(first, block) for every allocated block, in no set order: the voxel at offset
  /// x | y << 3 | z << 6 of the block is first + (x, y, z). For exporters that walk blocks in
  /// an order of their own.
  void forEachBlock(const std::function<void(const VoxelIndex& first, const Block& block)>& visit) const;
  std::size_t knownVoxelCount() const;
  /// The block holding voxel `index`, or null where none is allocated (for walkers that look a
  /// block up once for all the voxels they cross in it).
  const Block* blockOf(const VoxelIndex& index) const;
  /// The box of every allocated block's voxels (empty for an empty map): no occupied voxel
  /// lies outside it.
  KeyBox knownBox() const;
  std::size_t blockCount() const { return blocks_.size(); }
  /// The bytes of blocks and index; blocks shared with a snapshot count in both maps.
  std::size_t memoryUsage() const;
  bool isOccupied(const Voxel& v) const { return v.known && v.log_odds >= occupied_log_odds_; }
  /// The same for the voxel at `offset` in a block of this map.
  bool isOccupied(const Block& block, int offset) const {
    return block.isKnown(offset) && block.logOdds(offset) >= occupied_log_odds_;
  }

 private:
  /// castScan with a scratch buffer for the points' end voxels (insertScan keeps one).
  CastScan castScan(const Scan& scan, std::vector<std::uint64_t>& end_buffer) const;
  Block& blockAt(std::uint64_t key);
  /// The block holding `index`, made when missing and private to this map.
  Block& touch(const VoxelIndex& index);
  void applyFree(Block& block, int offset) const;
  /// applyFreeBits on a block of at most half of kPaletteSize palette values.
  void applyFreeBitsInPalette(Block& block, const std::uint64_t* words) const;
  /// A miss to every voxel whose bit is set in a block's 8 words of free bits.
  void applyFreeBits(Block& block, const std::uint64_t* words) const;
  /// Adds a log-odds update to an occupied-side voxel (counted as a hit when positive).
  void applyHit(Block& block, int offset, float update) const;
  /// Applies a scan's de-duplicated updates: a miss to each free voxel, hit_update(v) to each
  /// occupied one.
  void applyUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update);
  void fuseColours(const Scan& scan);
  /// The record of a traced scan's updates (ScanUpdates.cpp).
  void recordUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update,
                     bool plain_hits, const Scan& scan, ScanUpdates& out) const;
  /// Fuses a scan's mean colour into an occupied voxel (the running mean over its hits).
  void fuseColour(const VoxelIndex& index, const Eigen::Vector3d& mean);
  /// Marks the voxels of the view frustum (within `box`, up to `reach`) free or occupied.
  void markFrustum(const DepthImageView& image, const KeyBox& box, double reach, double margin,
                   detail::VoxelUpdateSet& updates) const;
  static std::uint64_t blockKey(const VoxelIndex& index);

  /// A block as the index holds it: shared with the snapshots taken since its epoch.
  struct BlockSlot {
    std::shared_ptr<Block> block;
    /// The snapshot epoch in which this map last gave itself a private copy of the block; a
    /// block whose epoch is older than the map's may be seen by a snapshot and is copied before
    /// it is written.
    std::uint64_t epoch = 0;
    Block* operator->() const { return block.get(); }
    Block& operator*() const { return *block; }
    Block* get() const { return block.get(); }
  };

  VoxelMapOptions options_;
  Eigen::Vector3d map_origin_;
  double inv_resolution_;
  float hit_, miss_, clamp_min_, clamp_max_, occupied_log_odds_;
  std::shared_ptr<detail::BlockPool> pool_;  // where this map's new blocks live
  std::unordered_map<std::uint64_t, BlockSlot> blocks_;
  std::uint64_t epoch_ = 0;      // snapshots taken so far
  ScanUpdates* recording_ = nullptr;  // set by traceScan: insertScan records instead of applying
  KeyBox known_blocks_;  // the box of the allocated blocks' indices, grown in blockAt (castRay's bound)
  std::vector<std::uint64_t> end_buffer_;  // scratch of insertScan: each point's end voxel
  // The block of the last touch(): updates come in raster order, mostly within one block.
  std::uint64_t last_key_ = ~std::uint64_t{0};
  Block* last_block_ = nullptr;
};

static_assert(OccupancyMap<VoxelMap>);

}  // namespace rangemap

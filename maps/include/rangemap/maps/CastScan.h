#pragma once

#include <rangemap/maps/InsertStats.h>

#include <memory>

namespace rangemap {

/// A scan's rays cast for a VoxelMap (VoxelMap::castScan): the voxels the scan makes free and
/// occupied, waiting for VoxelMap::insertScan(scan, cast) to apply them. Casting reads nothing
/// of the map's voxels, so the batch pipeline casts the next scans on the threads that build
/// them while the map applies earlier ones, in order. Holds the scan's bit sets (a few MB at
/// 2 cm); move-only.
class CastScan {
 public:
  CastScan();
  ~CastScan();
  CastScan(CastScan&&) noexcept;
  CastScan& operator=(CastScan&&) noexcept;
  CastScan(const CastScan&) = delete;
  CastScan& operator=(const CastScan&) = delete;

  /// The points, the ones dropped and the ones cut at max range (updates are counted on insertion).
  const InsertStats& stats() const;

 private:
  friend class VoxelMap;
  struct Rays;
  std::unique_ptr<Rays> rays_;
};

}  // namespace rangemap

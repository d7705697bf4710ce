#include <rangemap/maps/Scan.h>
#include <rangemap/maps/ScanEndVoxels.h>

#include "DistinctEnds.h"

namespace rangemap {

void ScanEndVoxels::start(const EndVoxelGrid& grid, const Eigen::Vector3f& origin, std::size_t points) {
  clear();
  if (ends_.capacity() < points) {
    ends_.clear();  // what it holds is the last scan's
    ends_.reserve(points);
  }
  grid_ = grid;
  origin_ = origin;
  // As the map computes it: the same keys, bit for bit.
  inv_resolution_ = 1.0 / grid.resolution;
  started_ = true;
}

void ScanEndVoxels::add(const Eigen::Vector3f* points, std::size_t n) {
  if (ends_.size() < kept_ + n) ends_.resize(kept_ + n);
  const detail::EndBox run =
      detail::packEndRun(points, n, origin_.cast<double>(), grid_.max_range_m, inv_resolution_, ends_.data(), kept_);
  kept_ += run.runs.front().count;
  valid_ += run.valid;
  clipped_ += run.clipped;
  box_.add(run.box);
  points_ += n;
}

void ScanEndVoxels::finish(const Scan& scan) {
  InsertStats free_stats;
  const std::vector<detail::RayEnd> free = detail::freeRaysOf(scan, origin_.cast<double>(), grid_.max_range_m, inv_resolution_, free_stats);
  const detail::EndBox all{box_, valid_, clipped_, {{0, kept_}}};
  detail::DistinctEndKeys distinct{std::move(keys_), 0};  // its capacity kept between scans
  const bool found = detail::distinctEndKeys(ends_.data(), all, free, 1, distinct);
  keys_ = std::move(distinct.keys);
  if (!found) return;  // the map finds them itself, and falls back as it must
  hits_ = distinct.hits;
  detail::raysOfDistinctEnds(keys_, hits_, 1.0 / inv_resolution_, rays_);  // the map's own centres, bit for bit
  for (const RayEnd& r : rays_) ray_box_.add(r.index);
  out_of_bounds_ = points_ - valid_ + free_stats.out_of_bounds;
  clipped_ += free_stats.clipped;
  free_ends_ = scan.free_ends.size();
  found_ = true;
}

bool ScanEndVoxels::foundFor(const Scan& scan, const EndVoxelGrid& grid) const {
  return found_ && grid_ == grid && origin_ == scan.origin && points_ == scan.size() && free_ends_ == scan.free_ends.size();
}

void ScanEndVoxels::clear() {
  started_ = found_ = false;
  points_ = free_ends_ = kept_ = valid_ = hits_ = out_of_bounds_ = clipped_ = 0;
  box_ = ray_box_ = KeyBox{};
  keys_.clear();
  rays_.clear();
}

}  // namespace rangemap

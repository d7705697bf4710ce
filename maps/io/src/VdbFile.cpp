#include <rangemap/maps/io/VdbFile.h>

#include "VdbModule.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <vector>

// The .vdb writer's rangemap half: the map's header and blocks, handed to OpenVDB's module
// (VdbGrids.cpp), and the bytes it makes written atomically.

namespace rangemap::io {
namespace {

detail::VdbMapHeader headerOf(const VoxelMap& map) {
  const OccupancyOptions& o = map.occupancyOptions();
  detail::VdbMapHeader h{};
  h.resolution = o.resolution;
  h.max_range_m = o.max_range_m;
  h.prob_hit = o.prob_hit;
  h.prob_miss = o.prob_miss;
  h.clamp_min = o.clamp_min;
  h.clamp_max = o.clamp_max;
  h.occupancy_threshold = o.occupancy_threshold;
  h.sigma_extent = o.sigma_extent;
  h.origin = {map.mapOrigin().x(), map.mapOrigin().y(), map.mapOrigin().z()};
  h.range_uncertainty = o.sensor_model == SensorModel::range_uncertainty;
  h.discretize = map.options().discretize;
  h.colour = map.options().colour;
  h.projective = map.options().insertion == VoxelInsertion::projective;
  return h;
}

}  // namespace

void writeVdb(const VoxelMap& map, const std::string& path) {
  const detail::VdbModuleApi& vdb = detail::vdbModule(path);
  std::vector<detail::VdbBlockView> blocks;
  blocks.reserve(map.blockCount());
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    blocks.push_back({{first.x(), first.y(), first.z()}, block.values ? block.values->data() : nullptr, block.codes.get(), block.code_bits, block.palette.data(),
                      block.known.data(),
                      block.hit_counts ? block.hit_counts->data() : nullptr, block.colours ? block.colours->data() : nullptr});
  });
  std::string bytes, error;
  if (!vdb.write(headerOf(map), blocks, map.options().colour, bytes, error)) throw FileError(path, "OpenVDB cannot write it: " + error);
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace rangemap::io

#include "VdbModule.h"

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <cstdio>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

// The module librangemap_vdb.so (VdbModule.h): the .vdb's grids from a voxel map's blocks, and
// a .vdb's grids back as the voxel stream of VdbVoxelStream.h. Links OpenVDB and nothing of
// rangemap's but headers of plain types.

namespace rangemap::io::detail {
namespace {

constexpr int kFormatVersion = 1;

void addMetadata(openvdb::GridBase& grid, const VdbMapHeader& h) {
  grid.insertMeta("rangemap_format", openvdb::Int32Metadata(kFormatVersion));
  grid.insertMeta("resolution", openvdb::DoubleMetadata(h.resolution));
  grid.insertMeta("map_origin", openvdb::Vec3DMetadata(openvdb::Vec3d(h.origin[0], h.origin[1], h.origin[2])));
  grid.insertMeta("max_range_m", openvdb::DoubleMetadata(h.max_range_m));
  grid.insertMeta("prob_hit", openvdb::DoubleMetadata(h.prob_hit));
  grid.insertMeta("prob_miss", openvdb::DoubleMetadata(h.prob_miss));
  grid.insertMeta("clamp_min", openvdb::DoubleMetadata(h.clamp_min));
  grid.insertMeta("clamp_max", openvdb::DoubleMetadata(h.clamp_max));
  grid.insertMeta("occupancy_threshold", openvdb::DoubleMetadata(h.occupancy_threshold));
  grid.insertMeta("sensor_model", openvdb::StringMetadata(h.range_uncertainty ? "range_uncertainty" : "point_hit"));
  grid.insertMeta("sigma_extent", openvdb::DoubleMetadata(h.sigma_extent));
  grid.insertMeta("discretize", openvdb::BoolMetadata(h.discretize));
  grid.insertMeta("colour", openvdb::BoolMetadata(h.colour));
  grid.insertMeta("insertion", openvdb::StringMetadata(h.projective ? "projective" : "ray_casting"));
}

/// Index space to world: voxel (i, j, k)'s centre at origin + (index + ½)·resolution.
openvdb::math::Transform::Ptr transformOf(const VdbMapHeader& h) {
  auto transform = openvdb::math::Transform::createLinearTransform(h.resolution);
  const double half = 0.5 * h.resolution;
  transform->postTranslate(openvdb::Vec3d(h.origin[0] + half, h.origin[1] + half, h.origin[2] + half));
  return transform;
}

/// OpenVDB stamps each file with a random UUID (header bytes 21–56), so the same map would give
/// different files; a digest of the rest of the file in its place makes the file a function of
/// the map (same map, same bytes), which is what idempotent, comparable outputs need.
void replaceUuidWithDigest(std::string& bytes) {
  constexpr std::size_t kUuidAt = 21, kUuidSize = 36;
  if (bytes.size() < kUuidAt + kUuidSize) return;
  std::uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;  // two FNV-1a lanes
  for (std::size_t i = kUuidAt + kUuidSize; i < bytes.size(); ++i) {
    a = (a ^ std::uint8_t(bytes[i])) * 0x100000001b3ull;
    b = (b ^ std::uint8_t(bytes[i])) * 0x100000001b3ull + 1;
  }
  char uuid[kUuidSize + 1];
  std::snprintf(uuid, sizeof uuid, "%08x-%04x-%04x-%04x-%012llx", unsigned(a >> 32), unsigned(a >> 16) & 0xffff, unsigned(a) & 0xffff,
                unsigned(b >> 48), static_cast<unsigned long long>(b & 0xffffffffffffull));
  bytes.replace(kUuidAt, kUuidSize, uuid, kUuidSize);
}

template <class Grid>
typename Grid::Ptr namedGrid(const char* name, const openvdb::math::Transform::Ptr& transform) {
  typename Grid::Ptr grid = Grid::create();
  grid->setName(name);
  grid->setTransform(transform);
  return grid;
}

float logOddsOf(const VdbBlockView& block, int i) {
  if (block.log_odds) return block.log_odds[i];
  if (block.code_bits == 0) return block.palette[0];
  const unsigned bit = unsigned(i * block.code_bits);
  return block.palette[unsigned(block.codes[bit >> 3] >> (bit & 7u)) & ((1u << block.code_bits) - 1u)];
}

/// The metadata of a .vdb's "log_odds" grid as the voxel stream's header; throws
/// std::runtime_error naming what is missing or out of range.
VdbMapHeader headerOf(const openvdb::GridBase& grid) {
  if (grid.metaValue<int>("rangemap_format") != kFormatVersion) throw std::runtime_error("an unknown rangemap_format version");
  VdbMapHeader h;
  h.resolution = grid.metaValue<double>("resolution");
  const openvdb::Vec3d origin = grid.metaValue<openvdb::Vec3d>("map_origin");
  h.origin = {origin.x(), origin.y(), origin.z()};
  h.max_range_m = grid.metaValue<double>("max_range_m");
  h.prob_hit = grid.metaValue<double>("prob_hit");
  h.prob_miss = grid.metaValue<double>("prob_miss");
  h.clamp_min = grid.metaValue<double>("clamp_min");
  h.clamp_max = grid.metaValue<double>("clamp_max");
  h.occupancy_threshold = grid.metaValue<double>("occupancy_threshold");
  const std::string model = grid.metaValue<std::string>("sensor_model");
  if (model != "point_hit" && model != "range_uncertainty") throw std::runtime_error("an unknown sensor_model '" + model + "'");
  h.range_uncertainty = model == "range_uncertainty";
  h.sigma_extent = grid.metaValue<double>("sigma_extent");
  h.discretize = grid.metaValue<bool>("discretize");
  h.colour = grid.metaValue<bool>("colour");
  const std::string insertion = grid.metaValue<std::string>("insertion");
  if (insertion != "projective" && insertion != "ray_casting") throw std::runtime_error("an unknown insertion '" + insertion + "'");
  h.projective = insertion == "projective";
  return h;
}

template <class Grid>
typename Grid::ConstPtr gridNamed(const openvdb::GridPtrVec& grids, const std::string& name, bool required) {
  for (const auto& g : grids) {
    if (g->getName() != name) continue;
    auto typed = openvdb::GridBase::grid<Grid>(openvdb::ConstPtrCast<const openvdb::GridBase>(g));
    if (!typed) throw std::runtime_error("grid '" + name + "' is a " + g->type() + ", not a " + Grid::gridType());
    return typed;
  }
  if (required) throw std::runtime_error("no grid named '" + name + "'");
  return nullptr;
}

void initializeVdb() {
  // Reading a grid the first time also loads what OpenVDB reads with (TBB's allocator among
  // it): done once here, on a file this process wrote, instead of in every child.
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    std::ostringstream out(std::ios::binary);
    auto grid = openvdb::FloatGrid::create();
    grid->getAccessor().setValue(openvdb::Coord(0, 0, 0), 1.0f);
    openvdb::io::Stream(static_cast<std::ostream&>(out)).write(openvdb::GridCPtrVec{grid});
    std::istringstream in(out.str(), std::ios::binary);
    openvdb::io::Stream(static_cast<std::istream&>(in), /*delayLoad=*/false).getGrids();
  });
}

std::string gridsToBytes(const VdbMapHeader& header, std::span<const VdbBlockView> blocks, bool colour) {
  openvdb::initialize();
  const auto transform = transformOf(header);
  auto log_odds = namedGrid<openvdb::FloatGrid>("log_odds", transform);
  auto hits = namedGrid<openvdb::FloatGrid>("hit_count", transform);
  auto colours = namedGrid<openvdb::Vec3SGrid>("colour", transform);
  addMetadata(*log_odds, header);
  auto l = log_odds->getAccessor();
  auto h = hits->getAccessor();
  auto c = colours->getAccessor();
  for (const VdbBlockView& block : blocks) {
    for (int i = 0; i < 512; ++i) {
      if ((block.known[i >> 6] >> (i & 63) & 1u) == 0) continue;
      const openvdb::Coord xyz(block.first[0] + (i & 7), block.first[1] + ((i >> 3) & 7), block.first[2] + (i >> 6));
      l.setValue(xyz, logOddsOf(block, i));
      if (block.hit_counts && block.hit_counts[i] > 0) h.setValue(xyz, float(block.hit_counts[i]));
      if (block.colours) c.setValue(xyz, openvdb::Vec3s(block.colours[i].r, block.colours[i].g, block.colours[i].b));
    }
  }
  openvdb::GridPtrVec grids{log_odds, hits};
  if (colour) grids.push_back(colours);
  std::ostringstream out(std::ios::binary);
  openvdb::io::Stream(out).write(grids);
  std::string bytes = out.str();
  replaceUuidWithDigest(bytes);
  return bytes;
}

void bytesToRecords(const std::string& bytes, VdbRecordSink& out) {
  openvdb::initialize();
  std::istringstream in(bytes, std::ios::binary);
  openvdb::io::Stream stream(in, /*delayLoad=*/false);
  const openvdb::GridPtrVecPtr grids = stream.getGrids();
  if (!grids) throw std::runtime_error("no grids");
  const auto log_odds = gridNamed<openvdb::FloatGrid>(*grids, "log_odds", true);
  const auto hits = gridNamed<openvdb::FloatGrid>(*grids, "hit_count", true);
  const auto colours = gridNamed<openvdb::Vec3SGrid>(*grids, "colour", false);
  out.header(headerOf(*log_odds));
  auto h = hits->getConstAccessor();
  std::optional<openvdb::Vec3SGrid::ConstAccessor> c;
  if (colours) c.emplace(colours->getConstAccessor());
  for (auto it = log_odds->cbeginValueOn(); it; ++it) {
    if (!it.isVoxelValue()) throw std::runtime_error("grid 'log_odds' holds tiles, not voxels");
    const openvdb::Coord xyz = it.getCoord();
    VdbVoxel v{{xyz.x(), xyz.y(), xyz.z()}, *it, h.getValue(xyz), false, {}};
    if (c && c->isValueOn(xyz)) {
      const openvdb::Vec3s rgb = c->getValue(xyz);
      v.has_colour = true;
      v.colour = {rgb.x(), rgb.y(), rgb.z()};
    }
    out.voxel(v);
  }
}

/// Runs `work`, turning whatever it throws into `error` (exceptions stay on this side).
template <class Work>
bool guarded(std::string& error, Work&& work) {
  try {
    work();
    return true;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "an unknown exception";
  }
  return false;
}

bool writeGrids(const VdbMapHeader& header, std::span<const VdbBlockView> blocks, bool colour, std::string& bytes, std::string& error) {
  return guarded(error, [&] { bytes = gridsToBytes(header, blocks, colour); });
}

bool readGrids(const std::string& bytes, VdbRecordSink& sink, std::string& error) {
  return guarded(error, [&] { bytesToRecords(bytes, sink); });
}

constexpr VdbModuleApi kApi{kVdbModuleVersion, initializeVdb, writeGrids, readGrids};

}  // namespace
}  // namespace rangemap::io::detail

extern "C" const rangemap::io::detail::VdbModuleApi* rangemap_vdb_module() {
  return &rangemap::io::detail::kApi;
}

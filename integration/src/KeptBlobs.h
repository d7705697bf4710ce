#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

namespace rangemap::detail {

/// The compressed parts of a scan a RemappableMap keeps (range image, points, intensity image):
/// in memory, or in a file of the map's spill folder, read back only to trace the scan again.
struct KeptBlobs {
  std::vector<char> range_image, points, intensity;

  std::size_t bytes() const { return range_image.capacity() + points.capacity() + intensity.capacity(); }
};

/// Writes the blobs to `path` atomically; FileError naming it when that fails.
void writeKeptBlobs(const std::filesystem::path& path, const KeptBlobs& blobs);
/// Reads what writeKeptBlobs wrote; FileError naming the file (and the offset) when it is missing,
/// truncated or not such a file.
KeptBlobs readKeptBlobs(const std::filesystem::path& path);

}  // namespace rangemap::detail

#pragma once

// The layout of an octree fragment file: a fixed header (magic, format, depth, flags, log-odds,
// tile code, resolution, nodes, stream size), the node stream, and an FNV-1a checksum of both.

#include <rangemap/maps/io/OctreeTiles.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace rangemap::io::detail {

inline constexpr std::string_view kFragmentMagic = "rangemap octree fragment 1\n";
inline constexpr std::size_t kFragmentHeaderSize = kFragmentMagic.size() + 4 + 4 + 8 + 8 + 8 + 8;
inline constexpr std::uint64_t kChecksumSeed = 0xcbf29ce484222325ull;

std::uint64_t fragmentChecksum(std::uint64_t hash, const char* data, std::size_t n);
std::string fragmentHeaderBytes(const OctreeFragment& fragment);
/// Throws FileError naming `path` for a header that is not a fragment's or does not fit the file.
OctreeFragment parseFragmentHeader(const std::string& path, const std::string& header, std::uint64_t file_size);

}  // namespace rangemap::io::detail

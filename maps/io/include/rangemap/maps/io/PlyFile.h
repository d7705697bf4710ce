#pragma once

#include <rangemap/maps/VoxelCloud.h>

#include <string>

namespace rangemap::io {

enum class PlyEncoding { ascii, binary_little_endian };

/// Writes a cloud as PLY 1.0: vertex x y z (float, world coordinates; double for a cloud beyond
/// ±8192 m, where a float's step exceeds 1 mm) and, when coloured, red green blue (uchar). ASCII uses round-trip precision. Atomic; throws FileError.
void writePly(const MapCloud& cloud, const std::string& path,
              PlyEncoding encoding = PlyEncoding::binary_little_endian);


/// Reads the vertices of a PLY 1.0 file (ascii, binary little- or big-endian; plain, gzip or
/// zstd): x y z of any numeric type and red green blue (or r g b, diffuse_*) when present; other
/// properties and elements (faces) are stepped over. World coordinates beyond ±8192 m get a map
/// origin (mapCloudOfWorldPoints). Truncated or malformed files are FileErrors naming the file
/// and the byte offset.
MapCloud readPly(const std::string& path);

}  // namespace rangemap::io

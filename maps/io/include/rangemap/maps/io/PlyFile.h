#pragma once

#include <rangemap/maps/VoxelCloud.h>

#include <string>

namespace rangemap::io {

enum class PlyEncoding { ascii, binary_little_endian };

/// Writes a cloud as PLY 1.0: vertex x y z (float, world coordinates; double for a cloud beyond
/// ±8192 m, where a float's step exceeds 1 mm) and, when coloured, red green blue (uchar). ASCII uses round-trip precision. Atomic; throws FileError.
void writePly(const MapCloud& cloud, const std::string& path,
              PlyEncoding encoding = PlyEncoding::binary_little_endian);

}  // namespace rangemap::io

#pragma once

#include <rangemap/maps/VoxelCloud.h>

#include <string>

namespace rangemap::io {

enum class PcdEncoding { ascii, binary, binary_compressed };

/// Writes a cloud as PCD v0.7, as PCL's PCDWriter writes a pcl::PointXYZ (or, with colours,
/// pcl::PointXYZRGB) cloud: FIELDS x y z (and rgb, a packed uint32), float32. Points are
/// written in world coordinates (map frame + origin, rounded to float once). A cloud reaching
/// beyond ±8192 m (UTM-scale coordinates), where a float's step exceeds 1 mm, gets float64
/// x y z instead (SIZE 8, which PCL reads), so it keeps its millimetres. VIEWPOINT is PCL's
/// default "0 0 0 1 0 0 0" (translation, then the quaternion with w first). ASCII uses
/// round-trip (max_digits10) precision; binary_compressed is LZF over the fields' planes.
/// Atomic; throws FileError naming the path.
void writePcd(const MapCloud& cloud, const std::string& path, PcdEncoding encoding = PcdEncoding::binary);

}  // namespace rangemap::io

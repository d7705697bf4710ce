#pragma once

#include <rangemap/core/Pose3D.h>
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


/// Reads a PCD file (v0.6/v0.7; plain, gzip or zstd) as PCL's PCDReader does: ascii, binary or
/// binary_compressed data with any fields, of which float32 or float64 x y z and a packed rgb or
/// rgba (PCL's B G R A bytes) are kept, in file order (NaN points included, as PCL keeps them).
/// World coordinates beyond ±8192 m get a map origin (mapCloudOfWorldPoints). Every count is
/// checked against the file's bytes first: a truncated or inconsistent file is a FileError
/// naming the file and the byte offset, never a huge allocation. With `viewpoint`, also the
/// sensor pose the header's VIEWPOINT gives (tx ty tz qw qx qy qz: PCL's sensor_origin_ and
/// sensor_orientation_; the identity without one); a VIEWPOINT that is not seven finite numbers
/// with a quaternion of unit length (within 1e-3, then normalised) is a FileError.
MapCloud readPcd(const std::string& path, Pose3D* viewpoint = nullptr);
/// The VIEWPOINT alone, as readPcd gives it, from the header (the data is not read).
Pose3D readPcdViewpoint(const std::string& path);

}  // namespace rangemap::io

#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

/// Where and why reading a rawlog had to stop before its end.
struct RawlogStop {
  std::string class_name;     ///< the class that could not be read (as stored)
  std::uint64_t offset = 0;   ///< its byte offset in the decompressed stream
  std::size_t observations_read = 0;
  std::string message;        ///< all of the above, as one sentence
};

/// Reads an MRPT .rawlog one CObservation3DRangeScan at a time (memory stays bounded whatever
/// the file's length). Plain, gzip and zstd files are told apart by their magic bytes. Both
/// layouts (actions + sensory frames, observations only), a leading CObservationComment and the
/// single-CRawlog variant are understood, with MRPT 1.x bare or ≥ 2.0 namespaced class names.
///
/// Classes with a known layout are stepped over and counted in skipped(): CObservationComment,
/// CObservation2DRangeScan (v0–v7), CObservationOdometry (v0–v2), CObservationIMU (v1–v4, v4
/// with any field count), CObservationBearingRange (v0–v3), CObservationImage (v0–v4) and
/// CActionRobotMovement2D (v4–v7, raw odometry). MRPT objects carry no length, so any other class cannot be stepped over:
/// reading stops there, next() returns nothing and stopped() says which class, where, and how
/// many observations were read; those stay usable. Truncated or corrupt data is a FileError
/// naming the file and the byte offset.
///
/// External images and range/point files are resolved in the rawlog's images folder
/// (<stem>_Images, _images, _IMAGES or Images beside it, as MRPT's detectImagesDirectory) and
/// loaded by Observation3DRangeScan::load().
class RawlogReader {
 public:
  explicit RawlogReader(const std::string& path);
  ~RawlogReader();
  RawlogReader(const RawlogReader&) = delete;
  RawlogReader& operator=(const RawlogReader&) = delete;

  /// The next 3D range scan, or nullptr at the end of the file or where reading stopped.
  std::shared_ptr<Observation3DRangeScan> next();

  std::size_t observationsRead() const { return observations_read_; }
  /// Objects other than 3D range scans that were stepped over, by class (CObservationComment…).
  const std::map<std::string, std::size_t>& skipped() const { return skipped_; }
  const std::optional<RawlogStop>& stopped() const { return stop_; }
  /// The text of the rawlog's CObservationComment, if it has one.
  const std::string& comment() const { return comment_; }
  const std::string& imagesDirectory() const { return images_dir_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::string images_dir_;
  std::string comment_;
  std::size_t observations_read_ = 0;
  std::map<std::string, std::size_t> skipped_;
  std::optional<RawlogStop> stop_;
};

/// MRPT's CRawlog::detectImagesDirectory: <dir>/<stem>_Images, _images, _IMAGES, then
/// <dir>/Images; the first that exists, else <dir>/<stem>_Images.
std::string detectImagesDirectory(const std::string& rawlog_path);

}  // namespace rangemap::io

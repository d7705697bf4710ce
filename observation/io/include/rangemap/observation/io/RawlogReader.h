#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/ObservationRotatingScan.h>
#include <rangemap/observation/ObservationVelodyneScan.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace rangemap::io {

/// Where and why reading a rawlog had to stop before its end.
struct RawlogStop {
  std::string class_name;     ///< the class that could not be read (as stored)
  std::uint64_t offset = 0;   ///< its byte offset in the decompressed stream
  std::size_t observations_read = 0;
  std::string message;        ///< all of the above, as one sentence
};

/// An observation of a rawlog that maps take.
using RawlogObservation = std::variant<std::shared_ptr<Observation3DRangeScan>, std::shared_ptr<Observation2DRangeScan>,
                                       std::shared_ptr<ObservationVelodyneScan>, std::shared_ptr<ObservationRotatingScan>>;

/// One observation and the robot's pose by odometry when it was read.
struct RawlogEntry {
  RawlogObservation observation;
  /// Dead reckoning, as MRPT's rawlog tools do: the increments of the actions read so far
  /// (CActionRobotMovement2D/3D) composed from the identity; a CObservationOdometry's absolute
  /// reading as it is, and the change between two readings composed after actions. Nothing
  /// before the first odometry of the log.
  std::optional<Pose3D> odometry;
};

/// Reads an MRPT .rawlog one observation at a time (memory stays bounded whatever
/// the file's length). Plain, gzip and zstd files are told apart by their magic bytes. Both
/// layouts (actions + sensory frames, observations only), a leading CObservationComment and the
/// single-CRawlog variant are understood, with MRPT 1.x bare or ≥ 2.0 namespaced class names.
///
/// Objects may use the modern or the pre-0.5.5 framing. CObservation3DRangeScan (v0–v10),
/// CObservation2DRangeScan (v0–v7), CObservationVelodyneScan (v0–v2), CObservationRotatingScan
/// (v0, both layouts) and CObservationPointCloud (v0, read as a 3D range scan of its points)
/// are observations; CActionRobotMovement2D (v0–v7),
/// CActionRobotMovement3D (v0–v1) and CObservationOdometry (v0–v2) are odometry.
/// Classes with a known layout are stepped over and counted in skipped(): CObservationComment,
/// CObservationIMU (v1–v4, v4 with any field count), CObservationBearingRange (v0–v3),
/// CObservationImage (v0–v4), and the odometry classes. MRPT objects carry no length, so any other class cannot be stepped over:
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

  /// The next 3D range scan, or nullptr at the end of the file or where reading stopped. Other
  /// observations are stepped over and counted in skipped().
  std::shared_ptr<Observation3DRangeScan> next();
  /// The next observation with the odometry so far, or nothing at the end of the file
  /// or where reading stopped.
  std::optional<RawlogEntry> nextEntry();

  /// Observations returned so far.
  std::size_t observationsRead() const { return observations_read_; }
  /// Objects that were stepped over, by class (CObservationComment…); odometry included.
  const std::map<std::string, std::size_t>& skipped() const { return skipped_; }
  const std::optional<RawlogStop>& stopped() const { return stop_; }
  /// The text of the rawlog's CObservationComment, if it has one.
  const std::string& comment() const { return comment_; }
  const std::string& imagesDirectory() const { return images_dir_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::optional<RawlogEntry> read(bool only_3d_scans);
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

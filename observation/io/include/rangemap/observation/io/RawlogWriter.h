#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>

#include <memory>
#include <string>

namespace rangemap::io {

/// Writes an MRPT 2.x rawlog (observations only, gzip) that MRPT's own tools open: namespaced
/// class names, CObservation3DRangeScan v10, CPose3D v3, TCamera v4 (v6 for what v4
/// cannot say: a model other than plumb_bob with coefficients, a camera name), CImage v9 (raw BGR colour,
/// raw grey). Range images are stored as uint16 × rangeUnits, as MRPT 2.x does.
///
/// The file is written to a temporary beside `path` and renamed into place by close(); a
/// writer destroyed without close() (an error, an exception) leaves any existing `path` as it
/// was. Errors are FileErrors naming the file.
class RawlogWriter {
 public:
  /// Starts a rawlog; a non-empty comment is written first as a CObservationComment.
  explicit RawlogWriter(const std::string& path, const std::string& comment = "");
  ~RawlogWriter();
  RawlogWriter(const RawlogWriter&) = delete;
  RawlogWriter& operator=(const RawlogWriter&) = delete;

  /// Appends one observation (externally stored fields are written as references to their files).
  /// Throws FileError if a range does not fit in uint16 units or the disk is full.
  void write(const Observation3DRangeScan& obs);
  /// Finishes the gzip stream and moves the file into place.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangemap::io

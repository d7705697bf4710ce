#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

/// One keyframe of a simplemap: where the robot was (the mean of the stored pose PDF) and the
/// observations of its sensory frame that maps take.
struct SimplemapKeyframe {
  Pose3D robotPose;
  std::vector<RawlogObservation> observations;
};

/// Reads an MRPT .simplemap (MRPT's pose + sensory-frame pairs, the input of its own
/// observations2map) one keyframe at a time: plain, gzip or zstd; CSimpleMap v0–v2 (and the
/// pre-0.9 CSensFrameProbSequence), in the modern or the pre-0.5.5 framing
/// (mrpt-reference-2 §9). The pose PDFs MRPT puts there (Gaussian, information-form Gaussian,
/// particles, sums of Gaussians; 2D ones as the 3D pose (x, y, 0, φ, 0, 0)) give their mean.
///
/// Observations are read as by RawlogReader; other classes with a known layout are stepped
/// over and counted in skipped(). At a class that cannot be stepped over, reading stops:
/// next() returns nothing and stopped() says which class and where. Truncated or corrupt
/// data is a FileError naming the file and the byte offset.
class SimplemapReader {
 public:
  explicit SimplemapReader(const std::string& path);
  ~SimplemapReader();
  SimplemapReader(const SimplemapReader&) = delete;
  SimplemapReader& operator=(const SimplemapReader&) = delete;

  /// The next keyframe, or nothing after the last one or where reading stopped.
  std::optional<SimplemapKeyframe> next();

  /// The keyframe count the file declares.
  std::size_t size() const { return size_; }
  std::size_t keyframesRead() const { return keyframes_read_; }
  const std::map<std::string, std::size_t>& skipped() const { return skipped_; }
  const std::optional<RawlogStop>& stopped() const { return stop_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  bool readKeyframe(SimplemapKeyframe& out);
  void finish();
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::string images_dir_;
  std::size_t size_ = 0;
  std::size_t keyframes_read_ = 0;
  std::map<std::string, std::size_t> skipped_;
  std::optional<RawlogStop> stop_;
};

/// Whether the file holds a simplemap (its first object is a CSimpleMap), after decompression.
bool isSimplemapFile(const std::string& path);

}  // namespace rangemap::io

#include <rangemap/observation/io/SimplemapReader.h>

#include "MrptArchive.h"
#include "MrptClasses.h"
#include "MrptMotion.h"
#include "MrptObservations.h"
#include "MrptPosePdf.h"

namespace rangemap::io {

struct SimplemapReader::Impl {
  CompressedInputFile in;
  detail::MrptArchive ar;
  detail::ObjectHeader header;
  std::string comment;  // a comment inside a keyframe is stepped over; its text is not kept
  explicit Impl(const std::string& path) : in(path), ar(in) {}
};

namespace {

constexpr std::uint32_t kMaxKeyframes = 1u << 24;

/// CSimpleMap v2's std::optional<TTwist3D> after each keyframe (mrpt-reference-2 §8.2).
void skipLocalTwist(detail::MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  const std::string optional = ar.readString("optional's type", 64), twist = ar.readString("twist's type", 64);
  if (optional != "std::optional" || twist != "TTwist3D") {
    ar.fail("CSimpleMap v2: expected a std::optional<TTwist3D>, found '" + optional + "' of '" + twist + "'", at);
  }
  if (ar.readBool("has local twist")) ar.skipBytes(6 * 8, "local twist");
}

}  // namespace

SimplemapReader::SimplemapReader(const std::string& path)
    : impl_(std::make_unique<Impl>(path)), path_(path), images_dir_(detectImagesDirectory(path)) {
  detail::MrptArchive& ar = impl_->ar;
  impl_->header = ar.expectHeader({"CSimpleMap"}, "a CSimpleMap (the whole of a .simplemap)");
  if (impl_->header.version > 2) {
    ar.fail("CSimpleMap: unsupported version " + std::to_string(impl_->header.version), impl_->header.offset);
  }
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("keyframe count");
  if (n > kMaxKeyframes) ar.fail("CSimpleMap: keyframe count " + std::to_string(n) + " is not plausible", at);
  size_ = n;
}

SimplemapReader::~SimplemapReader() = default;

std::optional<SimplemapKeyframe> SimplemapReader::next() {
  if (stop_ || keyframes_read_ == size_) return std::nullopt;
  SimplemapKeyframe kf;
  if (!readKeyframe(kf)) return std::nullopt;
  if (impl_->header.version >= 2) skipLocalTwist(impl_->ar);
  if (++keyframes_read_ == size_) finish();
  return kf;
}

bool SimplemapReader::readKeyframe(SimplemapKeyframe& out) {
  detail::MrptArchive& ar = impl_->ar;
  out.robotPose = detail::readPosePdfMean(ar);
  const detail::ObjectHeader frame = ar.expectHeader({"CSensoryFrame"}, "a keyframe's CSensoryFrame");
  for (std::uint64_t remaining = detail::containerSize(ar, frame); remaining > 0; --remaining) {
    const detail::ObjectHeader h = ar.readHeader("an observation of the keyframe");
    if (h.is_null) continue;
    if (auto obs = detail::readMapObservation(ar, h, images_dir_)) {
      out.observations.push_back(std::move(*obs));
      continue;
    }
    if (h.bare == "CObservationOdometry") {
      detail::readOdometry(ar, h);
      ar.readEndMarker(h);
      ++skipped_[h.bare];
      continue;
    }
    if (detail::skipKnownObject(ar, h, impl_->comment)) {
      ++skipped_[h.bare];
      continue;
    }
    stop_ = RawlogStop{h.name, h.offset, keyframes_read_, ""};
    stop_->message = path_ + " (byte " + std::to_string(h.offset) + "): stopped at class '" + h.name + "' v" +
                     std::to_string(h.version) + " in keyframe " + std::to_string(keyframes_read_) +
                     ", which this reader cannot step over; " + std::to_string(keyframes_read_) +
                     " keyframes were read before it";
    return false;
  }
  ar.readEndMarker(frame);
  return true;
}

void SimplemapReader::finish() {
  detail::MrptArchive& ar = impl_->ar;
  ar.readEndMarker(impl_->header);
  // A .simplemap holds one object and nothing after it.
  if (ar.readHeaderOrEnd()) ar.fail("data after the CSimpleMap's end");
}

bool isSimplemapFile(const std::string& path) {
  try {
    CompressedInputFile in(path);
    detail::MrptArchive ar(in);
    const std::optional<detail::ObjectHeader> h = ar.readHeaderOrEnd();
    return h && h->bare == "CSimpleMap";
  } catch (const FileError&) {
    return false;
  }
}

}  // namespace rangemap::io

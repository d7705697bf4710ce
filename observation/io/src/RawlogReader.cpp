#include <rangemap/observation/io/RawlogReader.h>

#include "MrptArchive.h"
#include "MrptClasses.h"

#include <filesystem>

namespace rangemap::io {
namespace fs = std::filesystem;

std::string detectImagesDirectory(const std::string& rawlog_path) {
  const fs::path p(rawlog_path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string stem = p.stem().string();
  std::error_code ec;
  for (const std::string& candidate : {stem + "_Images", stem + "_images", stem + "_IMAGES", std::string("Images")}) {
    if (fs::is_directory(dir / candidate, ec)) return (dir / candidate).string();
  }
  return (dir / (stem + "_Images")).string();
}

/// A container being read: a CSensoryFrame, CActionCollection or CRawlog with `remaining`
/// objects still to come before its end marker.
struct Container {
  detail::ObjectHeader header;
  std::uint64_t remaining;
};

struct RawlogReader::Impl {
  CompressedInputFile in;
  detail::MrptArchive ar;
  std::vector<Container> open;
  explicit Impl(const std::string& path) : in(path), ar(in) {}
};

RawlogReader::RawlogReader(const std::string& path)
    : impl_(std::make_unique<Impl>(path)), path_(path), images_dir_(detectImagesDirectory(path)) {}

RawlogReader::~RawlogReader() = default;

namespace {

constexpr std::uint32_t kMaxChildren = 1u << 24;

std::uint64_t childCount(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.bare == "CSensoryFrame") {
    if (h.version > 2) ar.fail("CSensoryFrame: unsupported version " + std::to_string(h.version), h.offset);
    if (h.version <= 1) ar.read<std::uint32_t>("sensory frame ID");
    if (h.version == 0) ar.read<std::uint64_t>("sensory frame timestamp");
  } else if (h.version > 1) {
    ar.fail(h.name + ": unsupported version " + std::to_string(h.version), h.offset);
  }
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("object count");
  if (n > kMaxChildren) ar.fail(h.name + ": object count " + std::to_string(n) + " is not plausible", at);
  return n;
}

}  // namespace

std::shared_ptr<Observation3DRangeScan> RawlogReader::next() {
  if (stop_) return nullptr;
  detail::MrptArchive& ar = impl_->ar;
  auto& open = impl_->open;
  while (true) {
    if (!open.empty() && open.back().remaining == 0) {
      const Container done = open.back();
      open.pop_back();
      // A CRawlog ends with its comment object, then its own end marker.
      if (done.header.bare == "CRawlog") {
        const detail::ObjectHeader c = ar.expectHeader({"CObservationComment"}, "the CRawlog's comment");
        if (c.version != 1) ar.fail("CObservationComment: unsupported version " + std::to_string(c.version), c.offset);
        comment_ = ar.readString("comment text");
        ar.read<std::uint64_t>("comment timestamp");
        ar.readString("comment sensor label", 4096);
        ar.readEndMarker(c);
      }
      ar.readEndMarker(done.header);
      continue;
    }
    std::optional<detail::ObjectHeader> h = open.empty() ? ar.readHeaderOrEnd() : ar.readHeader("the next object");
    if (!h) return nullptr;  // clean end of file
    if (!open.empty()) --open.back().remaining;
    if (h->is_null) continue;
    if (h->bare == "CObservation3DRangeScan") {
      auto obs = detail::readObservation3DPayload(ar, *h, images_dir_);
      ar.readEndMarker(*h);
      ++observations_read_;
      return obs;
    }
    if (h->bare == "CSensoryFrame" || h->bare == "CActionCollection" || h->bare == "CRawlog") {
      open.push_back({*h, childCount(ar, *h)});
      continue;
    }
    if (h->bare == "CObservationComment" && h->version == 1) {
      comment_ = ar.readString("comment text");
      ar.read<std::uint64_t>("comment timestamp");
      ar.readString("comment sensor label", 4096);
      ar.readEndMarker(*h);
      ++skipped_[h->bare];
      continue;
    }
    stop_ = RawlogStop{h->name, h->offset, observations_read_, ""};
    stop_->message = path_ + " (byte " + std::to_string(h->offset) + "): stopped at class '" + h->name + "' v" +
                     std::to_string(h->version) + ", which this reader cannot step over (MRPT objects have no length " +
                     "field); " + std::to_string(observations_read_) + " 3D range scans were read before it";
    return nullptr;
  }
}

}  // namespace rangemap::io
